// How close the planned scheme comes to the time optimum on the exact reversal path, against
// references written here independently of the planner: an acceleration-limited TOPP-RA
// pass on a fine uniform grid (bisection for the controllable sets; a lower bound of every
// feasible motion, jerk-limited or not), and the independent jerk-limited optima
// (issue 28: a TOPP-RA pass then a sequential LP adding jerk, scaled until feasible when
// sampled at the cycle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/interp/planner.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync {
namespace {

kinematics::Machine machine(const std::string& name, bool jerk) {
  kinematics::Machine m = kinematics::builtin_machine(name).value_or_throw();
  if (!jerk) {
    for (auto& l : m.linear) l.max_jerk_mm_s3 = 0.0;
    for (auto& r : m.rotary) r.max_jerk_rad_s3 = 0.0;
  }
  return m;
}

Path exact_reversal(const kinematics::Machine& m, double feed) {
  testpiece::ReversalConfig t;
  t.feed_mm_min = feed;
  return testpiece::reversal_path(t, m).value_or_throw();
}

interp::PlannerConfig exact() {
  interp::PlannerConfig c;
  c.tolerance_mm = 0.0;
  c.rotary_tolerance_rad = 0.0;
  return c;
}

/// Acceleration-limited time-optimal motion along the programmed path (no blending): nodes
/// every h mm within each segment, axes from the programmed angles (linear_for), q' and q''
/// by central differences inside a segment (one-sided at its ends), at each vertex with a
/// slope change a standstill (an axis velocity cannot jump under an acceleration limit).
/// Backward pass: the largest x = σ̇² at node k from which some admissible σ̈ reaches
/// [0, K_{k+1}], by bisection; forward pass: the largest admissible σ̈. Returns the time.
double topp_ra_time(const Path& p, const kinematics::Machine& m, double h_mm) {
  struct Node {
    double s;
    std::array<double, 5> q;
    double feed;
    bool stop;
  };
  std::vector<Node> nodes;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double s0 = p.s_mm[i - 1], s1 = p.s_mm[i];
    const auto steps = static_cast<std::size_t>(std::ceil((s1 - s0) / h_mm));
    for (std::size_t k = (i == 1 ? 0 : 1); k <= steps; ++k) {
      const double s = s0 + (s1 - s0) * static_cast<double>(k) / static_cast<double>(steps);
      // Evaluated on the segment's own line (at its end the vertex).
      const double u = static_cast<double>(k) / static_cast<double>(steps);
      const Vec3 tip = p.points[i - 1].tip + u * (p.points[i].tip - p.points[i - 1].tip);
      const auto& ra = *p.points[i - 1].rotary;
      const auto& rb = *p.points[i].rotary;
      const double r1 = ra[0] + u * (rb[0] - ra[0]), r2 = ra[1] + u * (rb[1] - ra[1]);
      const Vec3 lin = kinematics::linear_for(m, tip, r1, r2);
      nodes.push_back({s,
                       {lin.x(), lin.y(), lin.z(), r1, r2},
                       p.points[i].feed_mm_s,
                       k == steps});  // every vertex of the reversal path is a kink or an end
    }
  }
  nodes.front().stop = true;
  const std::size_t n = nodes.size();
  const double A[5] = {m.linear[0].max_accel_mm_s2, m.linear[1].max_accel_mm_s2,
                       m.linear[2].max_accel_mm_s2, m.rotary[0].max_accel_rad_s2,
                       m.rotary[1].max_accel_rad_s2};
  const double V[5] = {m.linear[0].max_velocity_mm_s, m.linear[1].max_velocity_mm_s,
                       m.linear[2].max_velocity_mm_s, m.rotary[0].max_velocity_rad_s,
                       m.rotary[1].max_velocity_rad_s};
  // q' and q'' at node k: central differences inside a segment, at a vertex or an end
  // the interval leaving it (the last node: the arriving one).
  auto deriv = [&](std::size_t k, std::size_t j, double& d1, double& d2) {
    if (k > 0 && k + 1 < n && !nodes[k].stop) {
      const double hl = nodes[k].s - nodes[k - 1].s, hr = nodes[k + 1].s - nodes[k].s;
      const double ml = (nodes[k].q[j] - nodes[k - 1].q[j]) / hl;
      const double mr = (nodes[k + 1].q[j] - nodes[k].q[j]) / hr;
      d1 = 0.5 * (ml + mr);
      d2 = 2.0 * (mr - ml) / (hl + hr);
    } else {
      const std::size_t a = k + 1 < n ? k : k - 1;
      d1 = (nodes[a + 1].q[j] - nodes[a].q[j]) / (nodes[a + 1].s - nodes[a].s);
      d2 = 0.0;
    }
  };
  // Admissible σ̈ at node k for x: [lo, hi] (empty if lo > hi), and the cap on x.
  auto accel_range = [&](std::size_t k, double x, double& lo, double& hi) {
    lo = -1e300, hi = 1e300;
    for (std::size_t j = 0; j < 5; ++j) {
      double d1 = 0.0, d2 = 0.0;
      deriv(k, j, d1, d2);
      if (!(A[j] > 0.0)) continue;
      if (std::abs(d1) < 1e-12) {
        if (std::abs(d2 * x) > A[j]) lo = 1e300;
        continue;
      }
      const double a = (A[j] - d2 * x) / d1, b = (-A[j] - d2 * x) / d1;
      lo = std::max(lo, std::min(a, b));
      hi = std::min(hi, std::max(a, b));
    }
  };
  auto x_cap = [&](std::size_t k) {
    if (nodes[k].stop) return 0.0;
    double x = nodes[k].feed * nodes[k].feed;
    for (std::size_t j = 0; j < 5; ++j) {
      double d1 = 0.0, d2 = 0.0;
      deriv(k, j, d1, d2);
      if (V[j] > 0.0 && std::abs(d1) > 1e-12) x = std::min(x, std::pow(V[j] / d1, 2));
    }
    return x;
  };
  std::vector<double> K(n, 0.0), x(n, 0.0);
  for (std::size_t k = n - 1; k-- > 0;) {
    const double h = nodes[k + 1].s - nodes[k].s;
    auto feasible = [&](double xv) {
      double lo = 0.0, hi = 0.0;
      accel_range(k, xv, lo, hi);
      lo = std::max(lo, -xv / (2.0 * h));
      hi = std::min(hi, (K[k + 1] - xv) / (2.0 * h));
      return lo <= hi;
    };
    double a = 0.0, b = x_cap(k);
    if (feasible(b)) {
      K[k] = b;
      continue;
    }
    for (int it = 0; it < 80; ++it) {
      const double c = 0.5 * (a + b);
      (feasible(c) ? a : b) = c;
    }
    K[k] = a;
  }
  double t = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double h = nodes[k + 1].s - nodes[k].s;
    double lo = 0.0, hi = 0.0;
    accel_range(k, x[k], lo, hi);
    const double u = std::min(hi, (K[k + 1] - x[k]) / (2.0 * h));
    x[k + 1] = std::clamp(x[k] + 2.0 * h * u, 0.0, K[k + 1]);
    t += 2.0 * h / (std::sqrt(x[k]) + std::sqrt(x[k + 1]));
  }
  return t;
}

/// Position along a rest-to-rest S-curve of length L under constant path limits V, A, J
/// (jerk ±J, acceleration up to A, speed up to V; V lowered by bisection where the path is
/// too short to reach it): its duration, and σ(t) by exact integration of the jerk phases.
struct SCurve {
  std::vector<std::array<double, 2>> phases;  ///< {duration, jerk}
  double duration = 0.0;

  SCurve(double L, double V, double A, double J) {
    auto ramp = [&](double v, double& tj, double& ta) {  // 0 -> v; returns its distance
      if (v * J >= A * A) {
        tj = A / J, ta = v / A - A / J;
      } else {
        tj = std::sqrt(v / J), ta = 0.0;
      }
      return v * (2.0 * tj + ta) / 2.0;
    };
    double tj = 0.0, ta = 0.0;
    if (2.0 * ramp(V, tj, ta) > L) {
      double lo = 0.0, hi = V;
      for (int it = 0; it < 100; ++it) {
        const double m = 0.5 * (lo + hi);
        (2.0 * ramp(m, tj, ta) > L ? hi : lo) = m;
      }
      V = lo;
    }
    const double tc = (L - 2.0 * ramp(V, tj, ta)) / V;
    phases = {{tj, J}, {ta, 0.0}, {tj, -J}, {tc, 0.0}, {tj, -J}, {ta, 0.0}, {tj, J}};
    for (const auto& ph : phases) duration += ph[0];
  }
  [[nodiscard]] double at(double t) const {
    double s = 0.0, v = 0.0, a = 0.0;
    for (const auto& [d, j] : phases) {
      const double h = std::min(d, std::max(0.0, t));
      s += v * h + a * h * h / 2.0 + j * h * h * h / 6.0;
      v += a * h + j * h * h / 2.0;
      a += j * h;
      t -= d;
    }
    return s;
  }
};

/// The axes of the programmed (exact) reversal path at σ: on segment i's own line.
std::array<double, 5> axes_at(const Path& p, const kinematics::Machine& m, double s) {
  std::size_t i = 1;
  while (i + 1 < p.size() && s > p.s_mm[i]) ++i;
  const double u = std::clamp((s - p.s_mm[i - 1]) / (p.s_mm[i] - p.s_mm[i - 1]), 0.0, 1.0);
  const Vec3 tip = p.points[i - 1].tip + u * (p.points[i].tip - p.points[i - 1].tip);
  const auto& ra = *p.points[i - 1].rotary;
  const auto& rb = *p.points[i].rotary;
  const double r1 = ra[0] + u * (rb[0] - ra[0]), r2 = ra[1] + u * (rb[1] - ra[1]);
  const Vec3 lin = kinematics::linear_for(m, tip, r1, r2);
  return {lin.x(), lin.y(), lin.z(), r1, r2};
}

/// True if every axis's backward differences (velocity, acceleration, jerk) of σ at the
/// cycles stay within the machine's limits.
bool within_limits(const Path& p, const kinematics::Machine& m, const std::vector<double>& sigma,
                   double dt) {
  std::array<std::array<double, 5>, 3> lim{};
  for (std::size_t j = 0; j < 3; ++j) {
    lim[0][j] = m.linear[j].max_velocity_mm_s, lim[1][j] = m.linear[j].max_accel_mm_s2;
    lim[2][j] = m.linear[j].max_jerk_mm_s3;
  }
  for (std::size_t j = 0; j < 2; ++j) {
    lim[0][3 + j] = m.rotary[j].max_velocity_rad_s, lim[1][3 + j] = m.rotary[j].max_accel_rad_s2;
    lim[2][3 + j] = m.rotary[j].max_jerk_rad_s3;
  }
  std::vector<std::array<double, 5>> q;
  for (double s : sigma) q.push_back(axes_at(p, m, s));
  for (std::size_t i = 3; i < q.size(); ++i) {
    for (std::size_t j = 0; j < 5; ++j) {
      const double v0 = (q[i][j] - q[i - 1][j]) / dt, v1 = (q[i - 1][j] - q[i - 2][j]) / dt;
      const double v2 = (q[i - 2][j] - q[i - 3][j]) / dt;
      const double a0 = (v0 - v1) / dt, a1 = (v1 - v2) / dt;
      if (std::abs(v0) > lim[0][j] || std::abs(a0) > lim[1][j] ||
          std::abs((a0 - a1) / dt) > lim[2][j]) {
        return false;
      }
    }
  }
  return true;
}

/// A feasible jerk-limited motion along the exact path, independent of the planner: each
/// stretch between the path's vertices (all of them kinks: standstills) an S-curve under
/// constant path limits (the feed, A, J), A on a geometric grid and for each
/// the largest J found by bisection for which the stretch, sampled at the cycle from rest
/// to rest, keeps every axis within its limits; the fastest pair per stretch (A in steps
/// of 10 %, then of 1 % around the best). Each stretch starts on a cycle; the whole motion
/// is checked again at the end. Returns the sum of the stretches' durations.
double jerk_limited_reference(const Path& p, const kinematics::Machine& m, double dt) {
  std::vector<double> sigma{0.0, 0.0, 0.0};  // at rest before the start
  double total = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double s0 = p.s_mm[i - 1], L = p.s_mm[i] - s0, V = p.points[i].feed_mm_s;
    auto samples = [&](const SCurve& c) {
      std::vector<double> out{s0, s0, s0};
      const auto n = static_cast<std::size_t>(std::ceil(c.duration / dt));
      for (std::size_t k = 1; k <= n + 3; ++k) {
        out.push_back(s0 + std::min(L, c.at(static_cast<double>(k) * dt)));
      }
      return out;
    };
    double best = std::numeric_limits<double>::infinity(), best_a = 0.0;
    std::vector<double> best_s;
    auto try_a = [&](double A) {
      double lo = 0.0, hi = 2000.0 * V;  // J: feasible at lo, not at hi
      if (within_limits(p, m, samples(SCurve(L, V, A, hi)), dt)) lo = hi;
      for (int it = 0; it < 40 && hi - lo > 2e-3 * hi; ++it) {
        const double mid = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
        (within_limits(p, m, samples(SCurve(L, V, A, mid)), dt) ? lo : hi) = mid;
      }
      if (!(lo > 0.0)) return;
      const SCurve c(L, V, A, lo);
      if (c.duration < best) best = c.duration, best_a = A, best_s = samples(c);
    };
    for (double A = 20.0 * V; A >= 0.2 * V; A /= 1.1) try_a(A);  // coarse, then ±10 % by 1 %
    const double a0 = best_a;
    for (double f = 0.9; f <= 1.1; f += 0.01) try_a(a0 * f);
    EXPECT_TRUE(std::isfinite(best)) << "stretch " << i;
    total += best;
    // Its samples from its first cycle to its end (the previous one's end is its start).
    const auto n = static_cast<long>(std::ceil(best / dt - 1e-9));
    sigma.insert(sigma.end(), best_s.begin() + 3, best_s.begin() + 3 + n);
  }
  for (int k = 0; k < 3; ++k) sigma.push_back(sigma.back());
  EXPECT_TRUE(within_limits(p, m, sigma, dt));  // the concatenated motion, at every cycle
  return total;
}

struct Case {
  const char* machine;
  double feed;
  double jerk_optimum_s;  ///< issue 28's independent feasible jerk-limited optimum
};
constexpr Case k_cases[] = {
    {"paper-bc", 9180.0, 1.438},
    {"paper-bc", 7120.0, 1.761},
    {"paper-bc", 3060.0, 3.756},
    {"bc-head-table", 9180.0, 1.437},
};

TEST(PlannerOptimal, TheReferenceTimeConvergesWithItsGrid) {
  // The reference itself: halving its grid changes its time by less than 0.05 %.
  const kinematics::Machine m = machine("paper-bc", false);
  const Path p = exact_reversal(m, 9180.0);
  const double t1 = topp_ra_time(p, m, 0.01), t2 = topp_ra_time(p, m, 0.005);
  EXPECT_NEAR(t1, t2, 5e-4 * t2);
  EXPECT_GT(t2, p.length_mm() / (9180.0 / 60.0));  // slower than the feed all the way
}

TEST(PlannerOptimal, WithoutJerkLimitsWithinHalfAPercentOfTheAccelerationLimitedOptimum) {
  for (const Case& c : k_cases) {
    const kinematics::Machine m = machine(c.machine, false);
    const Path p = exact_reversal(m, c.feed);
    const double ref = topp_ra_time(p, m, 0.005);
    auto pl = interp::Planner::plan(p, m, exact(), 0.001, 0.0);
    ASSERT_TRUE(pl) << pl.error().message;
    const double t = pl->motion_time_s();
    EXPECT_GE(t, ref * (1.0 - 1e-3)) << c.machine << " F" << c.feed;  // may not beat it
    EXPECT_LE(t, ref * 1.005) << c.machine << " F" << c.feed << ": reference " << ref;
    EXPECT_TRUE(pl->stats().verified);
  }
}

TEST(PlannerOptimal, WithJerkLimitsNeverFasterThanTheAccelerationLimitedOptimum) {
  // The acceleration-limited optimum bounds every jerk-limited motion from below (and the
  // issue's jerk-limited optima lie above it: a check of that table).
  for (const Case& c : k_cases) {
    const kinematics::Machine m = machine(c.machine, true);
    const Path p = exact_reversal(m, c.feed);
    auto pl = interp::Planner::plan(p, m, exact(), 0.001, 0.0);
    ASSERT_TRUE(pl) << pl.error().message;
    const double lower = topp_ra_time(p, machine(c.machine, false), 0.01);
    EXPECT_GE(pl->motion_time_s(), lower * (1.0 - 1e-3)) << c.machine << " F" << c.feed;
    EXPECT_GE(c.jerk_optimum_s, lower * (1.0 - 1e-3)) << c.machine << " F" << c.feed;
    EXPECT_TRUE(pl->stats().verified);
  }
}

TEST(PlannerOptimal, WithJerkLimitsWithinThreePercentOfAnIndependentFeasibleJerkLimitedMotion) {
  // Issue 28: within 3 % of a feasible jerk-limited motion computed here (S-curves under
  // constant path limits, the fastest feasible at the cycle); and within 3 % of the issue's
  // independent jerk-limited optimum (a TOPP-RA pass then a sequential LP adding jerk).
  for (const Case& c : k_cases) {
    const kinematics::Machine m = machine(c.machine, true);
    const Path p = exact_reversal(m, c.feed);
    auto pl = interp::Planner::plan(p, m, exact(), 0.001, 0.0);
    ASSERT_TRUE(pl) << pl.error().message;
    const double t = pl->motion_time_s();
    const double ref = jerk_limited_reference(p, m, 0.001);
    EXPECT_LE(t, 1.03 * ref) << c.machine << " F" << c.feed << ": reference " << ref;
    EXPECT_LE(t, 1.03 * c.jerk_optimum_s) << c.machine << " F" << c.feed;
    EXPECT_TRUE(pl->stats().verified);
    std::printf("%s F%.0f: planned %.4f s, S-curve reference %.4f s, issue's optimum %.3f s\n",
                c.machine, c.feed, t, ref, c.jerk_optimum_s);
  }
}

TEST(PlannerOptimal, WithARotaryToleranceOfATenthOfADegreeWithinThreePercentToo) {
  // Regression (issue 28): at 0.1° the reversal's blend (±0.61 mm) can be crossed at about
  // 22 mm/s only (the jerk of C's curvature rate), which the jerk stage holds over its
  // reach: the plan took 1.5356 s, 1.079 times the optimum within that tolerance
  // (1.423 s). The exact path lies within every tolerance, so the S-curve motion along it
  // is a feasible motion within 0.1° too: the plan must come within 3 % of both.
  const kinematics::Machine m = machine("paper-bc", true);
  const Path p = exact_reversal(m, 9180.0);
  interp::PlannerConfig cfg;
  cfg.tolerance_mm = 0.0;
  cfg.rotary_tolerance_rad = 0.1 * 3.14159265358979323846 / 180.0;
  auto pl = interp::Planner::plan(p, m, cfg, 0.001, 0.0);
  ASSERT_TRUE(pl) << pl.error().message;
  const double t = pl->motion_time_s(), ref = jerk_limited_reference(p, m, 0.001);
  EXPECT_LE(t, 1.03 * 1.423);
  EXPECT_LE(t, 1.03 * ref) << "reference " << ref;
  EXPECT_TRUE(pl->stats().verified);
  EXPECT_LE(pl->stats().max_orientation_deviation_rad, cfg.rotary_tolerance_rad);
  std::printf("paper-bc F9180, 0.1 deg: planned %.4f s, S-curve reference %.4f s\n", t, ref);
}

TEST(PlannerOptimal, FiniteDifferencesAtEveryCycleStayWithinTheLimitsOnEveryCase) {
  for (const Case& c : k_cases) {
    const kinematics::Machine m = machine(c.machine, true);
    testpiece::ReversalConfig t;
    t.feed_mm_min = c.feed;
    const Path p = testpiece::reversal_path(t, m).value_or_throw();
    SimConfig sim;
    sim.scheme = smoothing::Scheme::Planned;
    sim.planner = exact();
    SimStats st;
    const analysis::AxisLoads loads =
        analysis::simulate_loads(p, m, analysis::reversal_sim_config(t, sim), &st).value_or_throw();
    for (const auto& a : loads.axis) {
      EXPECT_LE(a.worst_ratio(), 1.0 + 1e-6) << a.name << " on " << c.machine << " F" << c.feed;
    }
  }
}

}  // namespace
}  // namespace rotsync
