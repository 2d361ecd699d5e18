// The planner's sizes derived from its inputs before any planning (issue 27: a jerk window,
// a node count or a run length that the limits do not allow is refused, naming the input).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "planner_detail.hpp"
#include "rotsync/limits.hpp"

namespace rotsync::interp::detail {

AxisLimits limits_of(const kinematics::Machine& m) {
  AxisLimits l;
  for (std::size_t i = 0; i < 3; ++i) {
    l.v[i] = m.linear[i].max_velocity_mm_s;
    l.a[i] = m.linear[i].max_accel_mm_s2;
    l.j[i] = m.linear[i].max_jerk_mm_s3;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    l.v[i + 3] = m.rotary[i].max_velocity_rad_s;
    l.a[i + 3] = m.rotary[i].max_accel_rad_s2;
    l.j[i + 3] = m.rotary[i].max_jerk_rad_s3;
  }
  return l;
}

namespace {

/// A limit as the machine file writes it: "X max_velocity_mm_per_s = 1e-20".
std::string limit_text(const kinematics::Machine& m, std::size_t j, const char* what, double si) {
  const bool rot = j >= 3;
  const std::string name = m.axis_names()[j];
  const double value = rot ? rad_to_deg(si) : si;
  const char* unit = !rot ? (what[0] == 'v'   ? "mm_per_s"
                             : what[0] == 'a' ? "mm_per_s2"
                                              : "mm_per_s3")
                          : (what[0] == 'v'   ? "deg_per_s"
                             : what[0] == 'a' ? "deg_per_s2"
                                              : "deg_per_s3");
  return fmt::format("axis {} max_{}_{} = {:g}", name, what, unit, value);
}

/// The largest of the lower bounds on the motion time, and what sets it.
struct Bound {
  double t = 0.0;
  std::string why;
  void offer(double tv, const std::string& w) {
    if (tv > t || (!std::isfinite(tv) && std::isfinite(t))) t = tv, why = w;
  }
};

}  // namespace

Result<std::size_t> window_taps(const kinematics::Machine& m, const std::array<bool, 5>& moves,
                                double dt) {
  const AxisLimits lim = limits_of(m);
  double taps = 1.0;
  std::size_t worst = 5;
  for (std::size_t j = 0; j < 5; ++j) {
    if (!moves[j] || !(lim.a[j] > 0.0) || !(lim.j[j] > 0.0)) continue;
    const double n = std::ceil(lim.a[j] / lim.j[j] / dt - 1e-9);
    if (!(n <= taps)) taps = n, worst = j;
  }
  if (!(taps <= k_max_filter_taps)) {
    return fail(
        ErrorCode::InvalidArgument,
        fmt::format(
            "the planned scheme's jerk window (acceleration / jerk = {:.3g} s: {} "
            "over {}) needs {:.3g} cycles of {:g} s, more than the limit {:.3g}: "
            "that axis's jerk limit must be at least acceleration / ({:.3g} * "
            "cycle) = {:.3g} in the same units",
            lim.a[worst] / lim.j[worst], limit_text(m, worst, "accel", lim.a[worst]),
            limit_text(m, worst, "jerk", lim.j[worst]), taps, dt, k_max_filter_taps,
            k_max_filter_taps,
            (worst >= 3 ? rad_to_deg(lim.a[worst]) : lim.a[worst]) / (k_max_filter_taps * dt)));
  }
  return static_cast<std::size_t>(taps);
}

Result<PlanBounds> plan_bounds(const BlendedPath& bp, const kinematics::Machine& m,
                               const PlannerConfig& cfg, double dt, double settle_s,
                               double max_cycles, const kinematics::IkOptions& ik) {
  const Path& path = bp.path();
  const AxisLimits lim = limits_of(m);
  const std::size_t nv = path.size();
  // The blended path's axes at the vertices, which it passes in order (tool vectors: IK by
  // continuity as the grid's nodes): q0 at the start, qn at the end, lo/hi their extremes.
  std::size_t hint = 1;
  Axes5 prev;
  auto axes_at = [&](std::size_t i) -> Result<Axes5> {
    const PathSample ps = bp.at(path.s_mm[i], hint);
    if (i == 0 && ps.rotary) prev.v[3] = (*ps.rotary)[0], prev.v[4] = (*ps.rotary)[1];
    auto a = kinematics::axes_for(m, ps, prev, ik);
    if (!a) {
      Error e = std::move(a).error();
      e.message = fmt::format("planning at vertex {} (line {}): {}", i, path.points[i].source_line,
                              e.message);
      return Unexpected{std::move(e)};
    }
    prev = *a;
    return *a;
  };
  auto first = axes_at(0);
  if (!first) return Unexpected{first.error()};
  const Axes5 q0 = *first;
  // The velocity-limited time summed over the segments; `vel` names the longest one's term.
  Bound vel;
  double t_vel = 0.0;
  double nodes = 1.0;
  Axes5 qa = q0;
  std::array<double, 5> lo = q0.v, hi = q0.v;
  for (std::size_t i = 1; i < nv; ++i) {
    auto next = axes_at(i);
    if (!next) return Unexpected{next.error()};
    const Axes5 qb = *next;
    const double l = path.s_mm[i] - path.s_mm[i - 1];
    const double f = path.points[i].feed_mm_s;
    double ts = l > 0.0 ? l / f : 0.0;
    std::string why = fmt::format("the feed {:g} mm/min over {:g} mm (line {})", f * 60.0, l,
                                  path.points[i].source_line);
    for (std::size_t j = 0; j < 5; ++j) {
      const double d = std::abs(qb[j] - qa[j]);
      if (lim.v[j] > 0.0 && d / lim.v[j] > ts) {
        ts = d / lim.v[j];
        why = fmt::format("{} over a move of {:g} {} (line {})",
                          limit_text(m, j, "velocity", lim.v[j]), j >= 3 ? rad_to_deg(d) : d,
                          j >= 3 ? "deg" : "mm", path.points[i].source_line);
      }
      lo[j] = std::min(lo[j], qb[j]);
      hi[j] = std::max(hi[j], qb[j]);
    }
    ts += path.points[i].dwell_s;
    t_vel += ts;
    vel.offer(ts, why);
    // Nodes: the grid spacing, a blend window's intervals and the kink nodes per segment.
    nodes += std::ceil(l / cfg.grid_mm) + 64.0;
    qa = qb;
  }
  const Axes5 qn = qa;
  PlanBounds out;
  for (std::size_t j = 0; j < 5; ++j) out.moves[j] = hi[j] - lo[j] > 1e-9;
  ROTSYNC_TRY(check_size("grid_mm",
                         fmt::format("the planned scheme's grid at {:g} mm", cfg.grid_mm), nodes,
                         k_max_nodes, "nodes"));
  // Rest to rest through every vertex's pose: an axis that goes from q0 to q and on to qn
  // needs at least sqrt(2|q - q0|/A) + sqrt(2|qn - q|/A), and (6|q - q0|/J)^(1/3) +
  // (6|qn - q|/J)^(1/3) with a jerk limit. The extremes of q bound both over the vertices.
  auto taps = window_taps(m, out.moves, dt);
  if (!taps) return Unexpected{taps.error()};
  out.taps = *taps;
  out.window_s = static_cast<double>(out.taps) * dt;
  // The plan keeps the velocity and acceleration limits, and the jerk limits: each bound
  // holds for it (its jerk window, at most `taps`, adds to the time, not counted here).
  Bound b;
  b.offer(t_vel, vel.why);
  // Each axis from q0 to its extreme q and on to qn, rest to rest under one limit x:
  // `rest_to_rest(d, x)` for each leg (the accel bounds first, then the jerk bounds).
  auto offer_legs = [&](const std::array<double, 5>& x, const char* kind, auto rest_to_rest) {
    for (std::size_t j = 0; j < 5; ++j) {
      for (double q : {lo[j], hi[j]}) {
        const double d1 = std::abs(q - q0[j]), d2 = std::abs(qn[j] - q);
        if (x[j] > 0.0) {
          b.offer(rest_to_rest(d1, x[j]) + rest_to_rest(d2, x[j]), limit_text(m, j, kind, x[j]));
        }
      }
    }
  };
  offer_legs(lim.a, "accel", [](double d, double a) { return std::sqrt(2.0 * d / a); });
  offer_legs(lim.j, "jerk", [](double d, double jm) { return std::cbrt(6.0 * d / jm); });
  const double cycles = (b.t + settle_s) / dt + 1.0;
  if (!(cycles <= max_cycles)) {
    return fail_field(ErrorCode::InvalidArgument, "max_cycles",
                      fmt::format("the planned motion takes at least {:.3g} s ({} allows no "
                                  "less), {:.3g} cycles at a {:g} s cycle, more than max_cycles "
                                  "{:.3g}: check the feeds, dwells and axis limits, or raise the "
                                  "limit",
                                  b.t, b.why, cycles, dt, max_cycles));
  }
  return out;
}

}  // namespace rotsync::interp::detail
