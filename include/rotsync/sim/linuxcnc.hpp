#pragma once
/// \file linuxcnc.hpp
/// rotsync's LinuxCNC 2.9 control model, cycle by cycle: the trajectory planner in world
/// coordinates (interp/linuxcnc_planner.hpp), inverse kinematics of each planned point, then
/// the per-joint cubic stage (smoothing/linuxcnc_cubic.hpp). Motion starts at the home
/// position of the INI's joints, with the planner's first cycle as cycle 1 (cycle 0 is at
/// rest). Values are in LinuxCNC's units (mm, degrees), as in its sampled logs.
///
/// Kinematics: xyzbc-trt-kins from the INI's [KINS] parameters, or the rotsync machine given
/// (its geometry; the tool length is always the active G43 offset of the tool table), or
/// identity (trivkins, sparm=identityfirst, M428): joints = world.

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/nc/linuxcnc_program.hpp"

namespace rotsync::sim {

/// One servo cycle, the columns of LinuxCNC's sampled log.
struct LinuxcncSample {
  std::size_t cycle = 0;
  double t_s = 0.0;
  std::array<double, 5> joint{};   ///< joint commands after the cubic stage, mm / deg
  std::array<double, 5> coarse{};  ///< inverse kinematics of the planned point, mm / deg
  std::array<double, 6> world{};   ///< planned world X Y Z A B C, mm / deg
  double vel = 0.0;                ///< planner speed, mm/s (deg/s)
  int line = 0;  ///< program line (0 idle), as LinuxCNC's pin: one cycle after the planner
};

struct LinuxcncRunResult {
  std::size_t cycles = 0;                ///< samples produced
  std::size_t segments = 0;              ///< segments planned
  double motion_time_s = 0.0;            ///< first to last cycle in which a joint command changes
  double peak_vel = 0.0;                 ///< largest planner speed of any cycle, mm/s (deg/s)
  std::vector<nc::Diagnostic> warnings;  ///< what the model does not reproduce
};

/// The world position at home (forward kinematics of [JOINT_n]HOME, no tool offset).
[[nodiscard]] Result<std::array<double, 6>> linuxcnc_home_world(
    const nc::LinuxcncConfig& cfg, const std::optional<kinematics::Machine>& machine, bool tcp);

/// Run a program; `sink` gets every cycle, then `settle_cycles` at rest after the end.
/// The cycles the run can take are bounded from the program's segments before any runs:
/// \return InvalidArgument about field "max_cycles" when that bound exceeds `max_cycles`
/// (in [1, 1e12]), NotFinite naming the cycle if the kinematics give a non-finite joint.
[[nodiscard]] Result<LinuxcncRunResult> simulate_linuxcnc(
    const nc::LinuxcncProgram& program, const nc::LinuxcncConfig& cfg,
    const std::optional<kinematics::Machine>& machine,
    const std::function<void(const LinuxcncSample&)>& sink, std::size_t settle_cycles = 10,
    double max_cycles = 1e8);

}  // namespace rotsync::sim
