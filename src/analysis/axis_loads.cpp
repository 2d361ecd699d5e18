#include "rotsync/analysis/axis_loads.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>

#include "../simd_detail.hpp"

namespace rotsync::analysis {
namespace {

constexpr double k_limit_slack = 1e-9;   // relative slack when comparing with a limit
constexpr double k_travel_slack = 1e-9;  // mm or rad beyond a travel limit
constexpr long k_sign_bit = static_cast<long>(0x8000'0000'0000'0000ULL);

bool exceeds(double peak, double limit) {
  return limit > 0.0 && peak > limit * (1.0 + k_limit_slack);
}

double ratio(double peak, double limit) { return limit > 0.0 ? peak / limit : 0.0; }

/// The extremes of one axis over a block: travel (lo, hi) and the largest |v|, |a|, |j|.
struct Extremes {
  double lo, hi, v = 0.0, a = 0.0, j = 0.0;
};

/// Backward differences of one axis' n positions q (q0, v0, a0: the values before the block)
/// into v, a, j, and their extremes. Inlined into a baseline and an AVX2 variant: the same
/// arithmetic element by element (subtractions, products, exact min/max), twice as wide.
[[gnu::always_inline]] inline Extremes differences_body(const double* q, std::size_t n, double q0,
                                                        double v0, double a0, double inv, double* v,
                                                        double* a, double* j) {
  // The first three with the values before the block, then one pass that takes each
  // difference from the positions (v[k - 1] and v[k - 2] again, the same arithmetic: the
  // same bits as the value stored before) and the extremes with it.
  // From 0 for the magnitudes (a NaN difference, of an overflow, is never a peak).
  double lo = q[0], hi = q[0], mv = 0.0, ma = 0.0, mj = 0.0;
  const std::size_t head = std::min<std::size_t>(n, 3);
  for (std::size_t k = 0; k < head; ++k) {
    v[k] = (q[k] - (k == 0 ? q0 : q[k - 1])) * inv;
    a[k] = (v[k] - (k == 0 ? v0 : v[k - 1])) * inv;
    j[k] = (a[k] - (k == 0 ? a0 : a[k - 1])) * inv;
    lo = q[k] < lo ? q[k] : lo;
    hi = q[k] > hi ? q[k] : hi;
    const double av = std::abs(v[k]), aa = std::abs(a[k]), aj = std::abs(j[k]);
    mv = av > mv ? av : mv;
    ma = aa > ma ? aa : ma;
    mj = aj > mj ? aj : mj;
  }
#pragma omp simd reduction(min : lo) reduction(max : hi, mv, ma, mj)
  for (std::size_t k = 3; k < n; ++k) {
    const double vk = (q[k] - q[k - 1]) * inv, v1 = (q[k - 1] - q[k - 2]) * inv,
                 v2 = (q[k - 2] - q[k - 3]) * inv;
    const double ak = (vk - v1) * inv, a1 = (v1 - v2) * inv;
    const double jk = (ak - a1) * inv;
    v[k] = vk, a[k] = ak, j[k] = jk;
    lo = q[k] < lo ? q[k] : lo;
    hi = q[k] > hi ? q[k] : hi;
    const double av = std::abs(vk), aa = std::abs(ak), aj = std::abs(jk);
    mv = av > mv ? av : mv;
    ma = aa > ma ? aa : ma;
    mj = aj > mj ? aj : mj;
  }
  return Extremes{lo, hi, mv, ma, mj};
}

Extremes differences(const double* q, std::size_t n, double q0, double v0, double a0, double inv,
                     double* v, double* a, double* j) {
  return differences_body(q, n, q0, v0, a0, inv, v, a, j);
}

__attribute__((target("avx2"))) Extremes differences_avx2(const double* q, std::size_t n, double q0,
                                                          double v0, double a0, double inv,
                                                          double* v, double* a, double* j) {
  return differences_body(q, n, q0, v0, a0, inv, v, a, j);
}

/// True if all n values of q have the bits of q0 (a finite q0: the caller checked finiteness).
bool holds(const double* q, std::size_t n, double q0) {
  const std::uint64_t b0 = std::bit_cast<std::uint64_t>(q0);
  std::uint64_t diff = 0;
  for (std::size_t k = 0; k < n; ++k) diff |= std::bit_cast<std::uint64_t>(q[k]) ^ b0;
  return diff == 0;
}

}  // namespace

double AxisLoad::worst_ratio() const {
  return std::max({ratio(velocity.value, limit_velocity), ratio(accel.value, limit_accel),
                   ratio(jerk.value, limit_jerk)});
}

bool AxisLoads::dynamic_exceeded() const {
  if (nonfinite_samples > 0) return true;  // unknown is not within
  for (const AxisLoad& a : axis) {
    if (a.velocity_exceeded || a.accel_exceeded || a.jerk_exceeded) return true;
  }
  return false;
}

AxisLoadAccumulator::AxisLoadAccumulator(const kinematics::Machine& m, double cycle_s)
    : inv_cycle_(1.0 / cycle_s) {
  loads_.cycle_s = cycle_s;
  for (auto& a : last_) a.fill(std::numeric_limits<std::size_t>::max());
  const auto names = m.axis_names();
  for (std::size_t i = 0; i < 5; ++i) {
    AxisLoad& a = loads_.axis[i];
    a.name = names[i];
    a.rotary = i >= 3;
    if (i < 3) {
      const auto& l = m.linear[i];
      a.limit_velocity = l.max_velocity_mm_s;
      a.limit_accel = l.max_accel_mm_s2;
      a.limit_jerk = l.max_jerk_mm_s3;
      lin_travel_[i] = {l.min_mm, l.max_mm};
    } else {
      const auto& r = m.rotary[i - 3];
      a.limit_velocity = r.max_velocity_rad_s;
      a.limit_accel = r.max_accel_rad_s2;
      a.limit_jerk = r.max_jerk_rad_s3;
      rot_travel_[i - 3] = {r.min_rad, r.max_rad};
    }
    Thresholds& th = thresholds_[i];
    std::tie(th.lo, th.hi) = i >= 3 ? rot_travel_[i - 3] : lin_travel_[i];
    th.below = th.lo - k_travel_slack;
    th.above = th.hi + k_travel_slack;
    // exceeds(p, limit) as one comparison p > threshold (no limit: never).
    auto threshold = [](double limit) {
      return limit > 0.0 ? limit * (1.0 + k_limit_slack) : std::numeric_limits<double>::infinity();
    };
    th.velocity = threshold(a.limit_velocity);
    th.accel = threshold(a.limit_accel);
    th.jerk = threshold(a.limit_jerk);
  }
}

void AxisLoadAccumulator::exceed(std::size_t axis, LimitExceedance::Quantity q, double value,
                                 double limit, double t_s, int line, bool rapid) {
  auto& events = loads_.exceedances;
  std::size_t& last = last_[axis][static_cast<std::size_t>(q)];
  if (last < events.size() && events[last].line == line && events[last].rapid == rapid) {
    LimitExceedance& e = events[last];
    const bool further = q == LimitExceedance::Quantity::Travel
                             ? std::abs(value - limit) > std::abs(e.value - e.limit)
                             : value > e.value;
    if (further) e.value = value, e.limit = limit, e.t_s = t_s;
    return;
  }
  last = events.size();
  events.push_back({axis, q, value, limit, t_s, line, rapid});
}

void AxisLoadAccumulator::add_one(double t_s, const Axes5& cmd, int line, bool rapid,
                                  int block_line) {
  if (block_line < 0) block_line = line;
  if (!std::isfinite(t_s) ||
      !std::all_of(cmd.v.begin(), cmd.v.end(), [](double x) { return std::isfinite(x); })) {
    // Never folded into the peaks (an inf would hide every comparison): counted, and
    // `finish` reports the loads as not within the limits.
    if (loads_.nonfinite_samples++ == 0) first_nonfinite_t_s_ = t_s;
    return;
  }
  if (n_ >= 3) {
    add_steady(t_s, cmd, line, rapid, block_line);
    return;
  }
  const double inv = inv_cycle_;
  for (std::size_t i = 0; i < 5; ++i) {
    AxisLoad& L = loads_.axis[i];
    const double q = cmd[i];
    using Q = LimitExceedance::Quantity;
    const auto [lo, hi] = i >= 3 ? rot_travel_[i - 3] : lin_travel_[i];
    if (q < lo - k_travel_slack) exceed(i, Q::Travel, q, lo, t_s, block_line, rapid);
    if (q > hi + k_travel_slack) exceed(i, Q::Travel, q, hi, t_s, block_line, rapid);
    if (n_ == 0) {
      L.min_pos = L.max_pos = q;
      L.min_pos_line = L.max_pos_line = line;
    } else {
      if (q < L.min_pos) L.min_pos = q, L.min_pos_line = line;
      if (q > L.max_pos) L.max_pos = q, L.max_pos_line = line;
    }
    if (n_ >= 1) {
      const double v = (q - q_[i]) * inv;
      if (std::abs(v) > L.velocity.value) L.velocity = {std::abs(v), t_s, line};
      if (exceeds(std::abs(v), L.limit_velocity)) {
        exceed(i, Q::Velocity, std::abs(v), L.limit_velocity, t_s, block_line, rapid);
      }
      if (n_ >= 2) {
        const double a = (v - v_[i]) * inv;
        if (std::abs(a) > L.accel.value) L.accel = {std::abs(a), t_s, line};
        if (exceeds(std::abs(a), L.limit_accel)) {
          exceed(i, Q::Accel, std::abs(a), L.limit_accel, t_s, block_line, rapid);
        }
        a_[i] = a;
      }
      v_[i] = v;
    }
    q_[i] = q;
  }
  ++n_;
}

void AxisLoadAccumulator::add_steady(double t_s, const Axes5& cmd, int line, bool rapid,
                                     int block_line) {
  // The same differences and comparisons as `add`'s first cycles, with velocity,
  // acceleration and jerk all defined: the five axes' values first (one loop the compiler
  // vectorises), then only the comparisons that can change something, against thresholds
  // prepared in the constructor (`exceeds` as one comparison, travel with its slack).
  const double inv = inv_cycle_;
  std::array<double, 5> q, v, a, j;
  for (std::size_t i = 0; i < 5; ++i) {
    q[i] = cmd[i];
    v[i] = (q[i] - q_[i]) * inv;
    a[i] = (v[i] - v_[i]) * inv;
    j[i] = (a[i] - a_[i]) * inv;
  }
  q_ = q, v_ = v, a_ = a;
  using Q = LimitExceedance::Quantity;
  for (std::size_t i = 0; i < 5; ++i) {
    AxisLoad& L = loads_.axis[i];
    const Thresholds& th = thresholds_[i];
    const double av = std::abs(v[i]), aa = std::abs(a[i]), aj = std::abs(j[i]);
    if (q[i] < th.below) exceed(i, Q::Travel, q[i], th.lo, t_s, block_line, rapid);
    if (q[i] > th.above) exceed(i, Q::Travel, q[i], th.hi, t_s, block_line, rapid);
    if (q[i] < L.min_pos) L.min_pos = q[i], L.min_pos_line = line;
    if (q[i] > L.max_pos) L.max_pos = q[i], L.max_pos_line = line;
    if (av > L.velocity.value) L.velocity = {av, t_s, line};
    if (av > th.velocity) exceed(i, Q::Velocity, av, L.limit_velocity, t_s, block_line, rapid);
    if (aa > L.accel.value) L.accel = {aa, t_s, line};
    if (aa > th.accel) exceed(i, Q::Accel, aa, L.limit_accel, t_s, block_line, rapid);
    if (aj > L.jerk.value) L.jerk = {aj, t_s, line};
    if (aj > th.jerk) exceed(i, Q::Jerk, aj, L.limit_jerk, t_s, block_line, rapid);
  }
  ++n_;
}

// Built for AVX2 too (target_clones; "avx2" without FMA: the same bits).
[[gnu::target_clones("avx2", "default")]] void AxisLoadAccumulator::add_columns(
    const SampleColumns& c) {
  Pending& p = pending_;
  // A whole block with none pending: read where it is (only the block lines are made).
  if (p.n == 0 && c.n == k_block) {
    for (std::size_t j = 0; j < k_block; ++j) {
      const int b = c.ref_line[j];
      p.block_line[j] = b < 0 ? c.line[j] : b;
    }
    flush(BlockView{k_block, c.t_s, c.cmd, c.line, p.block_line.data(), c.rapid, c.finite});
    return;
  }
  for (std::size_t i = 0; i < c.n;) {
    const std::size_t k = p.n, m = std::min(c.n - i, k_block - k);
    std::copy_n(c.t_s + i, m, p.t.data() + k);
    for (std::size_t a = 0; a < 5; ++a) std::copy_n(c.cmd[a] + i, m, p.q[a].data() + k);
    std::copy_n(c.line + i, m, p.line.data() + k);
    for (std::size_t j = 0; j < m; ++j) {
      const int b = c.ref_line[i + j];
      p.block_line[k + j] = b < 0 ? c.line[i + j] : b;
    }
    std::copy_n(c.rapid + i, m, p.rapid.data() + k);
    i += m;
    p.n += m;
    if (p.n == k_block) flush();
  }
}

AxisLoadAccumulator::BlockView AxisLoadAccumulator::pending_view() const {
  const Pending& p = pending_;
  return BlockView{p.n,
                   p.t.data(),
                   {p.q[0].data(), p.q[1].data(), p.q[2].data(), p.q[3].data(), p.q[4].data()},
                   p.line.data(),
                   p.block_line.data(),
                   p.rapid.data()};
}

void AxisLoadAccumulator::flush() {
  flush(pending_view());
  pending_.n = 0;
}

// (Defined before its first use: clang cannot make a function multiversioned after it.)
[[gnu::target_clones("avx2", "default")]] bool AxisLoadAccumulator::flush_block(
    const BlockView& p) {
  // add_steady over the block: the same differences as arrays, then per axis the block's
  // extremes. With every value finite and no threshold crossed, add_steady changes only the
  // peaks and the travel used, each at the first sample where the block's extreme is reached
  // (its comparisons are strict), so these are set from the extremes directly.
  const std::size_t n = p.n;
  if (n_ < 3 || n == 0) return false;
  double nonfinite = 0.0;  // x - x is 0 for a finite x, NaN otherwise: a sum of zeros
  const double *t = p.t, *q0 = p.q[0], *q1 = p.q[1], *q2 = p.q[2], *q3 = p.q[3], *q4 = p.q[4];
#pragma omp simd reduction(+ : nonfinite)
  for (std::size_t k = 0; k < (p.finite ? 0 : n); ++k) {
    nonfinite += (t[k] - t[k]) + (q0[k] - q0[k]) + (q1[k] - q1[k]) + (q2[k] - q2[k]) +
                 (q3[k] - q3[k]) + (q4[k] - q4[k]);
  }
  if (nonfinite != 0.0) return false;
  using Lane = std::array<double, k_block>;
  std::array<Lane, 5> V, A, J;
  std::array<Extremes, 5> ext;
  std::array<bool, 5> held{};
  static const bool avx2 = __builtin_cpu_supports("avx2");
  for (std::size_t i = 0; i < 5; ++i) {
    // An axis at rest that holds its position throughout (the same bits): every difference
    // is +0, so the extremes are its position and zeros, and no peak changes.
    held[i] = v_[i] == 0.0 && a_[i] == 0.0 && holds(p.q[i], n, q_[i]);
    const Extremes e = held[i] ? Extremes{q_[i], q_[i]}
                               : (avx2 ? differences_avx2 : differences)(
                                     p.q[i], n, q_[i], v_[i], a_[i], inv_cycle_, V[i].data(),
                                     A[i].data(), J[i].data());
    const Thresholds& th = thresholds_[i];
    if (e.lo < th.below || e.hi > th.above || e.v > th.velocity || e.a > th.accel ||
        e.j > th.jerk) {
      return false;  // an exceedance: one by one, in time order across the axes
    }
    ext[i] = e;
  }
  // The first sample of the block where x[k] (|x[k]|) equals the block's extreme (one of its
  // samples): four at a time, up to the first group with a match.
  const auto first = [n](const double* x, double value, bool magnitude)
      __attribute__((always_inline)) {
    const simd::V4 v4 = ROTSYNC_SPLAT4(value);
    const simd::M4 no_sign = {~k_sign_bit, ~k_sign_bit, ~k_sign_bit, ~k_sign_bit};
    std::size_t k = 0;
    for (; k + 4 <= n; k += 4) {
      simd::V4 x4 = ROTSYNC_LOAD4(x + k);
      if (magnitude) x4 = reinterpret_cast<simd::V4>(reinterpret_cast<simd::M4>(x4) & no_sign);
      const simd::M4 hit = x4 == v4;
      if ((hit[0] | hit[1] | hit[2] | hit[3]) != 0) break;
    }
    for (; k < n; ++k) {
      if ((magnitude ? std::abs(x[k]) : x[k]) == value) return k;
    }
    return n - 1;  // (not reached: the value is one of the block's)
  };
  const auto peak = [&](Peak & pk, const double* x, double value) __attribute__((always_inline)) {
    if (!(value > pk.value)) return;
    const std::size_t k = first(x, value, true);
    pk = {value, p.t[k], p.line[k]};
  };
  for (std::size_t i = 0; i < 5; ++i) {
    AxisLoad& L = loads_.axis[i];
    const Extremes& e = ext[i];
    const double* q = p.q[i];
    if (held[i]) {
      q_[i] = q[n - 1], v_[i] = 0.0, a_[i] = 0.0;
      continue;
    }
    if (e.lo < L.min_pos) {
      const std::size_t k = first(q, e.lo, false);
      L.min_pos = q[k], L.min_pos_line = p.line[k];
    }
    if (e.hi > L.max_pos) {
      const std::size_t k = first(q, e.hi, false);
      L.max_pos = q[k], L.max_pos_line = p.line[k];
    }
    peak(L.velocity, V[i].data(), e.v);
    peak(L.accel, A[i].data(), e.a);
    peak(L.jerk, J[i].data(), e.j);
    q_[i] = q[n - 1], v_[i] = V[i][n - 1], a_[i] = A[i][n - 1];
  }
  n_ += n;
  return true;
}

void AxisLoadAccumulator::flush(const BlockView& p) {
  if (!flush_block(p)) {
    for (std::size_t k = 0; k < p.n; ++k) {
      Axes5 cmd;
      for (std::size_t i = 0; i < 5; ++i) cmd.v[i] = p.q[i][k];
      add_one(p.t[k], cmd, p.line[k], p.rapid[k], p.block_line[k]);
    }
  }
}

AxisLoads AxisLoadAccumulator::finish() const {
  if (pending_.n > 0) {
    AxisLoadAccumulator done = *this;
    done.flush();
    return done.finish();
  }
  AxisLoads out = loads_;
  if (out.nonfinite_samples > 0) {
    out.violations.push_back(fmt::format(
        "{} samples with non-finite axis commands (first {}): the loads are unknown there",
        out.nonfinite_samples,
        std::isfinite(first_nonfinite_t_s_) ? fmt::format("at t = {:.3f} s", first_nonfinite_t_s_)
                                            : std::string("at a non-finite time")));
  }
  for (std::size_t i = 0; i < 5; ++i) {
    AxisLoad& a = out.axis[i];
    const bool rot = a.rotary;
    const double k = rot ? rad_to_deg(1.0) : 1.0;
    const char* u = rot ? "deg" : "mm";
    auto at_line = [](int line) {
      return line > 0 ? fmt::format(" (line {})", line) : std::string();
    };
    auto flag = [&](bool& f, const Peak& p, double lim, const char* what, const char* unit) {
      f = exceeds(p.value, lim);
      if (f) {
        out.violations.push_back(fmt::format("{} {} {:.6g} {} > limit {:.6g} {} at t = {:.3f} s{}",
                                             a.name, what, p.value * k, unit, lim * k, unit, p.t_s,
                                             at_line(p.line)));
      }
    };
    flag(a.velocity_exceeded, a.velocity, a.limit_velocity, "velocity", rot ? "deg/s" : "mm/s");
    flag(a.accel_exceeded, a.accel, a.limit_accel, "acceleration", rot ? "deg/s^2" : "mm/s^2");
    flag(a.jerk_exceeded, a.jerk, a.limit_jerk, "jerk", rot ? "deg/s^3" : "mm/s^3");
    const auto [lo, hi] = rot ? rot_travel_[i - 3] : lin_travel_[i];
    a.travel_exceeded =
        n_ > 0 && (a.min_pos < lo - k_travel_slack || a.max_pos > hi + k_travel_slack);
    if (a.travel_exceeded) {
      const bool below = a.min_pos < lo - k_travel_slack;
      const int line = below ? a.min_pos_line : a.max_pos_line;
      out.violations.push_back(fmt::format(
          "{} travel [{:.6g}, {:.6g}] {} beyond limits [{:.6g}, {:.6g}] {}{}", a.name,
          a.min_pos * k, a.max_pos * k, u, lo * k, hi * k, u,
          line > 0 ? fmt::format(" ({} at line {})", below ? "min" : "max", line) : std::string()));
    }
  }
  return out;
}

Result<AxisLoads> simulate_loads(const Path& path, const kinematics::Machine& m,
                                 const SimConfig& sim, SimStats* stats) {
  AxisLoadAccumulator acc(m, sim.filter.cycle_s);
  auto st = simulate(path, m, sim, [&](const Sample& s) { acc.add(s); });
  if (!st) return Unexpected{st.error()};
  if (stats) *stats = *st;
  return acc.finish();
}

Result<FeedLimit> feed_within_limits(const std::function<Result<Path>(double)>& path_at,
                                     const kinematics::Machine& m, const SimConfig& sim,
                                     const AxisLoads& at1, double motion_time_s, double k_min) {
  FeedLimit out;
  out.motion_time_s = motion_time_s;
  if (!at1.dynamic_exceeded()) {
    out.within_at_programmed = true;
    out.scale = 1.0;
    out.limited_motion_time_s = motion_time_s;
    out.extra_time_s = 0.0;
    return out;
  }
  // Brackets from the peaks at k = 1.
  double k_geo = 1.0;
  for (const AxisLoad& a : at1.axis) {
    const double rv = ratio(a.velocity.value, a.limit_velocity);
    const double ra = ratio(a.accel.value, a.limit_accel);
    const double rj = ratio(a.jerk.value, a.limit_jerk);
    if (rv > 1.0) k_geo = std::min(k_geo, 1.0 / rv);
    if (ra > 1.0) k_geo = std::min(k_geo, 1.0 / std::sqrt(ra));
    if (rj > 1.0) k_geo = std::min(k_geo, 1.0 / std::cbrt(rj));
  }
  struct Run {
    bool within = false;
    double time_s = 0.0;
    double worst = 0.0;  // largest peak/limit ratio
  };
  auto run = [&](double k) -> Result<Run> {
    auto p = path_at(k);
    if (!p) return Unexpected{p.error()};
    SimStats st;
    auto loads = simulate_loads(*p, m, sim, &st);
    ++out.simulations;
    if (!loads) return Unexpected{loads.error()};
    double worst = 0.0;
    for (const AxisLoad& a : loads->axis) worst = std::max(worst, a.worst_ratio());
    return Run{!loads->dynamic_exceeded(), st.motion_time_s, worst};
  };
  if (k_geo < k_min) {  // not even the upper estimate reaches k_min: no simulation
    double worst = 0.0;
    for (const AxisLoad& a : at1.axis) worst = std::max(worst, a.worst_ratio());
    out.estimated_scale = 1.0 / worst;
    out.note =
        fmt::format("not within the limits even at {:g} % of the programmed feed", 100.0 * k_min);
    return out;
  }
  // A slower run may need more cycles than the test itself: the search then stops with a
  // note naming its own count (the test's result stands), never the test's error.
  auto stopped = [&](double k, const Error& e) -> Result<FeedLimit> {
    if (e.field != "max_cycles") return Unexpected{e};
    if (!out.estimated_scale) out.estimated_scale = k_geo;
    out.note = fmt::format("feed-limit search stopped at {:.3g} % of the programmed feed: {}",
                           100.0 * k, e.message);
    return out;
  };
  // Start at the geometric estimate (usually close above the answer) and step down by
  // 0.7 until within (never below k_min), then bisect.
  double hi = 1.0, k = std::max(k_geo, k_min);
  std::optional<Run> best;
  double best_k = 0.0;
  while (true) {
    auto r = run(k);
    if (!r) return stopped(k, r.error());
    if (!r->within && k <= k_min * (1.0 + 1e-12) && r->worst > 0.0) {
      out.estimated_scale = k / r->worst;  // peaks fall at least ∝ k below k_min
    }
    if (r->within) {
      best = *r;
      best_k = k;
      break;
    }
    hi = k;
    if (k <= k_min * (1.0 + 1e-12)) break;
    k = std::max(0.7 * k, k_min);
  }
  if (!best) {
    out.note =
        fmt::format("not within the limits even at {:g} % of the programmed feed", 100.0 * k_min);
    return out;
  }
  double lo = best_k;
  while (hi - lo > 0.005 * lo) {
    const double mid = 0.5 * (lo + hi);
    auto r = run(mid);
    if (!r) return stopped(mid, r.error());
    if (r->within) {
      lo = mid;
      best = *r;
      best_k = mid;
    } else {
      hi = mid;
    }
  }
  const Run found = *best;
  out.scale = best_k;
  out.limited_motion_time_s = found.time_s;
  out.extra_time_s = found.time_s - motion_time_s;
  return out;
}

}  // namespace rotsync::analysis
