#include "rotsync/analysis/reversal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "../simd_detail.hpp"

namespace rotsync::analysis {
namespace {

/// φ and φ' of one centred kernel given as weights on delays.
struct CharFn {
  double phi = 1.0, dphi = 0.0;
};

CharFn combine(const std::vector<CharFn>& parts) {
  CharFn out{1.0, 0.0};
  for (const CharFn& p : parts) {
    out.dphi = out.dphi * p.phi + out.phi * p.dphi;  // product rule
    out.phi *= p.phi;
  }
  return out;
}

ReversalPrediction from_charfn(double F, double X0, const CharFn& c) {
  ReversalPrediction p;
  p.plateau_before_mm = X0 * (c.phi - 1.0) - F * c.dphi;
  p.plateau_after_mm = X0 * (c.phi - 1.0) + F * c.dphi;
  p.step_mm = p.plateau_after_mm - p.plateau_before_mm;
  return p;
}

}  // namespace

ReversalPrediction predict_reversal(double F, double w, double X0,
                                    const smoothing::FilterConfig& filter) {
  std::vector<CharFn> parts;
  for (const smoothing::Stage& st : filter.stages) {
    // Kernel of the stage alone, centred at its mean: u_k = kΔt − μ.
    smoothing::FilterConfig one;
    one.stages.assign(1, st);
    one.cycle_s = filter.cycle_s;
    const std::vector<double> h = smoothing::kernel(one);
    const double mu = smoothing::moments(h, filter.cycle_s).mean_delay_s;
    CharFn c{0.0, 0.0};
    for (std::size_t k = 0; k < h.size(); ++k) {
      const double u = static_cast<double>(k) * filter.cycle_s - mu;
      c.phi += h[k] * std::cos(w * u);
      c.dphi -= h[k] * u * std::sin(w * u);
    }
    parts.push_back(c);
  }
  return from_charfn(F, X0, combine(parts));
}

ReversalPrediction predict_reversal_continuous(double F, double w, double X0,
                                               const std::vector<double>& t_s) {
  std::vector<CharFn> parts;
  for (double T : t_s) {
    const double x = 0.5 * w * T;
    CharFn c;
    if (std::abs(x) < 1e-6) {
      c.phi = 1.0 - x * x / 6.0;
      c.dphi = -0.5 * T * x / 3.0;
    } else {
      c.phi = std::sin(x) / x;
      c.dphi = 0.5 * T * (x * std::cos(x) - std::sin(x)) / (x * x);
    }
    parts.push_back(c);
  }
  return from_charfn(F, X0, combine(parts));
}

ReversalPrediction predict_reversal_moments(double F, double w, double X0, double var) {
  return from_charfn(F, X0, CharFn{1.0 - 0.5 * var * w * w, -var * w});
}

double paper_eq14(double F, double w, double X0, double T1, double T2, double t) {
  auto g1 = [&](double T) {
    const double x = 0.5 * w * T;
    return std::sin(x) / x;
  };
  auto g2 = [&](double T) {
    const double x = w * T;
    return std::sin(x) / x;
  };
  return (1.0 - g1(T1) * g1(T2)) * X0 +
         g2(T1) * g2(T2) * F * (t - T1 - T2) * std::sin(0.5 * w * (T1 + T2));
}

std::string reversal_geometry_note(const testpiece::ReversalConfig& cfg,
                                   const kinematics::Machine& m) {
  const int ri = m.rotary_index(cfg.axis);
  auto g = testpiece::reversal_geometry(cfg.axis);
  if (ri < 0 || !g) return fmt::format("machine '{}' has no {} axis", m.name, cfg.axis);
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(ri)];
  if (ax.mount != kinematics::Mount::Table) {
    return fmt::format(
        "the {} axis of machine '{}' is in the head: smoothing its pivot offset gives an "
        "error along the tool that changes with the angle, not the closed form's table "
        "plateaus",
        cfg.axis, m.name);
  }
  const Vec3 a = g->error_dir.cross(g->feed_dir);  // normal of the path plane
  if (std::abs(std::abs(ax.direction.dot(a)) - 1.0) > 1e-12) {
    return fmt::format(
        "the {} axis of machine '{}' is not normal to the test's plane (direction "
        "{:g},{:g},{:g})",
        cfg.axis, m.name, ax.direction.x(), ax.direction.y(), ax.direction.z());
  }
  return {};
}

std::optional<double> reversal_sense(const testpiece::ReversalConfig& cfg,
                                     const kinematics::Machine& m) {
  if (!reversal_geometry_note(cfg, m).empty()) return std::nullopt;
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(m.rotary_index(cfg.axis))];
  auto g = testpiece::reversal_geometry(cfg.axis);
  const double along = ax.direction.dot(g->error_dir.cross(g->feed_dir));
  // Derivation for d = −a (the paper's C: d = −Z with n × f = +Z): sense +1. The line is
  // placed relative to the axis (a constant passes every filter unchanged), and the other
  // rotary axis is held at 0 by the test, so only the peak's sign remains.
  const double sense = along < 0.0 ? 1.0 : -1.0;
  return cfg.peak_deg > 0.0 ? sense : -sense;
}

ReversalWindows reversal_windows(const testpiece::ReversalConfig& cfg,
                                 const smoothing::FilterConfig& filter) {
  const double F = mm_per_min_to_mm_per_s(cfg.feed_mm_min);
  const double t_rev = 0.5 * cfg.length_mm / F;
  const double t_end = cfg.length_mm / F;
  const double span = smoothing::span_cycles(filter) * filter.cycle_s;
  return {span, t_rev, t_rev + span, t_end};
}

std::optional<ReversalWindows> reversal_windows_before(const testpiece::ReversalConfig& cfg,
                                                       const smoothing::FilterConfig& filter,
                                                       const interp::FeedProfileConfig& b,
                                                       double dt) {
  const double F = mm_per_min_to_mm_per_s(cfg.feed_mm_min);
  const double ta = F / b.accel_mm_s2;
  if (0.5 * F * ta > 0.5 * cfg.length_mm) return std::nullopt;  // feed not reached
  const auto jf = smoothing::moving_average_chain({std::max(dt, b.accel_mm_s2 / b.jerk_mm_s3)}, dt);
  const double span_j = smoothing::span_cycles(jf) * dt;
  const double mu_j = 0.5 * span_j;
  const double span = smoothing::span_cycles(filter) * filter.cycle_s;
  const double t_rev = 0.5 * cfg.length_mm / F + 0.5 * ta + mu_j;
  const double t_dec = cfg.length_mm / F - 0.5 * ta;  // deceleration enters the jerk filter
  return ReversalWindows{ta + span_j + span, t_rev, t_rev + span, t_dec};
}

namespace {

using simd::M4;
using simd::V4;

/// Sums over a chunk of t - t0 and e - e0 (x, y): x, y, x², xy, y², in four interleaved
/// lanes (i mod 4) added pairwise at the end: a fixed order.
struct ChunkSums {
  double x = 0.0, y = 0.0, xx = 0.0, xy = 0.0, yy = 0.0;
};

// Built for AVX2 too (target_clones; "avx2" without FMA: the same bits).
[[gnu::target_clones("avx2", "default")]] ChunkSums chunk_sums(const double* t, const double* e,
                                                               std::size_t m, double t0,
                                                               double e0) {
  V4 x = {}, y = {}, xx = {}, xy = {}, yy = {};
  std::size_t i = 0;
  for (; i + 4 <= m; i += 4) {
    const V4 dx = ROTSYNC_LOAD4(t + i) - t0, dy = ROTSYNC_LOAD4(e + i) - e0;
    x += dx, y += dy, xx += dx * dx, xy += dx * dy, yy += dy * dy;
  }
  for (std::size_t l = 0; i < m; ++i, ++l) {
    const double dx = t[i] - t0, dy = e[i] - e0;
    x[l] += dx, y[l] += dy, xx[l] += dx * dx, xy[l] += dx * dy, yy[l] += dy * dy;
  }
  const auto total = [](const V4& v) { return (v[0] + v[1]) + (v[2] + v[3]); };
  return ChunkSums{total(x), total(y), total(xx), total(xy), total(yy)};
}

/// Whether every t[i] of count lies in [lo, hi] (a NaN counts as inside, as in `inside`).
[[gnu::target_clones("avx2", "default")]] bool all_inside(const double* t, std::size_t count,
                                                          double lo, double hi) {
  M4 out = {};
  std::size_t i = 0;
  for (; i + 4 <= count; i += 4) {
    const V4 v = ROTSYNC_LOAD4(t + i);
    out |= (v < lo) | (v > hi);
  }
  bool any = (out[0] | out[1] | out[2] | out[3]) != 0;
  for (; i < count; ++i) any |= (t[i] < lo) | (t[i] > hi);
  return !any;
}

/// e's sum in order (as one `+=` at a time) and its extremes from lo and hi (the first of
/// equal values kept, as std::min and std::max one at a time).
[[gnu::target_clones("avx2", "default")]] void sum_extremes(const double* e, std::size_t m,
                                                            double& sum, double& lo, double& hi) {
  double s = sum;
  std::size_t k = 0;
  for (; k + 4 <= m; k += 4) s = (((s + e[k]) + e[k + 1]) + e[k + 2]) + e[k + 3];
  for (; k < m; ++k) s += e[k];
  sum = s;
  V4 l4 = {lo, lo, lo, lo}, h4 = {hi, hi, hi, hi};
  k = 0;
  for (; k + 4 <= m; k += 4) {
    const V4 v = ROTSYNC_LOAD4(e + k);
    l4 = v < l4 ? v : l4;
    h4 = v > h4 ? v : h4;
  }
  double l = std::min(std::min(l4[0], l4[1]), std::min(l4[2], l4[3]));
  double h = std::max(std::max(h4[0], h4[1]), std::max(h4[2], h4[3]));
  for (; k < m; ++k) l = std::min(l, e[k]), h = std::max(h, e[k]);
  if (l == 0.0 || h == 0.0) {  // which zero (±0) is kept depends on the order
    l = lo, h = hi;
    for (k = 0; k < m; ++k) l = std::min(l, e[k]), h = std::max(h, e[k]);
  }
  lo = l, hi = h;
}

}  // namespace

void ReversalAccumulator::Window::merge() {
  const std::size_t m = pending;
  if (m == 0) return;
  pending = 0;
  // The chunk's means and centred sums from sums about its first sample (t and e vary
  // little within a chunk, so little cancels).
  const double t0 = pt[0], e0 = pe[0];
  const ChunkSums c = chunk_sums(pt.data(), pe.data(), m, t0, e0);
  const double dm = static_cast<double>(m);
  const double tb = t0 + c.x / dm, eb = e0 + c.y / dm;
  const double stt = std::max(0.0, c.xx - c.x * (c.x / dm));
  const double ste = c.xy - c.x * (c.y / dm);
  const double see = std::max(0.0, c.yy - c.y * (c.y / dm));
  const std::size_t merged = n - m;
  if (merged == 0) {
    mt = tb, me = eb, ctt = stt, cte = ste, cee = see;
    return;
  }
  // Two groups of a and b samples: the means move by d·b/(a+b), the centred sums gain the
  // groups' own and d_x·d_y·a·b/(a+b).
  const double a = static_cast<double>(merged), ab = a + dm;
  const double dt = tb - mt, de = eb - me, w = a * dm / ab;
  mt += dt * (dm / ab);
  me += de * (dm / ab);
  ctt += stt + dt * dt * w;
  cte += ste + dt * de * w;
  cee += see + de * de * w;
}

inline void ReversalAccumulator::Window::add(double t, double e) {
  // Half a cycle of slack for the sampling of the window edges.
  if (!inside(t)) return;
  sum += e;
  min = std::min(min, e);
  max = std::max(max, e);
  ++n;
  pt[pending] = t;
  pe[pending] = e;
  if (++pending == k_chunk) merge();
}

void ReversalAccumulator::Window::add_run(const double* t, const double* e, std::size_t count) {
  if (count == 0 || t[count - 1] < lo - 1e-9 || t[0] > hi + 1e-9) return;
  // A block wholly inside as arrays; a block across an edge (or without e) one at a time.
  if (e == nullptr || !all_inside(t, count, lo - 1e-9, hi + 1e-9)) {
    for (std::size_t i = 0; i < count; ++i) add(t[i], e != nullptr ? e[i] : 0.0);
    return;
  }
  for (std::size_t i = 0; i < count;) {
    const std::size_t m = std::min(count - i, k_chunk - pending);
    sum_extremes(e + i, m, sum, min, max);
    std::copy_n(t + i, m, pt.data() + pending);
    std::copy_n(e + i, m, pe.data() + pending);
    n += m;
    pending += m;
    i += m;
    if (pending == k_chunk) merge();
  }
}

std::optional<std::pair<double, double>> ReversalAccumulator::Window::slope() const {
  if (pending > 0) {
    Window w = *this;
    w.merge();
    return w.slope();
  }
  if (n < 3 || !(ctt > 0.0)) return std::nullopt;
  const double b = cte / ctt;
  const double res = std::max(0.0, cee - b * cte) / static_cast<double>(n - 2);
  return std::pair{b, std::sqrt(res / ctt)};
}

ReversalAccumulator::ReversalAccumulator(const testpiece::ReversalConfig& cfg,
                                         const smoothing::FilterConfig& filter, double act_settle_s)
    : ReversalAccumulator(cfg, reversal_windows(cfg, filter), act_settle_s) {}

ReversalAccumulator::ReversalAccumulator(const testpiece::ReversalConfig& cfg,
                                         const ReversalWindows& w, double act_settle_s)
    : cfg_(cfg) {
  before_ = Window{w.before_lo_s, w.before_hi_s};
  after_ = Window{w.after_lo_s, w.after_hi_s};
  if (act_settle_s >= 0.0) {
    with_act_ = true;
    before_act_ = Window{w.before_lo_s + act_settle_s, w.before_hi_s};
    after_act_ = Window{w.after_lo_s + act_settle_s, w.after_hi_s};
  }
}

void ReversalAccumulator::add(const Sample& s) {
  before_.add(s.t_s, s.error_mm);
  after_.add(s.t_s, s.error_mm);
  if (with_act_) {
    before_act_.add(s.t_s, s.error_act_mm);
    after_act_.add(s.t_s, s.error_act_mm);
  }
}

void ReversalAccumulator::add_block(std::span<const Sample> block) {
  // Window by window (each sees the same samples in the same order as through `add`); a
  // block of samples in time order that ends before a window or starts after it adds nothing.
  if (block.empty()) return;
  const double first = block.front().t_s, last = block.back().t_s;
  const auto feed = [&](Window& w, double Sample::*e) {
    if (last < w.lo - 1e-9 || first > w.hi + 1e-9) return;
    for (const Sample& s : block) w.add(s.t_s, s.*e);
  };
  feed(before_, &Sample::error_mm);
  feed(after_, &Sample::error_mm);
  if (with_act_) {
    feed(before_act_, &Sample::error_act_mm);
    feed(after_act_, &Sample::error_act_mm);
  }
}

void ReversalAccumulator::add_columns(const SampleColumns& c) {
  // As add_block (a Sample without a servo has error_act_mm 0).
  before_.add_run(c.t_s, c.error_mm, c.n);
  after_.add_run(c.t_s, c.error_mm, c.n);
  if (with_act_) {
    before_act_.add_run(c.t_s, c.error_act_mm, c.n);
    after_act_.add_run(c.t_s, c.error_act_mm, c.n);
  }
}

ReversalSummary ReversalAccumulator::finish(const SimStats& st) const {
  ReversalSummary r;
  r.omega_rad_s = testpiece::reversal_omega(cfg_);
  r.max_abs_error_mm = st.max_abs_error_mm;
  r.max_abs_error_t_s = st.max_abs_error_t_s;
  if (before_.n > 0 && after_.n > 0) {
    r.plateau_before_mm = before_.sum / static_cast<double>(before_.n);
    r.plateau_after_mm = after_.sum / static_cast<double>(after_.n);
    r.step_mm = *r.plateau_after_mm - *r.plateau_before_mm;
    r.plateau_before_spread_mm = before_.max - before_.min;
    r.plateau_after_spread_mm = after_.max - after_.min;
    const double F = mm_per_min_to_mm_per_s(cfg_.feed_mm_min);
    const auto sb = before_.slope(), sa = after_.slope();
    if (sb && sa) {
      r.plateau_before_tilt = sb->first / F;
      r.plateau_after_tilt = sa->first / F;
      r.plateau_before_tilt_u = sb->second / F;
      r.plateau_after_tilt_u = sa->second / F;
    }
  } else {
    r.plateau_note = fmt::format(
        "no steady part: each half lasts {:.4f} s, shorter than the filter span {:.4f} s",
        before_.hi, before_.lo);
  }
  if (with_act_) {
    r.max_abs_error_act_mm = st.max_abs_error_act_mm;
    if (before_act_.n > 0 && after_act_.n > 0) {
      r.plateau_before_act_mm = before_act_.sum / static_cast<double>(before_act_.n);
      r.plateau_after_act_mm = after_act_.sum / static_cast<double>(after_act_.n);
      r.step_act_mm = *r.plateau_after_act_mm - *r.plateau_before_act_mm;
    }
  }
  return r;
}

}  // namespace rotsync::analysis

namespace rotsync::analysis {

SimConfig reversal_sim_config(const testpiece::ReversalConfig& cfg, SimConfig sim) {
  if (auto g = testpiece::reversal_geometry(cfg.axis)) sim.error_dir = g->error_dir;
  return sim;
}

Result<ReversalMeasure> reversal_measure(const testpiece::ReversalConfig& cfg,
                                         const kinematics::Machine& machine, const SimConfig& sim,
                                         const Path& path) {
  ReversalMeasure m;
  m.act_settle_s = sim.servo ? 0.5 * servo::settle_time_s(*sim.servo) : -1.0;
  m.windows = reversal_windows(cfg, longest_chain(sim));
  if (!sim.before) return m;
  // Acc/dec before interpolation: is the feed reached, and not cut by the axis limits?
  auto plan = interp::FeedProfile::plan(path, machine, *sim.before, sim.filter.cycle_s, 0.0);
  if (!plan) return Unexpected{plan.error()};
  const double F = mm_per_min_to_mm_per_s(cfg.feed_mm_min);
  double vmin = F;
  for (std::size_t i = 1; i < plan->speed_limits().size(); ++i) {
    vmin = std::min(vmin, plan->speed_limits()[i]);
    if (i + 1 < plan->speed_limits().size()) vmin = std::min(vmin, plan->junction_speeds()[i]);
  }
  auto w = reversal_windows_before(cfg, longest_chain(sim), *sim.before, sim.filter.cycle_s);
  if (vmin < F * (1.0 - 1e-9)) {
    m.before_note = fmt::format(
        "the axes' limits cut the feed to {:.1f} mm/min (or at the "
        "reversal): the plateaus "
        "are not those of F {:g} (no closed form)",
        vmin * 60.0, cfg.feed_mm_min);
  } else if (!w) {
    m.before_note = "the feed is not reached within each half (acc too low): no steady part";
  } else {
    m.windows = *w;
  }
  return m;
}

ReversalSummary finish_reversal(const ReversalAccumulator& acc, const SimStats& st,
                                const testpiece::ReversalConfig& cfg,
                                const kinematics::Machine& machine, const SimConfig& sim,
                                const ReversalMeasure& m) {
  ReversalSummary r = acc.finish(st);
  r.motion_time_s = st.motion_time_s;
  r.plan = st.plan;
  if (!m.before_note.empty()) {
    r.plateau_note = m.before_note;
    r.prediction_note = "no closed form: " + m.before_note;
    return r;
  }
  if (sim.scheme == smoothing::Scheme::Planned) {
    // The tip stays on the line (blending rounds the rotary kink only): no contour error.
    r.predicted = ReversalPrediction{};
  } else if (sim.scheme == smoothing::Scheme::Wcs && !has_axis_chains(sim)) {
    r.predicted = ReversalPrediction{};  // smoothing along the path: no contour error
  } else if (has_axis_chains(sim)) {
    r.prediction_note =
        "no closed form: the axes have different acc/dec chains (the closed form "
        "needs one chain for every axis)";
  } else if (!smoothing::is_symmetric(chain_of(sim, 0))) {
    r.prediction_note =
        "no closed form: the acc/dec kernel is not symmetric about its mean delay "
        "(an exp: stage is a first-order lag); the closed form holds for moving "
        "averages, bell and resolved const-acc stages";
  } else if (auto sense = reversal_sense(cfg, machine)) {
    r.predicted = predict_reversal(mm_per_min_to_mm_per_s(cfg.feed_mm_min), *sense * r.omega_rad_s,
                                   cfg.offset_mm, chain_of(sim, 0));
  } else {
    r.prediction_note = "no closed form: " + reversal_geometry_note(cfg, machine);
  }
  return r;
}

Result<ReversalSummary> run_reversal(const testpiece::ReversalConfig& cfg,
                                     const kinematics::Machine& machine, const SimConfig& sim_in,
                                     const SampleSink& sink) {
  if (!sink) return run_reversal_blocks(cfg, machine, sim_in, {});
  return run_reversal_blocks(cfg, machine, sim_in, [&sink](std::span<const Sample> block) {
    for (const Sample& s : block) sink(s);
  });
}

Result<ReversalSummary> run_reversal_blocks(const testpiece::ReversalConfig& cfg,
                                            const kinematics::Machine& machine,
                                            const SimConfig& sim_in, const SampleBlockSink& sink) {
  return run_reversal_columns(cfg, machine, sim_in, {}, sink);
}

Result<ReversalSummary> run_reversal_columns(const testpiece::ReversalConfig& cfg,
                                             const kinematics::Machine& machine,
                                             const SimConfig& sim_in,
                                             const SampleColumnsSink& columns,
                                             const SampleBlockSink& samples) {
  auto path = testpiece::reversal_path(cfg, machine);
  if (!path) return Unexpected{path.error()};
  // Constant-acceleration stages take their time constants from this run's feed.
  auto resolved =
      resolve_feed(reversal_sim_config(cfg, sim_in), mm_per_min_to_mm_per_s(cfg.feed_mm_min));
  if (!resolved) return Unexpected{resolved.error()};
  const SimConfig& sim = *resolved;
  auto m = reversal_measure(cfg, machine, sim, *path);
  if (!m) return Unexpected{m.error()};
  ReversalAccumulator acc(cfg, m->windows, m->act_settle_s);
  auto st = simulate_columns(
      *path, machine, sim,
      [&](const SampleColumns& c) {
        acc.add_columns(c);
        if (columns) columns(c);
      },
      samples);
  if (!st) return Unexpected{st.error()};
  return finish_reversal(acc, *st, cfg, machine, sim, *m);
}

}  // namespace rotsync::analysis
