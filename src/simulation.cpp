#include "rotsync/simulation.hpp"

#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "rotsync/interp/interpolator.hpp"

namespace rotsync {
namespace {

using kinematics::Machine;

/// Axes for a pose on the path: programmed rotary angles if given, else IK by continuity.
Result<Axes5> axes_for(const Machine& m, const PathSample& ps, const Axes5& previous,
                       const kinematics::IkOptions& ik) {
  if (ps.rotary) {
    const auto& r = *ps.rotary;
    const Vec3 lin = kinematics::linear_for(m, ps.tip, r[0], r[1]);
    Axes5 a;
    a.v = {lin.x(), lin.y(), lin.z(), r[0], r[1]};
    return a;
  }
  return kinematics::inverse(m, Pose{ps.tip, ps.orientation}, previous, ik);
}

std::array<double, 5> arr(const Axes5& a) { return a.v; }

}  // namespace

Result<SimStats> simulate(const Path& path, const Machine& machine, const SimConfig& cfg,
                          const SampleSink& sink) {
  ROTSYNC_TRY(smoothing::validate(cfg.filter));
  ROTSYNC_TRY(kinematics::validate(machine));
  if (!(cfg.extra_settle_s >= 0.0) || !std::isfinite(cfg.extra_settle_s)) {
    return fail(ErrorCode::InvalidArgument, "extra settle time must be >= 0 s");
  }
  const double dt = cfg.filter.cycle_s;
  const int span = smoothing::span_cycles(cfg.filter);
  // Exact stop: the filters' span plus one cycle for arrivals between cycles.
  interp::Interpolator ip(path, {dt, (span + 2) * dt + cfg.extra_settle_s, (span + 1) * dt});

  std::size_t hint_ref = 1, hint_cmd = 1, hint_near = 1;
  // Start pose: standstill before the program.
  const PathSample start = evaluate(path, 0.0, hint_ref);
  Axes5 seed;
  if (start.rotary) seed.v[3] = (*start.rotary)[0], seed.v[4] = (*start.rotary)[1];
  auto a0 = axes_for(machine, start, seed, cfg.ik);
  if (!a0) {
    Error e = std::move(a0).error();
    e.message = fmt::format("t = 0.000 s, s = 0.000 mm (start of the path): {}", e.message);
    return Unexpected{std::move(e)};
  }
  Axes5 prev_ref = *a0, prev_cmd = *a0;

  smoothing::FilterChain<5> axis_filter(cfg.filter);
  smoothing::FilterChain<1> path_filter(cfg.filter);
  axis_filter.reset(arr(*a0));
  path_filter.reset({0.0});

  // Reference path length `span` cycles ago bounds the closest-point search (MCS scheme).
  std::vector<double> s_hist(static_cast<std::size_t>(span) + 1, 0.0);
  std::size_t hist_pos = 0;
  constexpr double k_search_margin_mm = 1.0;

  SimStats st;
  st.motion_time_s = ip.motion_time_s();
  Sample smp;
  interp::RefSample r;
  while (ip.next(r)) {
    const PathSample ps = evaluate(path, r.s_mm, hint_ref);
    auto ref = axes_for(machine, ps, prev_ref, cfg.ik);
    if (!ref) {
      Error e = std::move(ref).error();
      e.message = fmt::format("t = {:.3f} s, s = {:.3f} mm (line {}): {}", r.t_s, r.s_mm,
                              path.points[ps.segment].source_line, e.message);
      return Unexpected{std::move(e)};
    }
    prev_ref = *ref;
    double s_lo, s_hi;
    if (cfg.scheme == smoothing::Scheme::Mcs) {
      smp.cmd.v = axis_filter.step(arr(*ref));
      // s_hist is a ring of span+1 values: the slot written now held s_ref `span` cycles ago
      // (0 before the start, the standstill).
      const double s_old = s_hist[hist_pos];
      s_hist[hist_pos] = r.s_mm;
      if (++hist_pos == s_hist.size()) hist_pos = 0;
      s_lo = std::min(s_old, r.s_mm) - k_search_margin_mm;
      s_hi = r.s_mm + k_search_margin_mm;
    } else {
      const double s_cmd = path_filter.step({r.s_mm})[0];
      const PathSample pc = evaluate(path, s_cmd, hint_cmd);
      auto cmd = axes_for(machine, pc, prev_cmd, cfg.ik);
      if (!cmd) {
        Error e = std::move(cmd).error();
        e.message = fmt::format("t = {:.3f} s, s* = {:.3f} mm: {}", r.t_s, s_cmd, e.message);
        return Unexpected{std::move(e)};
      }
      smp.cmd = *cmd;
      s_lo = s_cmd - k_search_margin_mm;
      s_hi = s_cmd + k_search_margin_mm;
    }
    prev_cmd = smp.cmd;
    smp.tip = kinematics::forward_tip(machine, smp.cmd);
    const ClosestPoint cp = closest_point(path, smp.tip, s_lo, s_hi, hint_near);
    smp.index = r.index;
    smp.t_s = r.t_s;
    smp.s_ref_mm = r.s_mm;
    smp.ref = *ref;
    smp.s_near_mm = cp.s_mm;
    smp.distance_mm = cp.distance_mm;
    smp.error_mm = cfg.error_dir ? (smp.tip - cp.point).dot(*cfg.error_dir) : cp.distance_mm;
    if (!std::isfinite(smp.error_mm) || !smp.tip.allFinite()) {
      return fail(ErrorCode::NotFinite,
                  fmt::format("t = {:.3f} s: the commanded tool tip is not finite", r.t_s));
    }
    if (std::abs(smp.error_mm) > st.max_abs_error_mm) {
      st.max_abs_error_mm = std::abs(smp.error_mm);
      st.max_abs_error_t_s = smp.t_s;
      st.max_abs_error_s_mm = cp.s_mm;
    }
    if (sink) sink(smp);
    ++st.cycles;
  }
  return st;
}

}  // namespace rotsync
