#include "rotsync/sim/simulator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "../simd_detail.hpp"
#include "rotsync/interp/feed_profile.hpp"
#include "rotsync/interp/interpolator.hpp"
#include "rotsync/interp/planner.hpp"
#include "rotsync/kinematics/path_ik.hpp"
#include "rotsync/kinematics/prepared.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/servo/servo.hpp"
#include "rotsync/smoothing/box_chain.hpp"
#include "rotsync/smoothing/filter.hpp"

namespace rotsync {
namespace {

using kinematics::Machine;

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
/// plus one cycle for arrivals between cycles), the feed profile before interpolation, or
/// the planner. The run length is checked before any planning that is not cheap.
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
    auto pl = interp::Planner::plan(path, machine, cfg.planner, dt, settle - (span * dt), cfg.ik,
                                    cfg.max_cycles);
    if (!pl) return Unexpected{pl.error()};
    ROTSYNC_TRY(check_run_length(cfg, static_cast<double>(pl->cycle_count())));
    return std::unique_ptr<interp::ReferenceGenerator>(
        std::make_unique<interp::Planner>(std::move(*pl)));
  }
  auto ip = std::make_unique<interp::Interpolator>(
      path, interp::InterpConfig{dt, settle, (span + 1) * dt});
  ROTSYNC_TRY(check_run_length(cfg, ip->cycles()));
  if (!cfg.before) return std::unique_ptr<interp::ReferenceGenerator>(std::move(ip));
  auto fp = interp::FeedProfile::plan(path, machine, *cfg.before, dt, settle, (span + 1) * dt);
  if (!fp) return Unexpected{fp.error()};
  ROTSYNC_TRY(check_run_length(cfg, (fp->motion_time_s() + settle) / dt));
  return std::unique_ptr<interp::ReferenceGenerator>(
      std::make_unique<interp::FeedProfile>(std::move(*fp)));
}

/// An error of kinematics at a cycle, with where it happened.
Unexpected at_cycle(Error e, std::string where) {
  e.message = fmt::format("{}: {}", where, e.message);
  return Unexpected{std::move(e)};
}

constexpr std::size_t k_block = 256;
constexpr double k_search_margin_mm = 1.0;
using Lane = std::array<double, k_block>;

/// One block of cycles, each quantity in its own array (structure of arrays).
struct Block {
  /// The reference samples as columns (with `t` and `s_ref` below): their cycle numbers
  /// and segments.
  std::array<std::size_t, k_block> index, seg;
  std::array<Lane, 5> ref;   ///< reference axes (programmed: the tip until stage 1 ends)
  std::array<Lane, 5> cmd;   ///< commanded axes (WCS programmed: the tip until stage 3)
  std::array<Lane, 3> tip;   ///< commanded tool tip
  std::array<Lane, 4> trig;  ///< cos R1, sin R1, cos R2, sin R2 of `ref` or `cmd`
  Lane s_cmd, s_rot;         ///< WCS: filtered path length (linear, rotary axes' chain)
  Lane s_ref;                ///< the reference's path length
  bool one_segment = false;  ///< every r[i].segment equals r[0].segment
  Lane t;                    ///< the cycle's time
  /// Sample i of the reference.
  [[nodiscard]] interp::RefSample sample(std::size_t i) const {
    return interp::RefSample{index[i], t[i], s_ref[i], seg[i]};
  }
  Lane s_lo, s_hi;  ///< range of the closest-point search
  /// Stage 3b: the closest points of the whole block; `near_one` where every one is on the
  /// hinted straight segment (every range lies inside it).
  bool near_one = false;
  std::array<Lane, 3> near;                   ///< the closest point
  Lane near_s, near_d2;                       ///< its path length and squared distance
  std::array<std::size_t, k_block> near_seg;  ///< its segment
  /// Stage 4's results as columns (SampleColumns; the commanded axes are `cmd`).
  Lane err, err_act;
  std::array<int, k_block> line, ref_line;
  std::array<bool, k_block> rapid;
};

/// The axes' chain over a block, and its AVX2 variant: the same arithmetic element by
/// element (no FMA), the compiler free to use wider registers.
void filter_axes(smoothing::FilterChain<5>& f, const smoothing::FilterChain<5>::Channels& x,
                 std::size_t n) {
  f.step_block(x, n);
}
__attribute__((target("avx2"))) void filter_axes_avx2(smoothing::FilterChain<5>& f,
                                                      const smoothing::FilterChain<5>::Channels& x,
                                                      std::size_t n) {
  f.step_block(x, n);
}

smoothing::FilterChain<5>::Channels channels(std::array<Lane, 5>& a) {
  return {a[0].data(), a[1].data(), a[2].data(), a[3].data(), a[4].data()};
}
kinematics::PointBlock xyz(std::array<Lane, 5>& a) {
  return kinematics::PointBlock{a[0].data(), a[1].data(), a[2].data()};
}
void set_axes(std::array<Lane, 5>& lanes, std::size_t i, const Axes5& a) {
  for (std::size_t k = 0; k < 5; ++k) lanes[k][i] = a[k];
}
Axes5 axes_at(const std::array<Lane, 5>& lanes, std::size_t i) {
  Axes5 a;
  for (std::size_t k = 0; k < 5; ++k) a.v[k] = lanes[k][i];
  return a;
}

}  // namespace

// The stages' block loops are built twice (target_clones, chosen at load time): for AVX2 and
// for the baseline. "avx2" does not enable FMA, so both do the same arithmetic element by
// element and give the same bits; the AVX2 build does it four lanes at a time.
struct Simulator::Workspace {
  Workspace(const Path& p, const Machine& m, SimConfig c, int span_cycles,
            std::unique_ptr<interp::ReferenceGenerator> generator, const Axes5& start)
      : path(p),
        machine(m),
        cfg(std::move(c)),
        per_axis(has_axis_chains(cfg)),
        with_servo(cfg.servo.has_value()),
        span(span_cycles),
        gen(std::move(generator)),
        planner(dynamic_cast<const interp::Planner*>(gen.get())),
        axis_filter(chain_of(cfg, 0)),
        path_filter(chain_of(cfg, 0)),
        pm(m),
        block(std::make_unique<Block>()),
        programmed(p.points.front().rotary.has_value()),
        prev_ref(start),
        prev_cmd(start),
        prev_lin(start),
        prev_rot(start),
        s_hist(static_cast<std::size_t>(span_cycles) + 1, 0.0) {
    wcs_deferred = programmed && (planner || (!per_axis && cfg.scheme == smoothing::Scheme::Wcs));
    axis_filter.reset(start.v);
    if (!per_axis && smoothing::BoxChain::applies(chain_of(cfg, 0))) {
      axis_box.emplace(chain_of(cfg, 0), 5);
      axis_box->reset(start.v.data());
    }
    path_filter.reset({0.0});
    // Per-axis chains (only when configured): one single-channel chain per axis in the MCS
    // scheme; a second path-length chain for the orientation in the WCS scheme.
    if (per_axis) {
      for (std::size_t i = 0; i < 5; ++i) {
        axis_chains.emplace_back(chain_of(cfg, i));
        axis_chains.back().reset({start[i]});
      }
      rot_path_filter.emplace_back(chain_of(cfg, 3));
      rot_path_filter.back().reset({0.0});
    }
    if (with_servo) {
      servo_bank.emplace(*cfg.servo, cfg.filter.cycle_s);
      servo_bank->reset(start);
      act_lag_mm = 5.0 * servo::max_lag_s(*cfg.servo) * max_feed_mm_s(path);
      st.max_abs_error_act_mm = 0.0;
      st.max_abs_error_act_t_s = 0.0;
    }
    st.motion_time_s = gen->motion_time_s();
    if (planner) {
      st.plan = planner->stats();
      // A blend's tip may be nearest anywhere in it.
      for (double a : planner->blended().tip_width()) {
        plan_margin_mm = std::max(plan_margin_mm, 2.0 * a + 1.0);
      }
    }
  }

  /// Stage 1: the next block of reference samples and poses; its size (0 at the end).
  [[gnu::target_clones("avx2", "default")]] Result<std::size_t> reference() {
    Block& b = *block;
    const std::size_t count = gen->next_columns(
        interp::RefColumns{b.index.data(), b.t.data(), b.s_ref.data(), b.seg.data()}, k_block);
    // Whether every sample shares the first one's segment.
    const std::size_t seg0 = count > 0 ? b.seg[0] : 0;
    std::size_t other = 0;
    for (std::size_t i = 0; i < count; ++i) other |= b.seg[i] ^ seg0;
    b.one_segment = other == 0;
    std::size_t n = programmed && programmed_block(count) ? count : 0;
    const auto& sm = path.s_mm;
    for (; n < count; ++n) {
      const interp::RefSample r = b.sample(n);
      // The generator's segment, where s lies strictly inside it: the one position_at finds
      // from any hint (on a boundary the hint decides: it stays).
      const std::size_t rk = r.segment;
      if (rk >= 1 && rk < sm.size() && sm[rk - 1] < r.s_mm && r.s_mm < sm[rk]) {
        hint_ref = rk;
        if (programmed && path.points[rk].arc < 0) {
          // position, tip_at and rotary_at as programmed_block computes them (s inside).
          const PathPoint &pa = path.points[rk - 1], &pb = path.points[rk];
          const double f = (r.s_mm - sm[rk - 1]) / (sm[rk] - sm[rk - 1]);
          b.ref[0][n] = pa.tip.x() + f * (pb.tip.x() - pa.tip.x());
          b.ref[1][n] = pa.tip.y() + f * (pb.tip.y() - pa.tip.y());
          b.ref[2][n] = pa.tip.z() + f * (pb.tip.z() - pa.tip.z());
          b.ref[3][n] = (*pa.rotary)[0] + f * ((*pb.rotary)[0] - (*pa.rotary)[0]);
          b.ref[4][n] = (*pa.rotary)[1] + f * ((*pb.rotary)[1] - (*pa.rotary)[1]);
          continue;
        }
      }
      if (programmed) {
        const PathPosition q = position(r.s_mm, hint_ref);
        const Vec3 tip = tip_at(path, q);
        const std::array<double, 2> rot = rotary_at(path, q);
        set_axes(b.ref, n, Axes5{{tip.x(), tip.y(), tip.z(), rot[0], rot[1]}});
      } else {
        const PathSample ps = evaluate(path, r.s_mm, hint_ref);
        auto ref = kinematics::axes_for(machine, ps, prev_ref, cfg.ik);
        if (!ref) {
          return at_cycle(std::move(ref).error(),
                          fmt::format("t = {:.3f} s, s = {:.3f} mm (line {})", r.t_s, r.s_mm,
                                      path.points[ps.segment].source_line));
        }
        prev_ref = *ref;
        set_axes(b.ref, n, *ref);
      }
    }
    if (n > 0 && programmed) {
      rotary_trig(b.ref, n);
      pm.linear_for(xyz(b.ref), trig(), n);
    }
    return n;
  }

  /// Stage 1 of programmed angles in one loop where every s of the block lies on the hinted
  /// straight segment k (`position`'s fast case, then tip_at and rotary_at: the same
  /// arithmetic element by element, the hint left at k). False (nothing done) otherwise.
  [[gnu::target_clones("avx2", "default")]] bool programmed_block(std::size_t n) {
    Block& b = *block;
    const std::size_t k = hint_ref;
    const auto& s = path.s_mm;
    if (k < 1 || k >= s.size() || path.points[k].arc >= 0) return false;
    const double s0 = s[k - 1], s1 = s[k], len = s1 - s0, length = path.length_mm();
    if (!(len > 0.0) || n == 0) return false;
    // (The block's last s beyond the segment decides it at once: fine blocks.)
    const double last = std::clamp(b.s_ref[n - 1], 0.0, length);
    if (!((s0 <= last) & (last <= s1))) return false;
    double* up = b.s_lo.data();  // scratch until stage 2 sets it
    const double* sr = b.s_ref.data();
    // (Four lanes at a time, the vector extension's: GCC leaves these loops scalar.)
    using simd::V4;
    long inside = 0;
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      // std::clamp(v, 0, length): (v < 0) ? 0 : (length < v) ? length : v
      const V4 v = ROTSYNC_LOAD4(sr + i), upper = length < v ? ROTSYNC_SPLAT4(length) : v;
      const V4 sc = v < 0.0 ? ROTSYNC_SPLAT4(0.0) : upper;
      inside += simd::count4((s0 <= sc) & (sc <= s1));
      simd::store4(up + i, sc);
    }
    for (; i < n; ++i) {
      const double sc = std::clamp(sr[i], 0.0, length);
      inside += static_cast<long>((s0 <= sc) & (sc <= s1));
      up[i] = sc;
    }
    if (inside != static_cast<long>(n)) return false;
    const PathPoint &pa = path.points[k - 1], &pb = path.points[k];
    const double ax = pa.tip.x(), ay = pa.tip.y(), az = pa.tip.z();
    const double dx = pb.tip.x() - ax, dy = pb.tip.y() - ay, dz = pb.tip.z() - az;
    const double r0 = (*pa.rotary)[0], r1 = (*pa.rotary)[1];
    const double d0 = (*pb.rotary)[0] - r0, d1 = (*pb.rotary)[1] - r1;
    double *x = b.ref[0].data(), *y = b.ref[1].data(), *z = b.ref[2].data();
    double *c0 = b.ref[3].data(), *c1 = b.ref[4].data();
    // position_at's std::clamp(f, 0, 1) is a no-op here: s0 <= s <= s1, and rounding is
    // monotone, so 0 <= s - s0 <= len and 0 <= f <= 1.
    for (i = 0; i + 4 <= n; i += 4) {
      const V4 f = (ROTSYNC_LOAD4(up + i) - s0) / len;
      simd::store4(x + i, ax + f * dx), simd::store4(y + i, ay + f * dy);
      simd::store4(z + i, az + f * dz);
      simd::store4(c0 + i, r0 + f * d0), simd::store4(c1 + i, r1 + f * d1);
    }
    for (; i < n; ++i) {
      const double f = (up[i] - s0) / len;
      x[i] = ax + f * dx, y[i] = ay + f * dy, z[i] = az + f * dz;
      c0[i] = r0 + f * d0, c1[i] = r1 + f * d1;
    }
    return true;
  }

  /// Stage 2, MCS: the reference axes through the filters.
  [[gnu::target_clones("avx2", "default")]] void command_mcs(std::size_t n) {
    Block& b = *block;
    if (axis_box) [[likely]] {
      const double* const x[5] = {b.ref[0].data(), b.ref[1].data(), b.ref[2].data(),
                                  b.ref[3].data(), b.ref[4].data()};
      double* const y[5] = {b.cmd[0].data(), b.cmd[1].data(), b.cmd[2].data(), b.cmd[3].data(),
                            b.cmd[4].data()};
      axis_box->step_block(x, y, n);
    } else if (!per_axis) {
      for (std::size_t k = 0; k < 5; ++k) std::copy_n(b.ref[k].data(), n, b.cmd[k].data());
      static const bool avx2 = __builtin_cpu_supports("avx2");
      (avx2 ? filter_axes_avx2 : filter_axes)(axis_filter, channels(b.cmd), n);
    } else {
      for (std::size_t k = 0; k < 5; ++k) {
        std::copy_n(b.ref[k].data(), n, b.cmd[k].data());
        axis_chains[k].step_block({b.cmd[k].data()}, n);
      }
    }
    // s_hist is a ring of span+1 values: the slot written now held s_ref `span` cycles ago
    // (0 before the start, the standstill). It bounds the closest-point search. By runs of
    // slots up to the ring's end (no wrap inside a run).
    for (std::size_t i = 0; i < n;) {
      const std::size_t run = std::min(n - i, s_hist.size() - hist_pos);
      double* h = s_hist.data() + hist_pos;
      for (std::size_t j = 0; j < run; ++j) {
        const double s_ref = b.s_ref[i + j], s_old = h[j];
        h[j] = s_ref;
        b.s_lo[i + j] = std::min(s_old, s_ref) - k_search_margin_mm;
        b.s_hi[i + j] = s_ref + k_search_margin_mm;
      }
      i += run;
      hist_pos += run;
      if (hist_pos == s_hist.size()) hist_pos = 0;
    }
  }

  /// Stage 2, planned: the pose of the planner's blended path at the planned s.
  Result<void> command_planned(std::size_t n) {
    Block& b = *block;
    for (std::size_t i = 0; i < n; ++i) {
      const double s_cmd = b.s_cmd[i] = b.s_ref[i];
      b.s_lo[i] = s_cmd - plan_margin_mm;
      b.s_hi[i] = s_cmd + plan_margin_mm;
    }
    if (programmed) {
      // The blended tip and angles of the block (the planner's verification computes the
      // same); the linear axes follow in stage 3.
      planner->blended().tip_rotary(b.s_cmd.data(), n, hint_cmd, b.cmd[0].data(), b.cmd[1].data(),
                                    b.cmd[2].data(), b.cmd[3].data(), b.cmd[4].data());
      return {};
    }
    for (std::size_t i = 0; i < n; ++i) {
      const double s_cmd = b.s_cmd[i];
      const PathSample ps = planner->blended().at(s_cmd, hint_cmd);
      auto cmd = kinematics::axes_for(machine, ps, prev_cmd, cfg.ik);
      if (!cmd) {
        return at_cycle(std::move(cmd).error(),
                        fmt::format("t = {:.3f} s, s = {:.3f} mm", b.t[i], s_cmd));
      }
      prev_cmd = *cmd;
      set_axes(b.cmd, i, *cmd);
    }
    return {};
  }

  /// Stage 2, WCS: the path length through the filters, then the pose at s*.
  Result<void> command_wcs(std::size_t n) {
    Block& b = *block;
    for (std::size_t i = 0; i < n; ++i) b.s_cmd[i] = b.s_rot[i] = b.s_ref[i];
    path_filter.step_block({b.s_cmd.data()}, n);
    if (per_axis) rot_path_filter[0].step_block({b.s_rot.data()}, n);
    for (std::size_t i = 0; i < n; ++i) {
      const interp::RefSample r = b.sample(i);
      const double s_cmd = b.s_cmd[i];
      double s_min = s_cmd, s_max = s_cmd;
      if (wcs_deferred) {
        const PathPosition q = position(s_cmd, hint_cmd);
        const Vec3 tip = tip_at(path, q);
        const std::array<double, 2> rot = rotary_at(path, q);
        set_axes(b.cmd, i, Axes5{{tip.x(), tip.y(), tip.z(), rot[0], rot[1]}});
      } else {
        auto cmd = kinematics::axes_for(machine, evaluate(path, s_cmd, hint_cmd),
                                        per_axis ? prev_lin : prev_cmd, cfg.ik);
        if (!cmd) {
          return at_cycle(std::move(cmd).error(),
                          fmt::format("t = {:.3f} s, s* = {:.3f} mm", r.t_s, s_cmd));
        }
        Axes5 a = *cmd;
        if (per_axis) {
          // The linear axes come from the pose at the linear chain's s* (computed for the
          // rotary angles there); the rotary axes follow their own chain's s*. A mismatch
          // turns the table (or head) away from where the linear axes expect it.
          const double s_rot = b.s_rot[i];
          auto rot =
              kinematics::axes_for(machine, evaluate(path, s_rot, hint_rot), prev_rot, cfg.ik);
          if (!rot) {
            return at_cycle(std::move(rot).error(),
                            fmt::format("t = {:.3f} s, s* = {:.3f} mm", r.t_s, s_rot));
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
    return {};
  }

  /// Stage 3: linear commanded axes of programmed angles (deferred WCS), commanded tips.
  void tips(std::size_t n) {
    Block& b = *block;
    rotary_trig(b.cmd, n);
    if (wcs_deferred) pm.linear_for(xyz(b.cmd), trig(), n);
    for (std::size_t k = 0; k < 3; ++k) std::copy_n(b.cmd[k].data(), n, b.tip[k].data());
    pm.forward_tip(kinematics::PointBlock{b.tip[0].data(), b.tip[1].data(), b.tip[2].data()},
                   trig(), n);
  }

  /// Stage 3b: the closest point of every tip of the block (`nearest`'s answers, bit for
  /// bit, the hint carried from cycle to cycle). Where each range lies inside the hinted
  /// straight segment k (nearest's fast case), one vectorised loop with its arithmetic
  /// element by element (the hint left at k: `near_one`); else `closest_points`.
  [[gnu::target_clones("avx2", "default")]] void near_block(std::size_t n) {
    Block& b = *block;
    b.near_one = false;
    const std::size_t k = hint_near;
    const auto& s = path.s_mm;
    double *nx = b.near[0].data(), *ny = b.near[1].data(), *nz = b.near[2].data();
    double *ns = b.near_s.data(), *nd = b.near_d2.data();
    const double *px = b.tip[0].data(), *py = b.tip[1].data(), *pz = b.tip[2].data();
    long outside = 1;
    if (k >= 1 && k < s.size() && path.points[k].arc < 0) {
      outside = 0;
      const double s0 = s[k - 1], s1 = s[k];
      const double *sl = b.s_lo.data(), *sh = b.s_hi.data();
      long inside = 0;
      std::size_t i = 0;
      for (; i + 4 <= n; i += 4) {  // std::max(0.0, lo) is (0 < lo) ? lo : 0
        const simd::V4 lo4 = ROTSYNC_LOAD4(sl + i);
        const simd::V4 lo = 0.0 < lo4 ? lo4 : ROTSYNC_SPLAT4(0.0);
        inside += simd::count4((s0 < lo) & (ROTSYNC_LOAD4(sh + i) < s1));
      }
      for (; i < n; ++i) {
        const double lo = std::max(0.0, sl[i]);
        inside += static_cast<long>((s0 < lo) & (sh[i] < s1));
      }
      outside = static_cast<long>(n) - inside;
    }
    if (outside != 0) {
      closest_points(path, ClosestQueries{px, py, pz, b.s_lo.data(), b.s_hi.data(), n}, hint_near,
                     ClosestColumns{nx, ny, nz, ns, nd, b.near_seg.data()});
      return;
    }
    const double s0 = s[k - 1], s1 = s[k];
    const Vec3& a = path.points[k - 1].tip;
    const Vec3 ab = path.points[k].tip - a;
    const double len = s1 - s0;  // > 0: the range lies inside
    const double len2 = len * len;
    const double ax = a.x(), ay = a.y(), az = a.z(), bx = ab.x(), by = ab.y(), bz = ab.z();
    // std::min(std::max(q, 0.0), 1.0) (kept, not std::clamp) is (1 < m) ? 1 : m with
    // m = (q < 0) ? 0 : q; the distance's root is taken in near_of.
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      using simd::V4;
      const V4 x = ROTSYNC_LOAD4(px + i), y = ROTSYNC_LOAD4(py + i), z = ROTSYNC_LOAD4(pz + i);
      const V4 q = ((x - ax) * bx + (y - ay) * by + (z - az) * bz) / len2;
      const V4 m = q < 0.0 ? ROTSYNC_SPLAT4(0.0) : q;
      const V4 u = 1.0 < m ? ROTSYNC_SPLAT4(1.0) : m;
      const V4 cx = ax + u * bx, cy = ay + u * by, cz = az + u * bz;
      const V4 ex = x - cx, ey = y - cy, ez = z - cz;
      simd::store4(nx + i, cx), simd::store4(ny + i, cy), simd::store4(nz + i, cz);
      simd::store4(ns + i, s0 + u * len);
      simd::store4(nd + i, ex * ex + ey * ey + ez * ez);
    }
    for (; i < n; ++i) {
      const double dot = (px[i] - ax) * bx + (py[i] - ay) * by + (pz[i] - az) * bz;
      const double u = std::min(std::max(dot / len2, 0.0), 1.0);
      const double cx = ax + u * bx, cy = ay + u * by, cz = az + u * bz;
      const double ex = px[i] - cx, ey = py[i] - cy, ez = pz[i] - cz;
      nx[i] = cx, ny[i] = cy, nz[i] = cz;
      ns[i] = s0 + u * len;
      nd[i] = ex * ex + ey * ey + ez * ez;
    }
    std::fill_n(b.near_seg.begin(), n, k);
    // A non-finite tip gives a non-finite distance here as there: measure fails on it.
    b.near_one = true;
  }

  /// The closest point of cycle i's tip (stage 3b's).
  [[nodiscard]] ClosestPoint near_of(std::size_t i) const {
    const Block& b = *block;
    ClosestPoint cp;
    cp.point = Vec3(b.near[0][i], b.near[1][i], b.near[2][i]);
    cp.s_mm = b.near_s[i];
    cp.distance_mm = std::sqrt(b.near_d2[i]);
    cp.segment = b.near_seg[i];
    return cp;
  }

  /// Stages 1 to 3 of the next block; false at the end of the run.
  [[gnu::target_clones("avx2", "default")]] Result<bool> next_block() {
    auto got = reference();
    if (!got) return Unexpected{got.error()};
    n_block = *got;
    i_block = 0;
    if (n_block == 0) return false;
    if (cfg.scheme == smoothing::Scheme::Mcs) {
      command_mcs(n_block);
    } else if (planner) {
      ROTSYNC_TRY(command_planned(n_block));
    } else {
      ROTSYNC_TRY(command_wcs(n_block));
    }
    tips(n_block);
    near_block(n_block);
    return true;
  }

  /// Stage 4 for cycle i of the block: contour error and stats; with `out`, the whole
  /// sample (and the servo, which runs only then: `full` is set whenever there is one).
  /// False with `failure` set on an error (no Result per cycle: its Error is not free).
  [[nodiscard]] [[gnu::always_inline]] bool measure(std::size_t i, Sample* out) {
    Block& b = *block;
    const interp::RefSample r = b.sample(i);
    const Vec3 tip(b.tip[0][i], b.tip[1][i], b.tip[2][i]);
    const ClosestPoint cp = near_of(i);
    const double error = cfg.error_dir ? (tip - cp.point).dot(*cfg.error_dir) : cp.distance_mm;
    // A non-finite tip makes its distance to the path non-finite.
    if (!std::isfinite(error) || !std::isfinite(cp.distance_mm)) {
      return failed(ErrorCode::NotFinite,
                    fmt::format("t = {:.3f} s: the commanded tool tip is not finite", r.t_s));
    }
    const std::size_t seg = segment_of(r);
    const bool rapid =
        seg > 0 && path.points[seg].motion == Motion::Rapid && r.t_s < st.motion_time_s - 1e-9;
    if (rapid) {
      ++st.rapid_cycles;
    } else if (std::abs(error) > st.max_abs_error_mm) {
      st.max_abs_error_mm = std::abs(error);
      st.max_abs_error_t_s = r.t_s;
      st.max_abs_error_s_mm = cp.s_mm;
      st.max_abs_error_line = path.points[cp.segment].source_line;
      st.max_abs_error_block = path.points[cp.segment].block_number;
    }
    ++st.cycles;
    const int line = path.points[cp.segment].source_line;
    const int ref_line = path.points[seg].source_line;
    b.err[i] = error;
    b.line[i] = line;
    b.ref_line[i] = ref_line;
    b.rapid[i] = rapid;
    if (out == nullptr) return true;
    Sample& smp = *out;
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
    smp.line = line;
    smp.ref_segment = seg;
    smp.ref_line = ref_line;
    smp.feed_mm_s = seg > 0 ? path.points[seg].feed_mm_s : 0.0;
    smp.rapid = rapid;
    if (with_servo) {
      smp.act = servo_bank->step(smp.cmd);
      smp.tip_act = pm.forward_tip(smp.act.linear(), kinematics::axis_trig(smp.act[3], smp.act[4]));
      const ClosestPoint ca = nearest(smp.tip_act, b.s_lo[i] - act_lag_mm, b.s_hi[i], hint_act);
      smp.distance_act_mm = ca.distance_mm;
      smp.error_act_mm =
          cfg.error_dir ? (smp.tip_act - ca.point).dot(*cfg.error_dir) : ca.distance_mm;
      b.err_act[i] = smp.error_act_mm;
      if (!std::isfinite(smp.error_act_mm)) {
        return failed(
            ErrorCode::NotFinite,
            fmt::format("t = {:.3f} s: the actual tool tip (servo) is not finite", smp.t_s));
      }
      if (!rapid && std::abs(smp.error_act_mm) > *st.max_abs_error_act_mm) {
        st.max_abs_error_act_mm = std::abs(smp.error_act_mm);
        st.max_abs_error_act_t_s = smp.t_s;
      }
    }
    return true;
  }

  /// Stage 4 without a sample or a servo for cycles first.. n - 1 of a block whose closest
  /// points stage 3b found: `measure`'s arithmetic element by element, its stats
  /// from the block's extremes (the first cycle that reaches the block's largest |error|, as
  /// measure's strict comparison keeps). False, with nothing changed, where a value is not
  /// finite (measure then reports the cycle).
  // (Not [[nodiscard]]: clang does not combine it with target_clones.)
  [[gnu::target_clones("avx2", "default")]] bool measure_block(std::size_t first, std::size_t n) {
    Block& b = *block;
    const double *tx = b.tip[0].data(), *ty = b.tip[1].data(), *tz = b.tip[2].data();
    const double *nx = b.near[0].data(), *ny = b.near[1].data(), *nz = b.near[2].data();
    const double* d2 = b.near_d2.data();
    double* err = b.err.data();
    if (cfg.error_dir) {
      // Eigen's Vec3 dot as it evaluates: (x·ux + y·uy) + z·uz.
      const double ux = cfg.error_dir->x(), uy = cfg.error_dir->y(), uz = cfg.error_dir->z();
      std::size_t i = first;
      for (; i + 4 <= n; i += 4) {
        simd::store4(err + i, ((ROTSYNC_LOAD4(tx + i) - ROTSYNC_LOAD4(nx + i)) * ux +
                               (ROTSYNC_LOAD4(ty + i) - ROTSYNC_LOAD4(ny + i)) * uy) +
                                  (ROTSYNC_LOAD4(tz + i) - ROTSYNC_LOAD4(nz + i)) * uz);
      }
      for (; i < n; ++i) {
        err[i] = ((tx[i] - nx[i]) * ux + (ty[i] - ny[i]) * uy) + (tz[i] - nz[i]) * uz;
      }
    } else {
      for (std::size_t i = first; i < n; ++i) err[i] = std::sqrt(d2[i]);
    }
    // Not finite: all exponent bits set (the distance's root is finite where d2 is).
    constexpr std::uint64_t k_exp = 0x7FF0'0000'0000'0000ULL;
    std::uint64_t bad = 0;
    std::size_t i0 = first;
    {
      const simd::M4 exp4 = {static_cast<long>(k_exp), static_cast<long>(k_exp),
                             static_cast<long>(k_exp), static_cast<long>(k_exp)};
      simd::M4 any = {};
      for (; i0 + 4 <= n; i0 += 4) {
        any |=
            ((ROTSYNC_BITS4(err + i0) & exp4) == exp4) | ((ROTSYNC_BITS4(d2 + i0) & exp4) == exp4);
      }
      bad = static_cast<std::uint64_t>(any[0] | any[1] | any[2] | any[3]);
    }
    for (std::size_t i = i0; i < n; ++i) {
      bad |= static_cast<std::uint64_t>((std::bit_cast<std::uint64_t>(err[i]) & k_exp) == k_exp) |
             static_cast<std::uint64_t>((std::bit_cast<std::uint64_t>(d2[i]) & k_exp) == k_exp);
    }
    if (bad != 0) return false;
    const std::size_t* near_seg = b.near_seg.data();
    if (b.near_one) {
      std::fill(b.line.begin() + first, b.line.begin() + n,
                path.points[near_seg[first]].source_line);
    } else {
      for (std::size_t i = first; i < n; ++i) b.line[i] = path.points[near_seg[i]].source_line;
    }
    const double t_rapid = st.motion_time_s - 1e-9;
    double worst = -1.0;
    std::size_t rapid_count = 0;
    // The common case: every reference of the block on one known feed segment.
    const std::size_t seg0 = b.seg[first];
    bool one_feed = seg0 != interp::RefSample::k_segment_unknown &&
                    !(seg0 > 0 && path.points[seg0].motion == Motion::Rapid);
    if (first == 0) {
      one_feed &= b.one_segment;  // stage 1's finding for the whole block
    } else {
      for (std::size_t i = first; i < n; ++i) one_feed &= b.seg[i] == seg0;
    }
    if (one_feed) {
      std::fill(b.ref_line.begin() + first, b.ref_line.begin() + n, path.points[seg0].source_line);
      std::fill(b.rapid.begin() + first, b.rapid.begin() + n, false);
      // The largest |error| (no NaN here, and |x| has no -0: any order gives its bits).
      std::size_t i = first;
      simd::V4 w4 = ROTSYNC_SPLAT4(worst);
      for (; i + 4 <= n; i += 4) {
        // |x|: the sign bit cleared, as std::abs
        constexpr long k_abs = 0x7FFF'FFFF'FFFF'FFFFL;
        const simd::M4 m = ROTSYNC_BITS4(err + i) & simd::M4{k_abs, k_abs, k_abs, k_abs};
        const simd::V4 e = reinterpret_cast<const simd::V4p*>(&m)->v;
        w4 = e > w4 ? e : w4;
      }
      for (std::size_t l = 0; l < 4; ++l) worst = w4[l] > worst ? w4[l] : worst;
      for (; i < n; ++i) {
        const double e = std::abs(err[i]);
        worst = e > worst ? e : worst;
      }
    }
    for (std::size_t i = one_feed ? n : first; i < n; ++i) {
      const std::size_t seg = segment_of(b.sample(i));
      const PathPoint& pt = path.points[seg];
      const bool rapid = seg > 0 && pt.motion == Motion::Rapid && b.t[i] < t_rapid;
      rapid_count += rapid;
      b.ref_line[i] = pt.source_line;
      b.rapid[i] = rapid;
      const double e = rapid ? -1.0 : std::abs(err[i]);
      worst = e > worst ? e : worst;
    }
    st.rapid_cycles += rapid_count;
    st.cycles += n - first;
    if (worst > st.max_abs_error_mm) {
      std::size_t i = first;
      while (b.rapid[i] || std::abs(err[i]) != worst) ++i;
      st.max_abs_error_mm = worst;
      st.max_abs_error_t_s = b.t[i];
      st.max_abs_error_s_mm = b.near_s[i];
      st.max_abs_error_line = b.line[i];
      st.max_abs_error_block = path.points[near_seg[i]].block_number;
    }
    return true;
  }

  /// `position_at`, without the call where s lies on the hinted segment (the same
  /// arithmetic: the search would stay there).
  [[nodiscard]] PathPosition position(double s_mm, std::size_t& hint) const {
    const std::size_t k = hint;
    const auto& s = path.s_mm;
    const double sc = std::clamp(s_mm, 0.0, path.length_mm());
    if (k >= 1 && k < s.size() && s[k - 1] <= sc && sc <= s[k]) [[likely]] {
      const double s0 = s[k - 1], len = s[k] - s0;
      return {k, len > 0.0 ? std::clamp((sc - s0) / len, 0.0, 1.0) : 1.0};
    }
    return position_at(path, s_mm, hint);
  }

  /// `closest_point`, without the call where the range lies inside the hinted straight
  /// segment: closest_point then visits that segment alone, with this arithmetic.
  [[nodiscard]] ClosestPoint nearest(const Vec3& p, double s_lo_mm, double s_hi_mm,
                                     std::size_t& hint) const {
    const std::size_t k = hint;
    const auto& s = path.s_mm;
    if (k >= 1 && k < s.size() && s[k - 1] < std::max(0.0, s_lo_mm) && s_hi_mm < s[k] &&
        path.points[k].arc < 0) [[likely]] {
      const Vec3& a = path.points[k - 1].tip;
      const Vec3 ab = path.points[k].tip - a;
      const double len = s[k] - s[k - 1];
      const double u = len > 0.0 ? std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
      const double d2 = (p - (a + u * ab)).squaredNorm();
      if (d2 < std::numeric_limits<double>::infinity()) [[likely]] {
        ClosestPoint best;
        best.point = a + u * (path.points[k].tip - a);
        best.s_mm = s[k - 1] + u * len;
        best.distance_mm = std::sqrt(d2);
        best.segment = k;
        return best;
      }
    }
    return closest_point(path, p, s_lo_mm, s_hi_mm, hint);
  }

  /// Cycles first.. first + n - 1 of the block as columns.
  [[nodiscard]] SampleColumns columns(std::size_t first, std::size_t n) const {
    const Block& b = *block;
    SampleColumns c;
    c.n = n;
    c.finite = true;  // measure and measure_block hand over only finite tips
    c.t_s = b.t.data() + first;
    c.error_mm = b.err.data() + first;
    c.error_act_mm = with_servo ? b.err_act.data() + first : nullptr;
    for (std::size_t k = 0; k < 5; ++k) c.cmd[k] = b.cmd[k].data() + first;
    c.line = b.line.data() + first;
    c.ref_line = b.ref_line.data() + first;
    c.rapid = b.rapid.data() + first;
    c.near_segment = b.near_seg.data() + first;
    return c;
  }

  bool failed(ErrorCode code, std::string message) {
    failure = Error{code, std::move(message), {}};
    return false;
  }

  /// The reference's segment: the generator's, else the first segment ending at or after
  /// its s (0 at the start point).
  std::size_t segment_of(const interp::RefSample& r) {
    if (r.segment != interp::RefSample::k_segment_unknown) return r.segment;
    const auto& s = path.s_mm;
    if (s.size() < 2 || r.s_mm <= s.front()) return hint_seg = 0;
    hint_seg = std::clamp<std::size_t>(hint_seg, 1, s.size() - 1);
    while (hint_seg > 1 && s[hint_seg - 1] >= r.s_mm) --hint_seg;
    while (hint_seg + 1 < s.size() && s[hint_seg] < r.s_mm) ++hint_seg;
    return hint_seg;
  }

  void rotary_trig(const std::array<Lane, 5>& axes, std::size_t n) {
    Block& b = *block;
    kinematics::axis_trig(axes[3].data(), axes[4].data(), n, b.trig[0].data(), b.trig[1].data(),
                          b.trig[2].data(), b.trig[3].data());
  }
  [[nodiscard]] kinematics::TrigBlock trig() const {
    Block& b = *block;
    return kinematics::TrigBlock{{b.trig[0].data(), b.trig[2].data()},
                                 {b.trig[1].data(), b.trig[3].data()}};
  }

  const Path& path;
  const Machine& machine;
  const SimConfig cfg;  ///< resolved (constant-acceleration stages at the path's feed)
  const bool per_axis;
  const bool with_servo;
  const int span;
  std::unique_ptr<interp::ReferenceGenerator> gen;  ///< one code path for every generator
  const interp::Planner* planner;                   ///< the generator if the scheme is planned
  smoothing::FilterChain<5> axis_filter;
  std::optional<smoothing::BoxChain> axis_box;  ///< the axes' chain if all moving averages
  smoothing::FilterChain<1> path_filter;
  std::vector<smoothing::FilterChain<1>> axis_chains;
  std::vector<smoothing::FilterChain<1>> rot_path_filter;
  std::optional<servo::ServoBank> servo_bank;
  double act_lag_mm = 0.0;
  const kinematics::PreparedMachine pm;  // axes decided once for the whole run
  std::unique_ptr<Block> block;
  std::size_t n_block = 0, i_block = 0;  ///< cycles in the block, the next one to measure
  const bool programmed;
  bool wcs_deferred = false;
  std::size_t hint_ref = 1, hint_cmd = 1, hint_rot = 1, hint_near = 1, hint_act = 1;
  std::size_t hint_seg = 0;
  Axes5 prev_ref, prev_cmd, prev_lin, prev_rot;
  std::vector<double> s_hist;
  std::size_t hist_pos = 0;
  double plan_margin_mm = k_search_margin_mm;
  SimStats st;
  Error failure;  ///< why `measure` returned false
};

Result<Simulator> Simulator::create(const Path& path, const Machine& machine,
                                    const SimConfig& cfg_in) {
  ROTSYNC_TRY(validate(cfg_in));
  ROTSYNC_TRY(kinematics::validate(machine));
  auto resolved = resolve_feed(cfg_in, max_feed_mm_s(path));
  if (!resolved) return Unexpected{resolved.error()};
  const SimConfig& cfg = *resolved;
  const double dt = cfg.filter.cycle_s;
  const int span = smoothing::span_cycles(longest_chain(cfg));
  const double servo_settle = cfg.servo ? servo::settle_time_s(*cfg.servo) : 0.0;
  const double settle = (span + 2) * dt + cfg.extra_settle_s + servo_settle;
  auto generator = make_reference(path, machine, cfg, dt, settle, span);
  if (!generator) return Unexpected{generator.error()};
  // Start pose: standstill before the program.
  std::size_t hint = 1;
  const PathSample start = evaluate(path, 0.0, hint);
  Axes5 seed;
  if (start.rotary) seed.v[3] = (*start.rotary)[0], seed.v[4] = (*start.rotary)[1];
  auto a0 = kinematics::axes_for(machine, start, seed, cfg.ik);
  if (!a0) return at_cycle(std::move(a0).error(), "t = 0.000 s, s = 0.000 mm (start of the path)");
  return Simulator(std::make_unique<Workspace>(path, machine, std::move(*resolved), span,
                                               std::move(*generator), *a0));
}

Simulator::Simulator(std::unique_ptr<Workspace> w) : w_(std::move(w)) {}
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;
Simulator::~Simulator() = default;

Result<bool> Simulator::step(Sample& out) {
  Workspace& w = *w_;
  if (w.i_block == w.n_block) {
    auto more = w.next_block();
    if (!more) return Unexpected{more.error()};
    if (!*more) return false;
  }
  if (!w.measure(w.i_block++, &out)) return Unexpected{w.failure};
  return true;
}

Result<SimStats> Simulator::run(const SampleSink& sink) {
  if (!sink) return run_blocks({});
  return run_blocks([&sink](std::span<const Sample> block) {
    for (const Sample& s : block) sink(s);
  });
}

Result<SimStats> Simulator::run_blocks(const SampleBlockSink& sink) {
  return run_columns({}, sink);
}

Result<SimStats> Simulator::run_columns(const SampleColumnsSink& columns,
                                        const SampleBlockSink& sink) {
  Workspace& w = *w_;
  // What the sink sees, filled only when there is a sink or a servo (which runs in measure).
  std::unique_ptr<Sample[]> samples;
  if (sink || w.with_servo) samples = std::make_unique<Sample[]>(k_block);
  // Cycles first..last of the block to the sinks.
  const auto hand_over = [&](std::size_t first, std::size_t last) {
    if (columns) columns(w.columns(first, last - first));
    if (sink) sink({&samples[first], last - first});
  };
  for (;;) {
    if (w.i_block == w.n_block) {
      auto more = w.next_block();
      if (!more) return Unexpected{more.error()};
      if (!*more) break;
    }
    const std::size_t first = w.i_block;
    if (!samples && !w.with_servo && w.measure_block(first, w.n_block)) {
      w.i_block = w.n_block;
    }
    for (; w.i_block < w.n_block; ++w.i_block) {
      if (!w.measure(w.i_block, samples ? &samples[w.i_block] : nullptr)) {
        if (w.i_block > first) hand_over(first, w.i_block);
        return Unexpected{w.failure};
      }
    }
    hand_over(first, w.n_block);
    if (w.cfg.progress) w.cfg.progress(w.st.cycles, w.gen->cycle_count());  // once a block
  }
  return w.st;
}

const SimStats& Simulator::stats() const noexcept { return w_->st; }

const SimConfig& Simulator::config() const noexcept { return w_->cfg; }

std::size_t Simulator::cycle_count() const noexcept { return w_->gen->cycle_count(); }

Result<SimStats> simulate(const Path& path, const Machine& machine, const SimConfig& cfg,
                          const SampleSink& sink) {
  auto sim = Simulator::create(path, machine, cfg);
  if (!sim) return Unexpected{sim.error()};
  return sim->run(sink);
}

Result<SimStats> simulate_blocks(const Path& path, const Machine& machine, const SimConfig& cfg,
                                 const SampleBlockSink& sink) {
  auto sim = Simulator::create(path, machine, cfg);
  if (!sim) return Unexpected{sim.error()};
  return sim->run_blocks(sink);
}

Result<SimStats> simulate_columns(const Path& path, const Machine& machine, const SimConfig& cfg,
                                  const SampleColumnsSink& columns,
                                  const SampleBlockSink& samples) {
  auto sim = Simulator::create(path, machine, cfg);
  if (!sim) return Unexpected{sim.error()};
  return sim->run_columns(columns, samples);
}

}  // namespace rotsync
