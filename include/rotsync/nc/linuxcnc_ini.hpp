#pragma once
/// \file linuxcnc_ini.hpp
/// A LinuxCNC 2.9 machine configuration read from its INI file (and the tool table it
/// names): what rotsync's LinuxCNC control model (sim/linuxcnc.hpp) needs to reproduce the
/// control's motion. Values stay in LinuxCNC's user units (mm and degrees, per second), as
/// its planner works in them; only `LINEAR_UNITS = mm` and `ANGULAR_UNITS = deg` are read.
///
/// Read keys:
/// - `[EMCMOT] SERVO_PERIOD` (ns; the trajectory period is the servo period);
/// - `[TRAJ] COORDINATES` (the letters of X Y Z A B C present), `MAX_LINEAR_VELOCITY` (the
///   planner's Cartesian speed cap), `ARC_BLEND_ENABLE`, `LINEAR_UNITS`, `ANGULAR_UNITS`;
/// - `[AXIS_x] MAX_VELOCITY`, `MAX_ACCELERATION` for every coordinate letter;
/// - `[JOINT_n] HOME` (the start of motion), `MIN_LIMIT`, `MAX_LIMIT`;
/// - `[KINS] KINEMATICS` (`xyzbc-trt-kins`, optionally `sparm=identityfirst`, or `trivkins`)
///   and the xyzbc-trt-kins parameters `X_ROT_POINT Y_ROT_POINT Z_ROT_POINT X_OFFSET
///   Z_OFFSET` (mm, default 0 as in LinuxCNC; stock configurations set them as HAL pins, the
///   rotsync harness in tests/linuxcnc/ keeps them in [KINS] and its HAL file reads them);
/// - `[EMCIO] TOOL_TABLE` (relative to the INI's folder): `T<n> ... Z<length>` lines.

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/nc/reader.hpp"

namespace rotsync::nc {

/// The kinematics module of a LinuxCNC configuration.
enum class LinuxcncKins {
  XyzbcTrt,  ///< xyzbc-trt-kins, tool centre point control on
  Identity,  ///< trivkins, or xyzbc-trt-kins with sparm=identityfirst: joints = world
};

/// One world axis (coordinate letter) as the planner sees it.
struct LinuxcncAxis {
  bool present = false;
  double max_velocity = 0.0;      ///< mm/s or deg/s
  double max_acceleration = 0.0;  ///< mm/s² or deg/s²
};

struct LinuxcncConfig {
  std::string file;  ///< the INI, as given (for messages)
  double servo_period_s = 0.001;
  double max_linear_velocity = 0.0;  ///< [TRAJ]MAX_LINEAR_VELOCITY, mm/s
  bool arc_blend_enable = true;
  int arc_blend_optimization_depth = 50;  ///< [TRAJ]ARC_BLEND_OPTIMIZATION_DEPTH
  double arc_blend_kink_ratio = 0.1;      ///< [TRAJ]ARC_BLEND_KINK_RATIO
  int arc_blend_gap_cycles = 4;           ///< [TRAJ]ARC_BLEND_GAP_CYCLES
  double arc_blend_ramp_freq = 100.0;     ///< [TRAJ]ARC_BLEND_RAMP_FREQ, Hz
  /// [RS274NGC]CENTER_ARC_RADIUS_TOLERANCE_MM: how far an I J K arc's end may be off its
  /// radius (rs274ngc's default 2 * 0.01 * sqrt(2) mm, its largest value), mm.
  double center_arc_radius_tolerance_mm = 2.0 * 0.01 * 1.4142135623730951;
  double max_feed_scale = 1.0;         ///< [DISPLAY]MAX_FEED_OVERRIDE
  std::array<LinuxcncAxis, 6> axis{};  ///< X Y Z A B C
  std::array<double, 5> joint_home{};  ///< X Y Z B C joints at home, mm / deg
  std::array<double, 5> joint_min{};   ///< joint travel, mm / deg
  std::array<double, 5> joint_max{};
  /// The kinematics at startup (xyzbc-trt-kins: TCP, or identity with sparm=identityfirst).
  LinuxcncKins kins = LinuxcncKins::XyzbcTrt;
  /// xyzbc-trt-kins switchable between its two types (switchkins): type 0 is the startup
  /// kinematics, type 1 the other one; false for trivkins. LinuxCNC's stock remaps set type 1
  /// with M428 and type 0 with M429, so M428 is TCP only with sparm=identityfirst.
  bool switchable = false;
  std::array<double, 3> rot_point{};  ///< x/y/z-rot-point, mm
  double x_offset = 0.0;              ///< mm
  double z_offset = 0.0;              ///< mm
  std::map<int, double> tool_length;  ///< tool number -> Z length, mm
  /// The HAL feeds motion.tooloffset.z to xyzbc-trt-kins.tool-offset (as the stock and
  /// rotsync's configurations do; true when no HAL file is read). Without it the kinematics
  /// never see the tool length.
  bool kins_tool_offset = true;
  double io_cycle_s = 0.1;    ///< [EMCIO]CYCLE_TIME: iocontrol's polling period, s
  double task_cycle_s = 0.1;  ///< [TASK]CYCLE_TIME: the task's period, s (LinuxCNC's default)
  /// What the configuration has that rotsync reads differently from LinuxCNC (a tool table
  /// that does not exist: LinuxCNC starts with none).
  std::vector<Diagnostic> warnings;
};

/// Largest file read as an INI, HAL file, tool table or LinuxCNC program, bytes.
inline constexpr std::uintmax_t k_max_linuxcnc_file_bytes = std::uintmax_t{256} << 20;

/// A regular file's text, at most k_max_linuxcnc_file_bytes. \return Io naming the file
/// and `what` it is for a directory, a device, a FIFO, a file too large or unreadable.
[[nodiscard]] Result<std::string> read_linuxcnc_file(const std::filesystem::path& file,
                                                     std::string_view what);

/// Parse the text of an INI (`file` names it in messages; the tool table is looked up in
/// `dir`). \return Parse errors with file and line, InvalidArgument naming [SECTION]KEY.
[[nodiscard]] Result<LinuxcncConfig> parse_linuxcnc_ini(std::string_view text,
                                                        const std::string& file,
                                                        const std::filesystem::path& dir);

/// Read an INI file and its tool table. \return Io naming the file if it cannot be read.
[[nodiscard]] Result<LinuxcncConfig> read_linuxcnc_ini(const std::filesystem::path& file);

/// The rotsync machine of an xyzbc-trt-kins configuration: B about +Y through r + d, C about
/// +Z through r (r = rotation point, d = (x-offset, 0, z-offset)), the joint travel from
/// [JOINT_n], the axis limits from [AXIS_x], tool length `tool_length_mm`.
[[nodiscard]] kinematics::Machine linuxcnc_machine(const LinuxcncConfig& cfg,
                                                   double tool_length_mm = 0.0);

}  // namespace rotsync::nc
