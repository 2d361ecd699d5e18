#include "rotsync/interp/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "planner_detail.hpp"
#include "rotsync/kinematics/path_ik.hpp"
#include "rotsync/kinematics/prepared.hpp"

namespace rotsync::interp {

namespace {

using detail::AxisLimits;
using Slopes = std::vector<std::array<double, 5>>;

constexpr double k_eps = 1e-12;
/// Coarse grid (programmed angles, away from speed changes): at most this many grid
/// spacings per interval, and at most this turn of the rotary angles per interval.
constexpr std::size_t k_coarse = 64;
constexpr double k_coarse_turn_rad = 0.2 * 3.14159265358979323846 / 180.0;
/// Every limit is planned at 99.9 %.
constexpr double k_margin = 1.0 - 1e-3;

/// Lines l(x) = c + d·x bounding u = σ̈ at a node for x = σ̇².
struct Line {
  double c, d;
};

/// Largest x >= 0 with max(lower(x)) <= min(upper(x)), given all lowers <= uppers at x = 0.
double max_feasible_x(const std::vector<Line>& lo, const std::vector<Line>& hi, double x_cap) {
  double x = x_cap;
  for (const Line& l : lo) {
    for (const Line& h : hi) {
      if (l.d > h.d) x = std::min(x, std::max(0.0, (h.c - l.c) / (l.d - h.d)));
    }
  }
  return x;
}

/// The grid along σ: nodes, the speed cap at each (the feed, mm/s, then the limit curve in
/// x = σ̇²), an exact kink or a standstill there, and the standstill's duration.
struct Grid {
  std::vector<double> s, cap, hold;
  std::vector<char> kink, stop;
  /// The log-spaced nodes around an exact kink: their q'' is ill-conditioned (intervals
  /// down to 1e-5 mm), so q''' is taken from the nearest regular node (Derivatives::d3).
  std::vector<char> aux;

  void push(double sv, double f, bool is_kink, bool is_stop, double h, bool is_aux = false) {
    if (!s.empty() && sv <= s.back() + 1e-12) {
      if (sv < s.back() - 1e-12) return;  // inside the kink nodes already placed
      cap.back() = std::min(cap.back(), f);
      kink.back() = static_cast<char>(kink.back() || is_kink);
      stop.back() = static_cast<char>(stop.back() || is_stop);
      hold.back() += h;
      aux.back() = static_cast<char>(aux.back() && is_aux);
      return;
    }
    s.push_back(sv);
    cap.push_back(f);
    kink.push_back(static_cast<char>(is_kink));
    stop.push_back(static_cast<char>(is_stop));
    hold.push_back(h);
    aux.push_back(static_cast<char>(is_aux));
  }
};

/// The nodes inside segment i (vertex i-1 to i; not its ends): each blend window in 8
/// intervals; elsewhere at most grid_mm; at least two intervals per segment (room to
/// start and stop within it). Programmed angles: the middle of a segment, away from its
/// ends and windows by more than the distance a speed change can take (acceleration at
/// the feed, the jerk window's reach), at k·grid_mm, k <= k_coarse, where the angles turn
/// by at most k_coarse_turn_rad per interval (the axes are then straight to O(turn²)).
void segment_nodes(Grid& g, const BlendedPath& bp, const PlannerConfig& cfg, const AxisLimits& lim,
                   double T, double dt, std::size_t i) {
  const Path& path = bp.path();
  const double s0 = path.s_mm[i - 1], s1 = path.s_mm[i], f = path.points[i].feed_mm_s;
  const double l = s1 - s0;
  if (!(l > 0.0)) return;
  std::vector<double> br{s0, s1};
  for (double a : {bp.tip_width()[i - 1], bp.rotary_width()[i - 1]}) {
    if (a > 0.0 && a < l) br.push_back(s0 + a);
  }
  for (double a : {bp.tip_width()[i], bp.rotary_width()[i]}) {
    if (a > 0.0 && a < l) br.push_back(s1 - a);
  }
  std::sort(br.begin(), br.end());
  // Coarse factor of the segment (1: the grid) and the fine stretch at each end.
  std::size_t coarse = 1;
  double fine = 0.0;
  if (bp.programmed()) {
    const auto& ra = *path.points[i - 1].rotary;
    const auto& rb = *path.points[i].rotary;
    const double turn = (std::abs(rb[0] - ra[0]) + std::abs(rb[1] - ra[1])) / l;  // rad/mm
    const double kc = turn > 0.0 ? k_coarse_turn_rad / (turn * cfg.grid_mm) : 1e9;
    coarse =
        static_cast<std::size_t>(std::clamp(std::floor(kc), 1.0, static_cast<double>(k_coarse)));
    // Path acceleration the axes allow at least (linear axes moving at up to twice the
    // tip's speed; rotary axes at `turn`), and the distance to reach the feed from rest.
    double acc = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < 3; ++j) {
      if (lim.a[j] > 0.0) acc = std::min(acc, 0.5 * lim.a[j]);
    }
    for (std::size_t j = 3; j < 5; ++j) {
      const double w = std::abs(rb[j - 3] - ra[j - 3]) / l;
      if (lim.a[j] > 0.0 && w > 0.0) acc = std::min(acc, lim.a[j] / w);
    }
    const double stop_mm = std::isfinite(acc) ? f * f / (2.0 * acc) : 0.0;
    fine = 2.0 * stop_mm + 3.0 * (T + 4.0 * dt) * f + cfg.grid_mm;
  }
  // No speed change starts at a smooth vertex (no kink, no blend, the same feed on either
  // side, no stop): the coarse middle reaches up to it.
  auto smooth = [&](std::size_t v) {
    if (v == 0 || v + 1 == path.size()) return false;
    const PathPoint& p = path.points[v];
    return !(p.dwell_s > 0.0) && !p.exact_stop && !bp.exact_kink(v) && bp.tip_width()[v] == 0.0 &&
           bp.rotary_width()[v] == 0.0 && p.feed_mm_s == path.points[v + 1].feed_mm_s;
  };
  const double fine_lo = smooth(i - 1) ? 0.0 : fine, fine_hi = smooth(i) ? 0.0 : fine;
  const double wl = s0 + std::max(bp.tip_width()[i - 1], bp.rotary_width()[i - 1]);
  const double wr = s1 - std::max(bp.tip_width()[i], bp.rotary_width()[i]);
  for (std::size_t b = 0; b + 1 < br.size(); ++b) {
    const double lo = br[b], hi = br[b + 1];
    if (!(hi > lo)) continue;
    const bool in_window = hi <= wl + 1e-12 || lo >= wr - 1e-12;
    auto fill = [&](double a, double c, std::size_t nsub) {  // interior nodes of [a, c]
      for (std::size_t k = 1; k < nsub; ++k) {
        g.push(a + (c - a) * static_cast<double>(k) / static_cast<double>(nsub), f, false, false,
               0.0);
      }
    };
    auto intervals = [&](double len, double h) {
      return static_cast<std::size_t>(std::ceil(len / h - 1e-9));
    };
    const double h_coarse = static_cast<double>(coarse) * cfg.grid_mm;
    // Fine next to an end of the stretch unless that end is a smooth vertex.
    const double fa = b == 0 ? fine_lo : fine, fc = b + 2 == br.size() ? fine_hi : fine;
    // (Between two smooth vertices any length: the segment is the middle of a longer line.)
    const double middle = hi - lo - fa - fc;
    if (!in_window && coarse > 1 &&
        (middle > 2.0 * h_coarse || (fa == 0.0 && fc == 0.0 && middle > 0.0))) {
      // Fine at the ends, coarse in the middle.
      const double p1 = lo + fa, p2 = hi - fc;
      if (fa > 0.0) {
        fill(lo, p1, intervals(fa, cfg.grid_mm));
        g.push(p1, f, false, false, 0.0);
      }
      fill(p1, p2, std::max<std::size_t>(2, intervals(p2 - p1, h_coarse)));
      if (fc > 0.0) {
        g.push(p2, f, false, false, 0.0);
        fill(p2, hi, intervals(fc, cfg.grid_mm));
      }
    } else {
      auto nsub = intervals(hi - lo, cfg.grid_mm);
      nsub = std::max<std::size_t>(nsub, in_window ? 8 : (br.size() == 2 ? 2 : 1));
      fill(lo, hi, nsub);
    }
    if (b + 2 < br.size()) g.push(hi, f, false, false, 0.0);
  }
}

/// The grid: every vertex, the segments' nodes, and around an exact kink log-spaced nodes
/// (1e-5 mm · 3^k) that resolve the plateau of a kink crossed at a tiny feed. A standstill
/// at the ends, at dwells and exact stops.
Grid build_grid(const BlendedPath& bp, const PlannerConfig& cfg, const AxisLimits& lim, double T,
                double dt) {
  const Path& path = bp.path();
  const std::size_t nv = path.size();
  Grid g;
  {
    // The usual node count (grid spacing plus a few per vertex), reserved so that the
    // arrays are not copied as they grow (more nodes only reallocate; the count is
    // bounded before planning, detail::plan_bounds).
    const double est = std::ceil(path.length_mm() / cfg.grid_mm) + 4.0 * static_cast<double>(nv);
    const auto r = static_cast<std::size_t>(std::min(est, detail::k_max_nodes));
    g.s.reserve(r), g.cap.reserve(r), g.kink.reserve(r), g.stop.reserve(r), g.hold.reserve(r);
    g.aux.reserve(r);
  }
  g.push(0.0, path.points[1].feed_mm_s, false, true, path.points[0].dwell_s);
  for (std::size_t i = 1; i < nv; ++i) {
    segment_nodes(g, bp, cfg, lim, T, dt, i);
    const double s1 = path.s_mm[i], f = path.points[i].feed_mm_s;
    const double l = s1 - path.s_mm[i - 1];
    const PathPoint& pt = path.points[i];
    const bool last = i + 1 == nv;
    auto kink_nodes = [&](double sv, double sign, double room) {
      std::vector<double> off;
      for (double o = 1e-5; o < room; o *= 3.0) off.push_back(o);
      if (sign < 0.0) {
        for (auto it = off.rbegin(); it != off.rend(); ++it) {
          g.push(sv - *it, f, false, false, 0.0, true);
        }
      } else {
        for (double o : off) g.push(sv + o, path.points[i + 1].feed_mm_s, false, false, 0.0, true);
      }
    };
    if (!last && bp.exact_kink(i)) kink_nodes(s1, -1.0, 0.25 * std::min(l, cfg.grid_mm));
    const double fv = last ? f : std::min(f, path.points[i + 1].feed_mm_s);
    g.push(s1, fv, bp.exact_kink(i), last || pt.dwell_s > 0.0 || pt.exact_stop, pt.dwell_s);
    if (!last && bp.exact_kink(i)) {
      kink_nodes(s1, 1.0, 0.25 * std::min(path.s_mm[i + 1] - s1, cfg.grid_mm));
    }
  }
  return g;
}

/// The axes at the nodes as the pipeline computes them (programmed angles: blocks of
/// blended tips and angles, vectorised cos/sin, linear axes; else IK by continuity), kept
/// as their slopes over the intervals: slope k between nodes k and k+1.
Result<Slopes> interval_slopes(const BlendedPath& bp, const kinematics::Machine& m,
                               const kinematics::PreparedMachine& pm, const std::vector<double>& s,
                               const kinematics::IkOptions& ik) {
  const std::size_t n = s.size();
  const Path& path = bp.path();
  Slopes q(n);  // axes at the nodes, then slopes
  if (bp.programmed()) {
    constexpr std::size_t k_nb = 256;
    struct NodeLanes {
      std::array<std::array<double, k_nb>, 5> q;
      std::array<std::array<double, k_nb>, 4> trig;
    };
    const auto nl = std::make_unique<NodeLanes>();
    auto& lq = nl->q;
    auto& lt = nl->trig;
    const kinematics::PointBlock xyz{lq[0].data(), lq[1].data(), lq[2].data()};
    const kinematics::TrigBlock trig{{lt[0].data(), lt[2].data()}, {lt[1].data(), lt[3].data()}};
    std::size_t hint = 1;
    for (std::size_t k0 = 0; k0 < n; k0 += k_nb) {
      const std::size_t nb = std::min(k_nb, n - k0);
      bp.tip_rotary(s.data() + k0, nb, hint, lq[0].data(), lq[1].data(), lq[2].data(), lq[3].data(),
                    lq[4].data());
      kinematics::axis_trig(lq[3].data(), lq[4].data(), nb, lt[0].data(), lt[1].data(),
                            lt[2].data(), lt[3].data());
      pm.linear_for(xyz, trig, nb);
      for (std::size_t c = 0; c < nb; ++c) {
        for (std::size_t j = 0; j < 5; ++j) q[k0 + c][j] = lq[j][c];
      }
    }
  } else {
    std::size_t hint = 1;
    PathSample ps0 = bp.at(0.0, hint);
    Axes5 prev;
    if (ps0.rotary) prev.v[3] = (*ps0.rotary)[0], prev.v[4] = (*ps0.rotary)[1];
    for (std::size_t k = 0; k < n; ++k) {
      const PathSample ps = bp.at(s[k], hint);
      auto a = kinematics::axes_for(m, ps, prev, ik);
      if (!a) {
        Error e = std::move(a).error();
        e.message = fmt::format("planning at s = {:.3f} mm (line {}): {}", s[k],
                                path.points[ps.segment].source_line, e.message);
        return Unexpected{std::move(e)};
      }
      prev = *a;
      q[k] = a->v;
    }
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    for (std::size_t j = 0; j < 5; ++j) q[k][j] = (q[k + 1][j] - q[k][j]) / (s[k + 1] - s[k]);
  }
  return q;
}

/// q', q'' and q''' of the axes at the nodes from the slopes (computed when needed: the
/// passes read them node by node, and n × 5 arrays of them would be most of the memory).
struct Derivatives {
  const std::vector<double>& s;
  const std::vector<char>& kink;
  const std::vector<char>& aux;
  const Slopes& sl;
  /// |q'''| at the nodes (`cache_d3`; single precision: it only sets caps and bounds).
  std::vector<std::array<float, 5>> q3{};

  [[nodiscard]] std::size_t size() const { return s.size(); }
  void cache_d3() {
    q3.resize(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) {
      for (std::size_t j = 0; j < 5; ++j) q3[k][j] = static_cast<float>(std::abs(d3(k, j)));
    }
  }
  /// q' and q'' of axis j at node k (one-sided at the ends and at kinks: the interval
  /// leaving the node, the last node the arriving one).
  void d12(std::size_t k, std::size_t j, double& g1, double& g2) const {
    const std::size_t n = s.size();
    if (k == 0 || k + 1 == n || kink[k]) {
      g1 = sl[k + 1 == n ? k - 1 : k][j];
      g2 = 0.0;
      return;
    }
    const double h0 = s[k] - s[k - 1], h1 = s[k + 1] - s[k];
    const double m0 = sl[k - 1][j], m1 = sl[k][j];
    g1 = (m0 * h1 + m1 * h0) / (h0 + h1);
    g2 = 2.0 * (m1 - m0) / (h0 + h1);
  }
  [[nodiscard]] double d2(std::size_t k, std::size_t j) const {
    double g1 = 0.0, g2 = 0.0;
    d12(k, j, g1, g2);
    return g2;
  }
  /// q''' at node k within its smooth piece: the difference of q'' over its neighbours,
  /// one-sided next to an end or a kink (whose one-sided q'' is not the piece's), 0 at an
  /// end or a kink; a log-spaced node next to a kink takes the nearest regular node's.
  [[nodiscard]] double d3(std::size_t k, std::size_t j) const {
    const std::size_t n = s.size();
    auto edge = [&](std::size_t i) { return i == 0 || i + 1 == n || kink[i] != 0; };
    if (edge(k)) return 0.0;
    if (aux[k]) {
      std::size_t r = k;
      while (!edge(r) && aux[r]) --r;  // towards the regular nodes before the kink
      if (edge(r)) {
        r = k;
        while (!edge(r) && aux[r]) ++r;  // or after it
      }
      return edge(r) ? 0.0 : d3(r, j);
    }
    const std::size_t a = edge(k - 1) || aux[k - 1] ? k : k - 1;
    const std::size_t b = edge(k + 1) || aux[k + 1] ? k : k + 1;
    return a == b ? 0.0 : (d2(b, j) - d2(a, j)) / (s[b] - s[a]);
  }
};

/// The velocity limit curve in x = σ̇² (in g.cap, which held the feed): the feed, each
/// axis's velocity, the jerk of the curvature's rate, and at an exact kink the feed at
/// which the axis velocity's jump within a cycle stays within the acceleration and jerk
/// limits. An exact kink whose feed is below half the node's feed becomes a standstill:
/// the jerk stage's average then comes to rest on it (held for the window, `plan`) instead
/// of holding the tiny feed over its reach on either side.
void limit_curve(Grid& g, const Derivatives& d, const AxisLimits& lim, double dt) {
  const std::size_t n = g.s.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double feed = g.cap[k];
    double x = feed * feed;
    double x_kink = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < 5; ++j) {
      double g1 = 0.0, g2 = 0.0;
      d.d12(k, j, g1, g2);
      g1 = std::abs(g1);
      if (g.kink[k] && k > 0) g1 = std::max(g1, std::abs(d.sl[k - 1][j]));
      if (lim.v[j] > 0.0 && g1 > k_eps) x = std::min(x, std::pow(k_margin * lim.v[j] / g1, 2));
      const double g3 = d.q3[k][j];
      if (lim.j[j] > 0.0 && g3 > k_eps) x = std::min(x, std::pow(0.9 * lim.j[j] / g3, 2.0 / 3.0));
      if (g.kink[k] && k > 0) {
        // The axis velocity jumps by σ̇·Δ within a cycle: Δ/Δt of acceleration, Δ/Δt² of jerk.
        const double jump = std::abs((k + 1 < n ? d.sl[k][j] : 0.0) - d.sl[k - 1][j]);
        if (jump > k_eps) {
          double v = std::numeric_limits<double>::infinity();
          if (lim.a[j] > 0.0) v = std::min(v, lim.a[j] * dt / jump);
          if (lim.j[j] > 0.0) v = std::min(v, lim.j[j] * dt * dt / jump);
          if (std::isfinite(v)) x_kink = std::min(x_kink, std::pow(k_margin * v, 2));
        }
      }
    }
    if (g.kink[k] && k > 0 && k + 1 < n && x_kink < 0.25 * feed * feed) g.stop[k] = 1;
    x = std::min(x, x_kink);
    if (g.stop[k]) x = 0.0;
    g.cap[k] = x;
  }
}

/// The jerk of axis j under the jerk stage, linearised: the average over T turns a change
/// of σ̈ by u into σ⃛ = u/T, and the curvature adds 3 q'' σ̇ σ̈ and q''' σ̇³, so
///   |u| <= F(x) = (J − |q'''| x^{3/2}) / (|q'|/T + 3 |q''| √x).
/// F is decreasing and (where the q''' term is small) convex in x, so its tangent at x0
/// (the node's limit curve) bounds it from below: the lines u <= F(x0) + F'(x0)(x − x0)
/// and u >= −(that).
/// g1, g2: q' and q'' of axis j at node k.
void jerk_bounds(const Derivatives& d, const AxisLimits& lim, std::size_t k, std::size_t j,
                 double g1, double g2, double scale, double T, double x0, std::vector<Line>& lo,
                 std::vector<Line>& hi) {
  const double a = std::abs(g1) / T, b = 3.0 * std::abs(g2);
  if (!(b > k_eps)) return;  // no curvature: the average alone keeps the jerk (section 3)
  const double g3 = d.q3[k][j];
  const double J = k_margin * lim.j[j] * scale, r = std::sqrt(x0);
  const double N = J - g3 * x0 * r, dN = -1.5 * g3 * r;
  const double D = a + b * r, dD = 0.5 * b / r;
  if (!(N > 0.0)) return;  // the x cap of the q''' term binds there (limit_curve)
  const double F = N / D, dF = (dN * D - N * dD) / (D * D);
  const double c = F - dF * x0;
  if (!(c > 0.0)) return;
  hi.push_back({c, dF});
  lo.push_back({-c, -dF});
}

/// Acceleration bounds on u at node k for x: |q'_j u + q''_j x| <= A_j·scale; x_cap: the
/// x limits of axes with q' ~ 0.
void accel_bounds(const Derivatives& d, const AxisLimits& lim, std::size_t k, double scale,
                  double T, double x0, double& x_cap, std::vector<Line>& lo,
                  std::vector<Line>& hi) {
  lo.clear();
  hi.clear();
  for (std::size_t j = 0; j < 5; ++j) {
    if (!(lim.a[j] > 0.0) && !(lim.j[j] > 0.0)) continue;
    double g1 = 0.0, g2 = 0.0;
    d.d12(k, j, g1, g2);
    if (lim.j[j] > 0.0 && T > 0.0 && x0 > 0.0) {
      jerk_bounds(d, lim, k, j, g1, g2, scale, T, x0, lo, hi);
    }
    if (!(lim.a[j] > 0.0)) continue;
    double A = k_margin * lim.a[j] * scale;
    if (lim.j[j] > 0.0 && T > 0.0) A = std::min(A, k_margin * lim.j[j] * T * scale);
    if (std::abs(g1) <= k_eps) {
      if (std::abs(g2) > k_eps) x_cap = std::min(x_cap, A / std::abs(g2));
      continue;
    }
    // (±A − g2 x)/g1
    const Line a{A / g1, -g2 / g1}, b{-A / g1, -g2 / g1};
    if (g1 > 0.0) {
      hi.push_back(a);
      lo.push_back(b);
    } else {
      hi.push_back(b);
      lo.push_back(a);
    }
  }
}

/// TOPP-RA (Pham & Pham 2018), first order, on the grid: the backward pass of controllable
/// sets K (the largest x at node k from which node k+1 is reachable within K_{k+1}), then
/// the greedy forward pass, into x. `er` caps x at each node; `scale` (empty: 1) the
/// acceleration limits. `K` is scratch.
void topp_passes(const Derivatives& d, const AxisLimits& lim, double T,
                 const std::vector<double>& er, const std::vector<double>& scale,
                 std::vector<double>& K, std::vector<double>& x) {
  const std::size_t n = d.size();
  const std::vector<double>& s = d.s;
  std::vector<Line> lo, hi;
  lo.reserve(7);
  hi.reserve(7);
  auto scale_at = [&](std::size_t k) { return scale.empty() ? 1.0 : scale[k]; };
  K.assign(n, 0.0);
  for (std::size_t k = n - 1; k-- > 0;) {
    const double h = s[k + 1] - s[k];
    double cap = er[k];
    accel_bounds(d, lim, k, scale_at(k), T, er[k], cap, lo, hi);
    lo.push_back({0.0, -1.0 / (2.0 * h)});
    hi.push_back({K[k + 1] / (2.0 * h), -1.0 / (2.0 * h)});
    K[k] = max_feasible_x(lo, hi, cap);
  }
  x.assign(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double h = s[k + 1] - s[k];
    double cap = er[k];
    accel_bounds(d, lim, k, scale_at(k), T, er[k], cap, lo, hi);
    double u = (K[k + 1] - x[k]) / (2.0 * h);
    for (const Line& l : hi) u = std::min(u, l.c + l.d * x[k]);
    x[k + 1] = std::clamp(x[k] + 2.0 * h * u, 0.0, K[k + 1]);
  }
}

/// The limit curve eroded by the jerk stage's reach T·σ̇ around each node (plus a few
/// cycles; at a kink crossed in motion three times that, so that the log-spaced nodes hold
/// the plateau over the whole reach), into er.
void erode(const Grid& g, const std::vector<double>& scale, double T, double dt,
           std::vector<double>& er) {
  const std::size_t n = g.s.size();
  const std::vector<double>& s = g.s;
  auto vlc = [&](std::size_t k) {
    const double f = scale.empty() ? 1.0 : scale[k];
    return g.cap[k] * f * f;
  };
  er.resize(n);
  double top = 0.0;  // a node at the curve's top lowers no other
  for (std::size_t k = 0; k < n; ++k) er[k] = vlc(k), top = std::max(top, er[k]);
  for (std::size_t mnode = 0; mnode < n; ++mnode) {
    const double vm = vlc(mnode);
    if (vm >= top) continue;
    const double r = (g.kink[mnode] ? 3.0 : 1.0) * (T + 4.0 * dt) * std::sqrt(vm) + 1e-9;
    for (std::size_t k = mnode + 1; k < n && s[k] - s[mnode] <= r; ++k) er[k] = std::min(er[k], vm);
    for (std::size_t k = mnode; k-- > 0 && s[mnode] - s[k] <= r;) er[k] = std::min(er[k], vm);
  }
}

/// Lowers the limits on every node within an offending σ range (widened by one node either
/// side) by the ratio its worst cycle exceeded a limit by, and at least by 1 %: the
/// velocity, the acceleration and the average's jerk (the acceleration's change over the
/// window) all scale with the factor.
void lower_where(const std::vector<double>& s, const std::vector<std::array<double, 3>>& bad,
                 std::vector<double>& scale) {
  const std::size_t n = s.size();
  std::vector<double> f(n, 1.0);
  for (const auto& [a, b, ratio] : bad) {
    const double fk = std::clamp(0.998 / ratio, 0.5, 0.99);
    auto k0 = static_cast<std::size_t>(std::lower_bound(s.begin(), s.end(), a) - s.begin());
    if (k0 > 0) --k0;
    for (std::size_t k = k0; k < n; ++k) {
      f[k] = std::min(f[k], fk);
      if (s[k] > b) break;
    }
  }
  if (scale.empty()) scale.assign(n, 1.0);
  for (std::size_t k = 0; k < n; ++k) scale[k] *= f[k];
}

/// Motion time of a plan x on the grid with the window T (holds: dwells and T + Δt at
/// every interior standstill).
double plan_time(const Grid& g, const std::vector<double>& x, double T, double dt) {
  double t = 0.0;
  const std::size_t n = g.s.size();
  for (std::size_t k = 0; k + 1 < n; ++k) {
    t += g.hold[k] + (g.stop[k] && k > 0 ? T + dt : 0.0);
    const double v = std::sqrt(x[k]) + std::sqrt(x[k + 1]);
    t += v > 0.0 ? 2.0 * (g.s[k + 1] - g.s[k]) / v : std::numeric_limits<double>::infinity();
  }
  return t + g.hold[n - 1] + T - dt;
}

/// The jerk window, in cycles: at most `taps` (the largest A/J of the moving axes). With a
/// window T the passes limit each axis's acceleration to min(A_j, J_j T) (section 3): a
/// shorter window ramps faster at a lower acceleration, which is faster where the plan's
/// acceleration phases are shorter than the window (the jerk-limited optimum's ramps do not
/// reach A then: 2√(V/J) instead of V/A + A/J). Plans windows of 1, 0.55 and 0.35 times
/// `taps` (the last only if the second was faster) and keeps the fastest (times from the
/// passes, before verification) with its eroded curve `er` and plan `x`.
std::size_t best_window(const Grid& g, const Derivatives& d, const AxisLimits& lim, double dt,
                        std::size_t taps, std::vector<double>& er, std::vector<double>& K,
                        std::vector<double>& x) {
  std::size_t best = 0;
  double best_t = std::numeric_limits<double>::infinity();
  std::vector<double> er_c, x_c;
  for (const double f : {1.0, 0.55, 0.35}) {
    const auto c = std::max<std::size_t>(
        1, static_cast<std::size_t>(std::lround(f * static_cast<double>(taps))));
    if (c == best) continue;
    const double T = static_cast<double>(c) * dt;
    erode(g, {}, T, dt, er_c);
    topp_passes(d, lim, T, er_c, {}, K, x_c);
    const double t = plan_time(g, x_c, T, dt);
    if (!(t < best_t)) break;  // slower than the longer window: no shorter one is tried
    best_t = t, best = c;
    er.swap(er_c), x.swap(x_c);
  }
  return best;
}

/// The vertices blended in orientation only (the tip goes straight on) crossed below half
/// the feed whose exact kink would be a standstill (flags per vertex; left empty if there
/// is none). At a tip corner (the 100 000-block spiral's plunge) the standstill was slower. Both
/// pass the vertex slowly, but the blend holds its speed v over its width 2a and the jerk stage's
/// reach either side (2a/v + 2(T + 4Δt) at least, section 3), the standstill only T + Δt. The
/// blend's speed: the lowest of the limit curve in its window; the kink's: limit_curve's at the
/// slope jumps of the axes across the window (the programmed segments' slopes next to it).
void slow_blends(const Grid& g, const Derivatives& d, const AxisLimits& lim, double dt,
                 const BlendedPath& bp, std::vector<char>& slow) {
  const Path& path = bp.path();
  const std::size_t n = g.s.size();
  slow.clear();
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const double a = bp.rotary_width()[i];
    if (!(a > 0.0) || bp.tip_width()[i] > 0.0) continue;
    const double f = std::min(path.points[i].feed_mm_s, path.points[i + 1].feed_mm_s);
    auto k0 = static_cast<std::size_t>(
        std::lower_bound(g.s.begin(), g.s.end(), path.s_mm[i] - a - 1e-9) - g.s.begin());
    std::size_t k1 = k0;
    double x = std::numeric_limits<double>::infinity();
    for (; k1 + 1 < n && g.s[k1] < path.s_mm[i] + a - 1e-9; ++k1) x = std::min(x, g.cap[k1]);
    if (!(x < 0.25 * f * f) || k0 == 0 || k1 + 1 >= n) continue;
    double v_kink = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < 5; ++j) {
      const double jump = std::abs(d.sl[k1][j] - d.sl[k0 - 1][j]);
      if (!(jump > k_eps)) continue;
      if (lim.a[j] > 0.0) v_kink = std::min(v_kink, lim.a[j] * dt / jump);
      if (lim.j[j] > 0.0) v_kink = std::min(v_kink, lim.j[j] * dt * dt / jump);
    }
    if (v_kink < 0.5 * f) {
      if (slow.empty()) slow.assign(path.size(), 0);
      slow[i] = 1;
    }
  }
}

}  // namespace

std::vector<double> Planner::node_speeds_mm_s() const {
  std::vector<double> v(x_.size());
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = std::sqrt(std::max(0.0, x_[i]));
  return v;
}

double Planner::sigma_at(double t, std::size_t& k) const {
  const std::size_t n = s_.size();
  while (k + 1 < n && t >= t_[k + 1]) ++k;
  if (k + 1 >= n) return length_;
  const double dep = t_[k] + hold_[k];
  if (t <= dep) return s_[k];
  const double tau = t - dep;
  const double s = s_[k] + root_[k] * tau + 0.5 * rate_[k] * tau * tau;
  return std::clamp(s, s_[k], s_[k + 1]);
}

void Planner::restart() {
  index_ = 0;
  cur_ = 0;
  jerk_ = MovingAverage(taps_, 0.0);
}

bool Planner::next(RefSample& out) {
  if (index_ >= count_) return false;
  const double t = static_cast<double>(index_) * dt_;
  out.index = index_;
  out.t_s = t;
  out.s_mm = std::clamp(jerk_.step(sigma_at(t, cur_)), 0.0, length_);
  ++index_;
  return true;
}

// Verification at the cycle: backward differences of the axes, as the axis loads do, of the
// axes computed as the pipeline computes them (blocks of cycles; programmed angles: the
// blended tip and angles of the block, the vectorised cos/sin and linear axes of a prepared
// machine, as the run's planned stage does).
Result<void> Planner::verify(const kinematics::Machine& m, const kinematics::PreparedMachine& pm,
                             const kinematics::IkOptions& ik,
                             const std::array<std::array<double, 5>, 3>& limits,
                             std::vector<std::array<double, 3>>& bad) {
  const double dt = dt_;
  const double inv_dt = 1.0 / dt;  // the axis loads' differences: times the cycle's inverse
  const bool programmed = blend_.programmed();
  const std::array<double, 5>& lv = limits[0];
  const std::array<double, 5>& la = limits[1];
  const std::array<double, 5>& lj = limits[2];
  restart();
  constexpr std::size_t k_block = 256;
  constexpr std::size_t k_hist = 3;  // cycles before the block (jerk: 3 differences)
  using Lane = std::array<double, k_hist + k_block>;
  struct Lanes {
    std::array<Lane, 5> q;  ///< axes, the block from k_hist (programmed: the tip first)
    std::array<std::array<double, k_block>, 4> trig;  ///< cos R1, sin R1, cos R2, sin R2
    std::array<double, k_block> sf;                   ///< the filtered σ of the block
    std::array<double, k_block + 2> v;                ///< velocities from cycle -2
    std::array<double, k_block + 1> a;                ///< accelerations from cycle -1
    std::array<double, k_block> worst;                ///< largest |difference| / limit
  };
  const auto lanes = std::make_unique<Lanes>();
  std::array<double*, 5> qb{};
  for (std::size_t j = 0; j < 5; ++j) qb[j] = lanes->q[j].data() + k_hist;
  const kinematics::PointBlock xyz{qb[0], qb[1], qb[2]};
  const kinematics::TrigBlock trig{{lanes->trig[0].data(), lanes->trig[2].data()},
                                   {lanes->trig[1].data(), lanes->trig[3].data()}};
  double* const sf = lanes->sf.data();
  // The unfiltered σ of recent cycles (reach of the jerk window) by cycle index.
  const std::size_t reach = taps_ + 4;
  std::vector<double> su_ring(reach + k_block, 0.0);
  std::size_t ring_pos = 0;  // slot of cycle i (the next to sample)
  std::size_t hint = 1;
  Axes5 prev;
  std::size_t i = 0;  // cycles checked
  for (;;) {
    std::size_t nb = 0;
    for (; nb < k_block && index_ < count_; ++nb) {
      // As `next`, keeping the unfiltered σ too.
      const double t_s = static_cast<double>(index_++) * dt;
      const double su = sigma_at(t_s, cur_);
      su_ring[(ring_pos + nb) % su_ring.size()] = su;
      sf[nb] = std::clamp(jerk_.step(su), 0.0, length_);
      if (programmed) continue;
      const PathSample ps = blend_.at(sf[nb], hint);
      if (i + nb == 0 && ps.rotary) prev.v[3] = (*ps.rotary)[0], prev.v[4] = (*ps.rotary)[1];
      auto a = kinematics::axes_for(m, ps, prev, ik);
      if (!a) return Unexpected{a.error()};
      prev = *a;
      for (std::size_t j = 0; j < 5; ++j) qb[j][nb] = (*a)[j];
    }
    if (nb == 0) break;
    if (programmed) {
      blend_.tip_rotary(sf, nb, hint, qb[0], qb[1], qb[2], qb[3], qb[4]);
      kinematics::axis_trig(qb[3], qb[4], nb, lanes->trig[0].data(), lanes->trig[1].data(),
                            lanes->trig[2].data(), lanes->trig[3].data());
      pm.linear_for(xyz, trig, nb);
    }
    if (i == 0) {
      // Before the first cycle: its axes (no differences are checked there, below).
      for (std::size_t j = 0; j < 5; ++j) std::fill_n(lanes->q[j].data(), k_hist, qb[j][0]);
    }
    // Backward differences over the block, axis by axis (vectorised loops); the same
    // arithmetic as analysis::AxisLoadAccumulator's per-cycle recurrences.
    double* const worst = lanes->worst.data();
    std::fill_n(worst, nb, 0.0);
    double* const v = lanes->v.data();
    double* const acc = lanes->a.data();
    for (std::size_t j = 0; j < 5; ++j) {
      const double* const qj = lanes->q[j].data();  // qj[c + k_hist]: cycle c of the block
      for (std::size_t c = 0; c < nb + 2; ++c) v[c] = (qj[c + 1] - qj[c]) * inv_dt;  // v of c-2
      for (std::size_t c = 0; c < nb + 1; ++c) acc[c] = (v[c + 1] - v[c]) * inv_dt;  // of c-1
      const double Lv = lv[j], La = la[j], Lj = lj[j];
      // Counted first (a vectorised reduction); the ratios are taken only where some
      // limit is exceeded, and in the run's first block (its first cycles differ).
      std::int64_t count = 0;
      for (std::size_t c = 0; c < nb; ++c) {
        const double jk = (acc[c + 1] - acc[c]) * inv_dt;
        count += static_cast<int>(std::abs(v[c + 2]) > Lv) |
                 static_cast<int>(std::abs(acc[c + 1]) > La) | static_cast<int>(std::abs(jk) > Lj);
      }
      if (count == 0 && i != 0) continue;
      for (std::size_t c = 0; c < nb; ++c) {
        // The run's first cycles: cycle 0 has no difference, cycle 1 a velocity only,
        // cycle 2 no jerk.
        const std::size_t ic = i + c;
        double r = ic >= 1 ? std::abs(v[c + 2]) / Lv : 0.0;
        if (ic >= 2) r = std::max(r, std::abs(acc[c + 1]) / La);
        if (ic >= 3) r = std::max(r, std::abs((acc[c + 1] - acc[c]) * inv_dt) / Lj);
        worst[c] = std::max(worst[c], r);
      }
    }
    for (std::size_t c = 0; c < nb; ++c) {
      if (!(worst[c] > 1.0)) continue;
      const std::size_t ic = i + c;
      // Before the start the window held σ = 0 (the standstill).
      double lo_s = ic + 1 < reach ? std::min(sf[c], 0.0) : sf[c], hi_s = sf[c];
      for (std::size_t back = 0; back < reach && back <= ic; ++back) {
        const double w = su_ring[(ring_pos + c + su_ring.size() - back) % su_ring.size()];
        lo_s = std::min(lo_s, w), hi_s = std::max(hi_s, w);
      }
      bad.push_back({lo_s, hi_s, worst[c]});
    }
    // The block's last k_hist cycles are the next block's history.
    for (std::size_t j = 0; j < 5; ++j) {
      std::copy(lanes->q[j].begin() + static_cast<std::ptrdiff_t>(nb),
                lanes->q[j].begin() + static_cast<std::ptrdiff_t>(nb + k_hist),
                lanes->q[j].begin());
    }
    ring_pos = (ring_pos + nb) % su_ring.size();
    i += nb;
  }
  restart();
  return {};
}

Result<Planner> Planner::plan(const Path& path, const kinematics::Machine& m,
                              const PlannerConfig& cfg, double dt, double settle_s,
                              const kinematics::IkOptions& ik, double max_cycles) {
  ROTSYNC_TRY(validate(cfg));
  if (!std::isfinite(dt) || !(dt > 0.0) || !std::isfinite(settle_s) || settle_s < 0.0) {
    return fail(ErrorCode::InvalidArgument, "planner cycle must be > 0 s and settle >= 0 s");
  }
  auto blend = BlendedPath::make(path, cfg.tolerance_mm, cfg.rotary_tolerance_rad);
  if (!blend) return Unexpected{blend.error()};
  std::vector<char> slow;
  auto p = plan_blended(std::move(*blend), m, cfg, dt, settle_s, ik, max_cycles, &slow);
  if (slow.empty()) return p;
  // Orientation blends on a straight tip crossed below half the feed where the exact kink would be
  // a standstill (a rotary reversal within a small tolerance: the blend's curvature limits the
  // axes' acceleration and jerk there, and the jerk stage holds that speed over its reach): planned
  // with those kinks exact, where the plan comes to rest for its window only. The tolerances bound
  // the deviation. (plan_blended returned before its passes.)
  auto exact = BlendedPath::make(path, cfg.tolerance_mm, cfg.rotary_tolerance_rad, slow);
  if (!exact) return Unexpected{exact.error()};
  return plan_blended(std::move(*exact), m, cfg, dt, settle_s, ik, max_cycles, nullptr);
}

Result<Planner> Planner::plan_blended(BlendedPath blend, const kinematics::Machine& m,
                                      const PlannerConfig& cfg, double dt, double settle_s,
                                      const kinematics::IkOptions& ik, double max_cycles,
                                      std::vector<char>* slow) {
  const Path& path = blend.path();
  Planner p;
  p.blend_ = std::move(blend);
  p.dt_ = dt;
  p.length_ = path.length_mm();
  const BlendedPath& bp = p.blend_;
  const AxisLimits lim = detail::limits_of(m);
  // Sizes and a lower bound of the run from the inputs, refused before any planning.
  auto bounds = detail::plan_bounds(bp, m, cfg, dt, settle_s, max_cycles, ik);
  if (!bounds) return Unexpected{bounds.error()};

  Grid g = build_grid(bp, cfg, lim, bounds->window_s, dt);
  const std::size_t n = g.s.size();
  if (n < 2) return fail(ErrorCode::InvalidArgument, "the path has no length to plan along");
  const kinematics::PreparedMachine pm(m);  // the machine's geometry decided once
  auto slopes = interval_slopes(bp, m, pm, g.s, ik);
  if (!slopes) return Unexpected{slopes.error()};
  // The jerk stage's window: the largest A/J of the axes that move (whole cycles).
  std::array<bool, 5> moves{};
  for (std::size_t k = 0; k + 1 < n; ++k) {
    for (std::size_t j = 0; j < 5; ++j) moves[j] = moves[j] || std::abs((*slopes)[k][j]) > k_eps;
  }
  auto taps = detail::window_taps(m, moves, dt);
  if (!taps) return Unexpected{taps.error()};
  p.taps_ = std::max(*taps, bounds->taps);
  Derivatives d{g.s, g.kink, g.aux, *slopes};
  d.cache_d3();
  limit_curve(g, d, lim, dt);
  if (slow != nullptr) {
    slow_blends(g, d, lim, dt, bp, *slow);
    if (!slow->empty()) return p;  // to be planned with those vertices exact (plan)
  }
  std::vector<double> scale, er, K;  // repairs' factors (empty: all 1), eroded curve, scratch
  p.taps_ = best_window(g, d, lim, dt, p.taps_, er, K, p.x_);
  const double T = static_cast<double>(p.taps_) * dt;
  // Every interior standstill is held a window and a cycle longer than its dwell.
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (g.stop[k]) g.hold[k] += T + dt;
  }

  // Limits as thresholds of the verification (not limited: never exceeded).
  constexpr double k_inf = std::numeric_limits<double>::infinity();
  std::array<std::array<double, 5>, 3> thresholds{};
  for (std::size_t j = 0; j < 5; ++j) {
    thresholds[0][j] = lim.v[j] > 0.0 ? lim.v[j] * (1.0 - 1e-7) : k_inf;
    thresholds[1][j] = lim.a[j] > 0.0 ? lim.a[j] * (1.0 - 1e-7) : k_inf;
    thresholds[2][j] = lim.j[j] > 0.0 ? lim.j[j] * (1.0 - 1e-7) : k_inf;
  }
  p.s_ = g.s;  // the sampler's nodes and holds
  p.hold_ = std::move(g.hold);
  int repairs = 0;
  bool verified = false;
  for (;;) {
    if (repairs > 0) {  // the first round's plan is best_window's
      erode(g, scale, T, dt, er);
      topp_passes(d, lim, T, er, scale, K, p.x_);
    }
    // Times of arrival (constant σ̈ per interval) and holds.
    std::vector<double>& t = p.t_;
    t.swap(K);
    t.assign(n, 0.0);
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const double v = std::sqrt(p.x_[k]) + std::sqrt(p.x_[k + 1]);
      if (!(v > 0.0)) {
        return fail(ErrorCode::LimitExceeded,
                    fmt::format("the axis limits allow no motion at s = {:.3f} mm", g.s[k]));
      }
      t[k + 1] = t[k] + p.hold_[k] + 2.0 * (g.s[k + 1] - g.s[k]) / v;
    }
    p.root_.resize(n);
    p.rate_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double h = k + 1 < n ? p.s_[k + 1] - p.s_[k] : 0.0;
      p.root_[k] = std::sqrt(std::max(0.0, p.x_[k]));
      p.rate_[k] = h > 0.0 ? (p.x_[k + 1] - p.x_[k]) / (2.0 * h) : 0.0;
    }
    p.t_end_ = t[n - 1] + p.hold_[n - 1];
    p.motion_s_ = p.t_end_ + static_cast<double>(p.taps_ - 1) * dt;
    const double cycles = (p.motion_s_ + settle_s) / dt + 1.0;
    if (!(cycles <= max_cycles)) {
      return fail_field(ErrorCode::InvalidArgument, "max_cycles",
                        fmt::format("the planned motion takes {:.6g} s, {:.3g} cycles at a {:g} s "
                                    "cycle, more than max_cycles {:.3g}: check the feeds, dwells "
                                    "and axis limits, or raise the limit",
                                    p.motion_s_, cycles, dt, max_cycles));
    }
    p.count_ = static_cast<std::size_t>(std::ceil((p.motion_s_ + settle_s) / dt - 1e-9)) + 1;
    std::vector<std::array<double, 3>> bad;  // σ ranges to lower
    ROTSYNC_TRY(p.verify(m, pm, ik, thresholds, bad));
    if (bad.empty()) {
      verified = true;
      break;
    }
    if (repairs >= cfg.max_repairs) break;
    ++repairs;
    lower_where(g.s, bad, scale);
  }
  p.stats_.tolerance_mm = cfg.tolerance_mm;
  p.stats_.rotary_tolerance_rad = cfg.rotary_tolerance_rad;
  p.stats_.max_tip_deviation_mm = bp.max_tip_deviation_mm();
  p.stats_.max_orientation_deviation_rad = bp.max_orientation_deviation_rad();
  p.stats_.jerk_window_s = T;
  p.stats_.nodes = n;
  p.stats_.repairs = repairs;
  p.stats_.verified = verified;
  return p;
}

}  // namespace rotsync::interp
