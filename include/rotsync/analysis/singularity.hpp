#pragma once
/// \file singularity.hpp
/// Results of the near-singularity test (testpiece/singularity.hpp): the swing of the
/// primary rotary axis, the contour error with its location, pole passages, axis loads
/// and, for the WCS scheme, the feed that keeps every axis within its limits.

#include <optional>
#include <vector>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/poles.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/testpiece/singularity.hpp"

namespace rotsync::analysis {

/// Where an extreme of the contour error occurs.
struct ErrorLocation {
  double value_mm = 0.0;  ///< |error|
  double t_s = 0.0;
  double s_mm = 0.0;      ///< path length of the nearest path point
  double x_mm = 0.0;      ///< WCS X of the commanded tool tip
};

/// Summary of one run (one scheme).
struct SingularitySummary {
  int primary_axis = 1;             ///< index (0 = R1, 1 = R2) of the axis that swings (C)
  double ref_swing_rad = 0.0;       ///< max − min of the primary axis, reference (IK)
  double cmd_swing_rad = 0.0;       ///< same, commands
  ErrorLocation max_distance;       ///< distance of the tip to the nominal path
  ErrorLocation max_normal;         ///< component along the surface normal (surface error)
  std::vector<PoleEvent> poles;
  AxisLoads loads;
  std::optional<FeedLimit> feed_limit;  ///< WCS scheme only
  double motion_time_s = 0.0;
  std::size_t cycles = 0;
  std::optional<interp::PlanStats> plan;  ///< planned scheme: tolerances and deviations
};

/// Streaming accumulator over the Samples of one run.
class SingularityAccumulator {
 public:
  SingularityAccumulator(const kinematics::Machine& m, double cycle_s, double pole_tol_rad);
  void add(const Sample& s);
  [[nodiscard]] SingularitySummary finish(const SimStats& st) const;

 private:
  int primary_;
  double ref_min_ = 1e300, ref_max_ = -1e300, cmd_min_ = 1e300, cmd_max_ = -1e300;
  ErrorLocation dist_{}, normal_{};
  PoleMonitor poles_;
  AxisLoadAccumulator loads_;
};

/// One run end to end: path, simulation (error along the surface normal; the sink sees
/// every cycle), summary; for the WCS scheme also the feed search when a limit is
/// exceeded (`search_feed`).
[[nodiscard]] Result<SingularitySummary> run_singularity(const testpiece::SingularityConfig& cfg,
                                                         const kinematics::Machine& machine,
                                                         const SimConfig& sim,
                                                         const SampleSink& sink = {},
                                                         bool search_feed = true);

}  // namespace rotsync::analysis
