#pragma once
/// \file tradeoff.hpp
/// The time/error trade-off of the smoothing schemes (`rotsync tradeoff`): one point per
/// run (MCS at a filter scale, ideal WCS, planned at a pair of tolerances) and the Pareto
/// front of the feasible points in (motion time, max contour error).

#include <cstddef>
#include <optional>
#include <vector>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/interp/planner.hpp"
#include "rotsync/smoothing/scheme.hpp"

namespace rotsync::analysis {

/// One run of the trade-off.
struct TradeoffPoint {
  smoothing::Scheme scheme = smoothing::Scheme::Mcs;
  /// MCS and WCS: the factor applied to every time constant of the chains (1 = as given).
  double filter_scale = 1.0;
  /// MCS and WCS: time constants of the shared chain as run (effective, s).
  std::vector<double> time_constants_s;
  /// Planned: the tolerances asked for (mm, rad).
  double tolerance_mm = 0.0;
  double rotary_tolerance_rad = 0.0;
  /// Duration of the reference motion (SimStats::motion_time_s), s.
  double motion_time_s = 0.0;
  /// Time from the start until every commanded axis is at rest at the end of the path
  /// (the last cycle whose command moved by more than 1 nm or 1 nrad), s: the motion time
  /// plus the smoothing's delay. This is the time the trade-off is about.
  double settled_time_s = 0.0;
  double max_abs_error_mm = 0.0;  ///< largest |contour error| of the commands, mm
  AxisLoads loads;                ///< of the commanded axes
  bool feasible = false;          ///< every axis within its velocity, acc., jerk limits
  std::optional<interp::PlanStats> plan;  ///< planned only
  bool pareto = false;            ///< on the Pareto front (set by `mark_pareto_front`)
};

/// Errors below this count as 0 when points are compared (the numerical floor, 1 nm).
inline constexpr double k_tradeoff_error_floor_mm = 1e-9;

/// True if `a` dominates `b`: both feasible, a's settled time and error (floored at
/// k_tradeoff_error_floor_mm) each no larger than b's, and one of them smaller.
[[nodiscard]] bool dominates(const TradeoffPoint& a, const TradeoffPoint& b);

/// Set `pareto` on every feasible point that no other point dominates; infeasible points
/// are never on the front. Of points equal in both values, all are on it. O(n log n).
void mark_pareto_front(std::vector<TradeoffPoint>& points);

}  // namespace rotsync::analysis
