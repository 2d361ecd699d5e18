#include "rotsync/sim/simulation.hpp"
#include "rotsync/kinematics/path_ik.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <fmt/format.h>

#include "rotsync/interp/feed_profile.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/interp/interpolator.hpp"
#include "rotsync/interp/planner.hpp"
#include "rotsync/kinematics/prepared.hpp"

namespace rotsync {
namespace {

using kinematics::Machine;

std::array<double, 5> arr(const Axes5& a) { return a.v; }

constexpr const char* k_axis_label[5] = {"X (axis 1)", "Y (axis 2)", "Z (axis 3)", "R1 (axis 4)",
                                         "R2 (axis 5)"};

Result<void> validate_chains(const SimConfig& cfg) {
  ROTSYNC_TRY(smoothing::validate(cfg.filter));
  for (std::size_t i = 0; i < 5; ++i) {
    if (!cfg.axis_filter[i]) continue;
    if (auto v = smoothing::validate(*cfg.axis_filter[i]); !v) {
      Error e = std::move(v).error();
      e.message = fmt::format("chain of axis {}: {}", k_axis_label[i], e.message);
      return Unexpected{std::move(e)};
    }
    if (std::abs(cfg.axis_filter[i]->cycle_s - cfg.filter.cycle_s) > 1e-15) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("chain of axis {}: cycle {} s differs from the cycle {} s of the "
                              "other axes; all axes share one cycle",
                              k_axis_label[i], cfg.axis_filter[i]->cycle_s, cfg.filter.cycle_s));
    }
  }
  if (cfg.scheme == smoothing::Scheme::Wcs &&
      (!(chain_of(cfg, 0) == chain_of(cfg, 1)) || !(chain_of(cfg, 0) == chain_of(cfg, 2)) ||
       !(chain_of(cfg, 3) == chain_of(cfg, 4)))) {
    return fail(ErrorCode::InvalidArgument,
                "under the WCS scheme X, Y and Z must share one chain and the two rotary axes "
                "another (the path length is filtered once for the tip, once for the "
                "orientation); give per-axis chains to 'linear' or 'rotary' as a group");
  }
  if (cfg.servo) ROTSYNC_TRY(servo::validate(*cfg.servo));
  if (cfg.before) ROTSYNC_TRY(interp::validate(*cfg.before));
  return {};
}

}  // namespace

Result<void> validate(const SimConfig& cfg) {
  ROTSYNC_TRY(validate_chains(cfg));
  if (!(cfg.extra_settle_s >= 0.0 && cfg.extra_settle_s <= 1e6)) {
    return fail_field(ErrorCode::InvalidArgument, "extra_settle_s",
                      fmt::format("extra_settle_s must be in [0, 1e6] s (got {})",
                                  cfg.extra_settle_s));
  }
  if (!(cfg.max_cycles >= 1.0 && cfg.max_cycles <= k_max_cycles)) {
    return fail_field(ErrorCode::InvalidArgument, "max_cycles",
                      fmt::format("max_cycles must be in [1, 1e12] (got {})", cfg.max_cycles));
  }
  return {};
}

const smoothing::FilterConfig& chain_of(const SimConfig& cfg, std::size_t axis) {
  return cfg.axis_filter[axis] ? *cfg.axis_filter[axis] : cfg.filter;
}

bool has_axis_chains(const SimConfig& cfg) {
  for (std::size_t i = 1; i < 5; ++i) {
    if (!(chain_of(cfg, i) == chain_of(cfg, 0))) return true;
  }
  return false;
}

Result<SimConfig> resolve_feed(const SimConfig& cfg, double feed_mm_s) {
  SimConfig out = cfg;
  auto f = smoothing::resolve_feed(cfg.filter, feed_mm_s);
  if (!f) return Unexpected{f.error()};
  out.filter = *f;
  for (std::size_t i = 0; i < 5; ++i) {
    if (!cfg.axis_filter[i]) continue;
    auto a = smoothing::resolve_feed(*cfg.axis_filter[i], feed_mm_s);
    if (!a) {
      Error e = std::move(a).error();
      e.message = fmt::format("chain of axis {}: {}", k_axis_label[i], e.message);
      return Unexpected{std::move(e)};
    }
    out.axis_filter[i] = *a;
  }
  return out;
}

const smoothing::FilterConfig& longest_chain(const SimConfig& cfg) {
  const smoothing::FilterConfig* best = &chain_of(cfg, 0);
  int span = smoothing::span_cycles(*best);
  for (std::size_t i = 1; i < 5; ++i) {
    const int s = smoothing::span_cycles(chain_of(cfg, i));
    if (s > span) span = s, best = &chain_of(cfg, i);
  }
  return *best;
}

namespace {

Result<void> check_run_length(const SimConfig& cfg, double cycles) {
  if (cycles <= cfg.max_cycles) return {};
  const double dt = cfg.filter.cycle_s;
  if (!std::isfinite(cycles)) {
    return fail_field(ErrorCode::InvalidArgument, "max_cycles",
                      fmt::format("the run needs unboundedly many cycles at a {:g} s cycle "
                                  "(a feed or a servo gain too small to finish), more than "
                                  "max_cycles {:.3g}",
                                  dt, cfg.max_cycles));
  }
  return fail_field(ErrorCode::InvalidArgument, "max_cycles",
                    fmt::format("the run needs {:.3g} cycles ({:.6g} s at a {:g} s cycle), more "
                                "than max_cycles {:.3g}: check the feeds and dwells, or raise "
                                "the limit",
                                cycles, cycles * dt, dt, cfg.max_cycles));
}

/// The reference generator of a run: the plain interpolator (exact stop: the filters' span
/// plus one cycle for arrivals between cycles), or the feed profile before interpolation.
/// The run length is checked before any planning that is not cheap.
Result<std::unique_ptr<interp::ReferenceGenerator>> make_reference(const Path& path,
                                                                   const Machine& machine,
                                                                   const SimConfig& cfg, double dt,
                                                                   double settle, int span) {
  if (cfg.scheme == smoothing::Scheme::Planned) {
    if (cfg.before) {
      return fail(ErrorCode::InvalidArgument,
                  "acc/dec before interpolation does not apply to the planned scheme (its "
                  "planner already limits every axis)");
    }
    // No filters follow the planner: settle for the servo and two cycles only.
    auto pl = interp::Planner::plan(path, machine, cfg.planner, dt,
                                    settle - (span * dt), cfg.ik);
    if (!pl) return Unexpected{pl.error()};
    ROTSYNC_TRY(check_run_length(cfg, static_cast<double>(pl->cycle_count())));
    return std::unique_ptr<interp::ReferenceGenerator>(
        std::make_unique<interp::Planner>(std::move(*pl)));
  }
  auto ip = std::make_unique<interp::Interpolator>(path, interp::InterpConfig{dt, settle, (span + 1) * dt});
  ROTSYNC_TRY(check_run_length(cfg, ip->cycles()));
  if (!cfg.before) return std::unique_ptr<interp::ReferenceGenerator>(std::move(ip));
  auto fp = interp::FeedProfile::plan(path, machine, *cfg.before, dt, settle);
  if (!fp) return Unexpected{fp.error()};
  ROTSYNC_TRY(check_run_length(cfg, (fp->motion_time_s() + settle) / dt));
  return std::unique_ptr<interp::ReferenceGenerator>(
      std::make_unique<interp::FeedProfile>(std::move(*fp)));
}

}  // namespace

Result<SimStats> simulate(const Path& path, const Machine& machine, const SimConfig& cfg_in,
                          const SampleSink& sink) {
  ROTSYNC_TRY(validate(cfg_in));
  ROTSYNC_TRY(kinematics::validate(machine));
  auto resolved = resolve_feed(cfg_in, max_feed_mm_s(path));
  if (!resolved) return Unexpected{resolved.error()};
  const SimConfig& cfg = *resolved;
  const bool per_axis = has_axis_chains(cfg);
  const smoothing::FilterConfig& shared = chain_of(cfg, 0);  // = every axis' if !per_axis
  const bool with_servo = cfg.servo.has_value();
  const double dt = cfg.filter.cycle_s;
  const int span = smoothing::span_cycles(longest_chain(cfg));
  const double servo_settle = with_servo ? servo::settle_time_s(*cfg.servo) : 0.0;
  const double settle = (span + 2) * dt + cfg.extra_settle_s + servo_settle;
  // Exact stop: the filters' span plus one cycle for arrivals between cycles.
  auto generator = make_reference(path, machine, cfg, dt, settle, span);
  if (!generator) return Unexpected{generator.error()};
  interp::ReferenceGenerator& ref_gen = **generator;  // one code path for every generator
  const std::size_t total_cycles = ref_gen.cycle_count();
  // The planned scheme commands the pose of its blended path at the planned S.
  const auto* planner = dynamic_cast<const interp::Planner*>(&ref_gen);

  std::size_t hint_ref = 1, hint_cmd = 1, hint_rot = 1, hint_near = 1, hint_act = 1;
  // Start pose: standstill before the program.
  const PathSample start = evaluate(path, 0.0, hint_ref);
  Axes5 seed;
  if (start.rotary) seed.v[3] = (*start.rotary)[0], seed.v[4] = (*start.rotary)[1];
  auto a0 = kinematics::axes_for(machine, start, seed, cfg.ik);
  if (!a0) {
    Error e = std::move(a0).error();
    e.message = fmt::format("t = 0.000 s, s = 0.000 mm (start of the path): {}", e.message);
    return Unexpected{std::move(e)};
  }
  Axes5 prev_ref = *a0, prev_cmd = *a0, prev_lin = *a0, prev_rot = *a0;

  smoothing::FilterChain<5> axis_filter(shared);
  smoothing::FilterChain<1> path_filter(shared);
  axis_filter.reset(arr(*a0));
  path_filter.reset({0.0});
  // Per-axis chains (only when configured): one single-channel chain per axis in the MCS
  // scheme; a second path-length chain for the orientation in the WCS scheme.
  std::vector<smoothing::FilterChain<1>> axis_chains;
  std::vector<smoothing::FilterChain<1>> rot_path_filter;
  if (per_axis) {
    for (std::size_t i = 0; i < 5; ++i) {
      axis_chains.emplace_back(chain_of(cfg, i));
      axis_chains.back().reset({(*a0)[i]});
    }
    rot_path_filter.emplace_back(chain_of(cfg, 3));
    rot_path_filter.back().reset({0.0});
  }
  std::optional<servo::ServoBank> servo_bank;
  double act_lag_mm = 0.0;
  if (with_servo) {
    servo_bank.emplace(*cfg.servo, dt);
    servo_bank->reset(*a0);
    act_lag_mm = 5.0 * servo::max_lag_s(*cfg.servo) * max_feed_mm_s(path);
  }

  // Reference path length `span` cycles ago bounds the closest-point search (MCS scheme).
  std::vector<double> s_hist(static_cast<std::size_t>(span) + 1, 0.0);
  std::size_t hist_pos = 0;
  constexpr double k_search_margin_mm = 1.0;

  SimStats st;
  st.motion_time_s = ref_gen.motion_time_s();
  double plan_margin_mm = k_search_margin_mm;  // a blend's tip may be nearest anywhere in it
  if (planner) {
    st.plan = planner->stats();
    for (double a : planner->blended().tip_width()) plan_margin_mm = std::max(plan_margin_mm, 2.0 * a + 1.0);
  }
  if (with_servo) st.max_abs_error_act_mm = 0.0, st.max_abs_error_act_t_s = 0.0;

  // Cycles run in blocks, each quantity of a block in its own array (structure of arrays),
  // so that the cos/sin of the rotary angles and the kinematics of programmed angles run as
  // vectorised loops over the block between the sequential stages:
  // 1. interpolation and the reference pose (IK by continuity for paths without angles);
  // 2. linear reference axes of programmed angles;
  // 3. smoothing, cycle by cycle (MCS: the axes; WCS: the path length, then the pose at s*);
  // 4. linear commanded axes of programmed angles (WCS), commanded tool tips;
  // 5. contour error, servo and sink, cycle by cycle.
  constexpr std::size_t k_block = 256;
  using Lane = std::array<double, k_block>;
  struct Block {
    std::array<interp::RefSample, k_block> r;
    std::array<Lane, 5> ref;   ///< reference axes (programmed: the tip until stage 2)
    std::array<Lane, 5> cmd;   ///< commanded axes (WCS programmed: the tip until stage 4)
    std::array<Lane, 3> tip;   ///< commanded tool tip
    std::array<Lane, 4> trig;  ///< cos R1, sin R1, cos R2, sin R2 of `ref` or `cmd`
    Lane s_cmd, s_rot;         ///< WCS: filtered path length (linear, rotary axes' chain)
    Lane s_lo, s_hi;           ///< range of the closest-point search
  };
  const auto block = std::make_unique<Block>();
  Block& b = *block;
  auto channels = [](std::array<Lane, 5>& a) {
    return smoothing::FilterChain<5>::Channels{a[0].data(), a[1].data(), a[2].data(),
                                               a[3].data(), a[4].data()};
  };
  auto xyz = [](std::array<Lane, 5>& a) {
    return kinematics::PointBlock{a[0].data(), a[1].data(), a[2].data()};
  };
  auto set_axes = [](std::array<Lane, 5>& lanes, std::size_t i, const Axes5& a) {
    for (std::size_t k = 0; k < 5; ++k) lanes[k][i] = a[k];
  };
  auto axes_at = [](const std::array<Lane, 5>& lanes, std::size_t i) {
    Axes5 a;
    for (std::size_t k = 0; k < 5; ++k) a.v[k] = lanes[k][i];
    return a;
  };
  auto rotary_trig = [&b](const std::array<Lane, 5>& axes, std::size_t n) {
    kinematics::axis_trig(axes[3].data(), axes[4].data(), n, b.trig[0].data(), b.trig[1].data(),
                          b.trig[2].data(), b.trig[3].data());
  };
  const kinematics::TrigBlock trig{{b.trig[0].data(), b.trig[2].data()},
                                   {b.trig[1].data(), b.trig[3].data()}};
  const kinematics::PreparedMachine pm(machine);  // axes decided once for the whole run
  const kinematics::PointBlock tip_xyz{b.tip[0].data(), b.tip[1].data(), b.tip[2].data()};
  const bool programmed = path.points.front().rotary.has_value();
  const bool wcs_deferred =
      programmed && (planner || (!per_axis && cfg.scheme == smoothing::Scheme::Wcs));
  Sample smp;  // what the sink sees, filled only when there is a sink or a servo

  for (;;) {
    std::size_t n = 0;
    while (n < k_block && ref_gen.next(b.r[n])) {
      const interp::RefSample& r = b.r[n];
      if (programmed) {
        const PathPosition q = position_at(path, r.s_mm, hint_ref);
        const Vec3 tip = tip_at(path, q);
        const std::array<double, 2> rot = rotary_at(path, q);
        set_axes(b.ref, n, Axes5{{tip.x(), tip.y(), tip.z(), rot[0], rot[1]}});
      } else {
        const PathSample ps = evaluate(path, r.s_mm, hint_ref);
        auto ref = kinematics::axes_for(machine, ps, prev_ref, cfg.ik);
        if (!ref) {
          Error e = std::move(ref).error();
          e.message = fmt::format("t = {:.3f} s, s = {:.3f} mm (line {}): {}", r.t_s, r.s_mm,
                                  path.points[ps.segment].source_line, e.message);
          return Unexpected{std::move(e)};
        }
        prev_ref = *ref;
        set_axes(b.ref, n, *ref);
      }
      ++n;
    }
    if (n == 0) break;

    if (programmed) {
      rotary_trig(b.ref, n);
      pm.linear_for(xyz(b.ref), trig, n);
    }

    if (cfg.scheme == smoothing::Scheme::Mcs) {
      for (std::size_t k = 0; k < 5; ++k) std::copy_n(b.ref[k].data(), n, b.cmd[k].data());
      if (!per_axis) [[likely]] {
        axis_filter.step_block(channels(b.cmd), n);
      } else {
        for (std::size_t k = 0; k < 5; ++k) axis_chains[k].step_block({b.cmd[k].data()}, n);
      }
      for (std::size_t i = 0; i < n; ++i) {
        // s_hist is a ring of span+1 values: the slot written now held s_ref `span` cycles
        // ago (0 before the start, the standstill).
        const double s_ref = b.r[i].s_mm, s_old = s_hist[hist_pos];
        s_hist[hist_pos] = s_ref;
        if (++hist_pos == s_hist.size()) hist_pos = 0;
        b.s_lo[i] = std::min(s_old, s_ref) - k_search_margin_mm;
        b.s_hi[i] = s_ref + k_search_margin_mm;
      }
    } else if (planner) {
      for (std::size_t i = 0; i < n; ++i) {
        const double s_cmd = b.r[i].s_mm;
        const PathSample ps = planner->blended().at(s_cmd, hint_cmd);
        if (programmed) {
          set_axes(b.cmd, i, Axes5{{ps.tip.x(), ps.tip.y(), ps.tip.z(), (*ps.rotary)[0],
                                    (*ps.rotary)[1]}});
        } else {
          auto cmd = kinematics::axes_for(machine, ps, prev_cmd, cfg.ik);
          if (!cmd) {
            Error e = std::move(cmd).error();
            e.message = fmt::format("t = {:.3f} s, s = {:.3f} mm: {}", b.r[i].t_s, s_cmd, e.message);
            return Unexpected{std::move(e)};
          }
          prev_cmd = *cmd;
          set_axes(b.cmd, i, *cmd);
        }
        b.s_lo[i] = s_cmd - plan_margin_mm;
        b.s_hi[i] = s_cmd + plan_margin_mm;
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) b.s_cmd[i] = b.s_rot[i] = b.r[i].s_mm;
      path_filter.step_block({b.s_cmd.data()}, n);
      if (per_axis) rot_path_filter[0].step_block({b.s_rot.data()}, n);
      for (std::size_t i = 0; i < n; ++i) {
        const interp::RefSample& r = b.r[i];
        const double s_cmd = b.s_cmd[i];
        double s_min = s_cmd, s_max = s_cmd;
        if (wcs_deferred) {
          const PathPosition q = position_at(path, s_cmd, hint_cmd);
          const Vec3 tip = tip_at(path, q);
          const std::array<double, 2> rot = rotary_at(path, q);
          set_axes(b.cmd, i, Axes5{{tip.x(), tip.y(), tip.z(), rot[0], rot[1]}});
        } else {
          auto cmd = kinematics::axes_for(machine, evaluate(path, s_cmd, hint_cmd),
                              per_axis ? prev_lin : prev_cmd, cfg.ik);
          if (!cmd) {
            Error e = std::move(cmd).error();
            e.message = fmt::format("t = {:.3f} s, s* = {:.3f} mm: {}", r.t_s, s_cmd, e.message);
            return Unexpected{std::move(e)};
          }
          Axes5 a = *cmd;
          if (per_axis) {
            // The linear axes come from the pose at the linear chain's s* (computed for the
            // rotary angles there); the rotary axes follow their own chain's s*. A mismatch
            // turns the table (or head) away from where the linear axes expect it.
            const double s_rot = b.s_rot[i];
            auto rot = kinematics::axes_for(machine, evaluate(path, s_rot, hint_rot), prev_rot, cfg.ik);
            if (!rot) {
              Error e = std::move(rot).error();
              e.message = fmt::format("t = {:.3f} s, s* = {:.3f} mm: {}", r.t_s, s_rot, e.message);
              return Unexpected{std::move(e)};
            }
            prev_rot = *rot;
            prev_lin = a;
            a.v[3] = (*rot)[3];
            a.v[4] = (*rot)[4];
            s_min = std::min(s_min, s_rot);
            s_max = std::max(s_max, s_rot);
          }
          prev_cmd = a;
          set_axes(b.cmd, i, a);
        }
        b.s_lo[i] = s_min - k_search_margin_mm;
        b.s_hi[i] = s_max + k_search_margin_mm;
      }
    }

    rotary_trig(b.cmd, n);
    if (wcs_deferred) pm.linear_for(xyz(b.cmd), trig, n);
    for (std::size_t k = 0; k < 3; ++k) std::copy_n(b.cmd[k].data(), n, b.tip[k].data());
    pm.forward_tip(tip_xyz, trig, n);

    for (std::size_t i = 0; i < n; ++i) {
      const interp::RefSample& r = b.r[i];
      const Vec3 tip(b.tip[0][i], b.tip[1][i], b.tip[2][i]);
      const ClosestPoint cp = closest_point(path, tip, b.s_lo[i], b.s_hi[i], hint_near);
      const double error = cfg.error_dir ? (tip - cp.point).dot(*cfg.error_dir) : cp.distance_mm;
      // A non-finite tip makes its distance to the path non-finite.
      if (!std::isfinite(error) || !std::isfinite(cp.distance_mm)) {
        return fail(ErrorCode::NotFinite,
                    fmt::format("t = {:.3f} s: the commanded tool tip is not finite", r.t_s));
      }
      if (std::abs(error) > st.max_abs_error_mm) {
        st.max_abs_error_mm = std::abs(error);
        st.max_abs_error_t_s = r.t_s;
        st.max_abs_error_s_mm = cp.s_mm;
        st.max_abs_error_line = path.points[cp.segment].source_line;
        st.max_abs_error_block = path.points[cp.segment].block_number;
      }
      ++st.cycles;
      if (!sink && !with_servo) continue;
      smp.index = r.index;
      smp.t_s = r.t_s;
      smp.s_ref_mm = r.s_mm;
      smp.ref = axes_at(b.ref, i);
      smp.cmd = axes_at(b.cmd, i);
      smp.tip = tip;
      smp.s_near_mm = cp.s_mm;
      smp.error_mm = error;
      smp.distance_mm = cp.distance_mm;
      smp.near_segment = cp.segment;
      smp.line = path.points[cp.segment].source_line;
      if (with_servo) {
        smp.act = servo_bank->step(smp.cmd);
        smp.tip_act =
            pm.forward_tip(smp.act.linear(), kinematics::axis_trig(smp.act[3], smp.act[4]));
        const ClosestPoint ca =
            closest_point(path, smp.tip_act, b.s_lo[i] - act_lag_mm, b.s_hi[i], hint_act);
        smp.distance_act_mm = ca.distance_mm;
        smp.error_act_mm =
            cfg.error_dir ? (smp.tip_act - ca.point).dot(*cfg.error_dir) : ca.distance_mm;
        if (!std::isfinite(smp.error_act_mm)) {
          return fail(ErrorCode::NotFinite,
                      fmt::format("t = {:.3f} s: the actual tool tip (servo) is not finite",
                                  smp.t_s));
        }
        if (std::abs(smp.error_act_mm) > *st.max_abs_error_act_mm) {
          st.max_abs_error_act_mm = std::abs(smp.error_act_mm);
          st.max_abs_error_act_t_s = smp.t_s;
        }
      }
      if (sink) sink(smp);
    }
    if (cfg.progress) cfg.progress(st.cycles, total_cycles);
  }
  return st;
}

}  // namespace rotsync
