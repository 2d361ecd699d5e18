#pragma once
/// \file simulation.hpp
/// The virtual control: interp -> smoothing (scheme MCS or WCS) <-> kinematics, per cycle,
/// with the contour error of every cycle handed to a sink (analysis accumulators, report
/// writers). Memory does not grow with the path's duration.

#include <cstddef>
#include <functional>
#include <optional>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/smoothing/scheme.hpp"

namespace rotsync {

struct SimConfig {
  smoothing::Scheme scheme = smoothing::Scheme::Mcs;
  smoothing::FilterConfig filter = smoothing::paper_filter();
  kinematics::IkOptions ik{};
  /// WCS direction along which the signed contour error is taken (e.g. +X for the C
  /// reversal test, Eq. 16). Without it the signed error equals the distance.
  std::optional<Vec3> error_dir;
  /// Standstill after the motion, in addition to the filters' span, s.
  double extra_settle_s = 0.0;
};

/// One cycle of the simulation.
struct Sample {
  std::size_t index = 0;
  double t_s = 0.0;
  double s_ref_mm = 0.0;   ///< reference path length
  Axes5 ref;               ///< reference axes: IK of the unfiltered pose
  Axes5 cmd;               ///< filtered (commanded) axes
  Vec3 tip = Vec3::Zero(); ///< WCS tool tip: FK of `cmd`
  double s_near_mm = 0.0;  ///< path length of the path point nearest to `tip`
  double error_mm = 0.0;   ///< signed contour error along `error_dir` (else = distance)
  double distance_mm = 0.0;///< distance of `tip` to the nominal path
};

using SampleSink = std::function<void(const Sample&)>;

/// What every simulation reports.
struct SimStats {
  std::size_t cycles = 0;
  double motion_time_s = 0.0;  ///< reference motion duration
  double max_abs_error_mm = 0.0;
  double max_abs_error_t_s = 0.0;
  double max_abs_error_s_mm = 0.0;  ///< path length where it occurs
};

/// Validate the config, then run the whole path. `sink` may be empty.
/// \return InvalidArgument for a bad filter; NoSolution/NotFinite from kinematics, naming
/// the time and path length.
[[nodiscard]] Result<SimStats> simulate(const Path& path, const kinematics::Machine& machine,
                                        const SimConfig& cfg, const SampleSink& sink = {});

}  // namespace rotsync
