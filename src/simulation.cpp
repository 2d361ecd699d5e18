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
  interp::Interpolator ip(path, {dt, (span + 2) * dt + cfg.extra_settle_s});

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

  // Cycles run in blocks so that the cos/sin of the rotary angles, the bulk of the cost, are
  // computed vectorised (kinematics::axis_trig) between the sequential stages.
  constexpr std::size_t k_block = 256;
  struct Cycle {
    interp::RefSample r;
    PathSample ps;
    double s_lo = 0.0, s_hi = 0.0;
  };
  std::vector<Cycle> cyc(k_block);
  std::vector<Sample> blk(k_block);
  std::vector<double> a1(k_block), a2(k_block);
  std::vector<kinematics::AxisTrig> trig(k_block);
  const bool programmed = path.points.front().rotary.has_value();
  const bool wcs_programmed = programmed && cfg.scheme == smoothing::Scheme::Wcs;

  for (;;) {
    // 1. Interpolation and the reference pose of each cycle.
    std::size_t n = 0;
    while (n < k_block && ip.next(cyc[n].r)) {
      cyc[n].ps = evaluate(path, cyc[n].r.s_mm, hint_ref);
      if (programmed) a1[n] = (*cyc[n].ps.rotary)[0], a2[n] = (*cyc[n].ps.rotary)[1];
      ++n;
    }
    if (n == 0) break;
    if (programmed) kinematics::axis_trig(a1.data(), a2.data(), n, trig.data());
    // 2. Reference axes and the filters, cycle by cycle.
    for (std::size_t i = 0; i < n; ++i) {
      Cycle& c = cyc[i];
      Sample& smp = blk[i];
      const interp::RefSample& r = c.r;
      if (programmed) {
        const Vec3 lin = kinematics::linear_for(machine, c.ps.tip, trig[i]);
        smp.ref.v = {lin.x(), lin.y(), lin.z(), a1[i], a2[i]};
      } else {
        auto ref = kinematics::inverse(machine, Pose{c.ps.tip, c.ps.orientation}, prev_ref, cfg.ik);
        if (!ref) {
          Error e = std::move(ref).error();
          e.message = fmt::format("t = {:.3f} s, s = {:.3f} mm (line {}): {}", r.t_s, r.s_mm,
                                  path.points[c.ps.segment].source_line, e.message);
          return Unexpected{std::move(e)};
        }
        smp.ref = *ref;
      }
      prev_ref = smp.ref;
      if (cfg.scheme == smoothing::Scheme::Mcs) {
        smp.cmd.v = axis_filter.step(arr(smp.ref));
        // s_hist is a ring of span+1 values: the slot written now held s_ref `span` cycles
        // ago (0 before the start, the standstill).
        const double s_old = s_hist[hist_pos];
        s_hist[hist_pos] = r.s_mm;
        if (++hist_pos == s_hist.size()) hist_pos = 0;
        c.s_lo = std::min(s_old, r.s_mm) - k_search_margin_mm;
        c.s_hi = r.s_mm + k_search_margin_mm;
      } else {
        const double s_cmd = path_filter.step({r.s_mm})[0];
        const PathSample pc = evaluate(path, s_cmd, hint_cmd);
        if (programmed) {
          // Rotary angles at S*; the linear axes follow once their trig is known (step 3).
          c.ps.tip = pc.tip;
          smp.cmd.v = {0.0, 0.0, 0.0, (*pc.rotary)[0], (*pc.rotary)[1]};
        } else {
          auto cmd = axes_for(machine, pc, prev_cmd, cfg.ik);
          if (!cmd) {
            Error e = std::move(cmd).error();
            e.message = fmt::format("t = {:.3f} s, s* = {:.3f} mm: {}", r.t_s, s_cmd, e.message);
            return Unexpected{std::move(e)};
          }
          smp.cmd = *cmd;
        }
        c.s_lo = s_cmd - k_search_margin_mm;
        c.s_hi = s_cmd + k_search_margin_mm;
      }
      prev_cmd = smp.cmd;
      a1[i] = smp.cmd[3];
      a2[i] = smp.cmd[4];
    }
    kinematics::axis_trig(a1.data(), a2.data(), n, trig.data());
    // 3. Forward kinematics of the commands, contour error, sink.
    for (std::size_t i = 0; i < n; ++i) {
      const Cycle& c = cyc[i];
      Sample& smp = blk[i];
      if (wcs_programmed) {
        const Vec3 lin = kinematics::linear_for(machine, c.ps.tip, trig[i]);
        smp.cmd.v[0] = lin.x(), smp.cmd.v[1] = lin.y(), smp.cmd.v[2] = lin.z();
      }
      smp.tip = kinematics::forward_tip(machine, smp.cmd.linear(), trig[i]);
      const ClosestPoint cp = closest_point(path, smp.tip, c.s_lo, c.s_hi, hint_near);
      smp.index = c.r.index;
      smp.t_s = c.r.t_s;
      smp.s_ref_mm = c.r.s_mm;
      smp.s_near_mm = cp.s_mm;
      smp.distance_mm = cp.distance_mm;
      smp.error_mm = cfg.error_dir ? (smp.tip - cp.point).dot(*cfg.error_dir) : cp.distance_mm;
      if (!std::isfinite(smp.error_mm) || !smp.tip.allFinite()) {
        return fail(ErrorCode::NotFinite,
                    fmt::format("t = {:.3f} s: the commanded tool tip is not finite", smp.t_s));
      }
      if (std::abs(smp.error_mm) > st.max_abs_error_mm) {
        st.max_abs_error_mm = std::abs(smp.error_mm);
        st.max_abs_error_t_s = smp.t_s;
        st.max_abs_error_s_mm = cp.s_mm;
      }
      if (sink) sink(smp);
      ++st.cycles;
    }
  }
  return st;
}

}  // namespace rotsync
