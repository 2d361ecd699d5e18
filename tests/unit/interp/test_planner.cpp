// The planned scheme (interp::Planner) against independent references: the closed-form
// jerk-limited time of a straight line, the limit-derived feed at an exact rotary reversal,
// finite differences of the commanded axes against the machine's limits, the blend's
// deviations against its tolerances, and the WCS scheme when nothing limits the plan.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

kinematics::Machine paper_bc() { return kinematics::builtin_machine("paper-bc").value_or_throw(); }

/// A machine whose only limited axis is X (v, a, j).
kinematics::Machine x_limited(double v, double a, double j) {
  kinematics::Machine m = kinematics::paper_machine();
  for (auto& l : m.linear) l.max_velocity_mm_s = l.max_accel_mm_s2 = l.max_jerk_mm_s3 = 0.0;
  for (auto& r : m.rotary) r.max_velocity_rad_s = r.max_accel_rad_s2 = r.max_jerk_rad_s3 = 0.0;
  m.linear[0].max_velocity_mm_s = v;
  m.linear[0].max_accel_mm_s2 = a;
  m.linear[0].max_jerk_mm_s3 = j;
  return m;
}

/// A line along X in `blocks` equal collinear blocks.
Path line_x(double length, double feed, std::size_t blocks = 2) {
  std::vector<PathPoint> pts(blocks + 1);
  for (std::size_t i = 0; i <= blocks; ++i) {
    pts[i].tip = Vec3(length * static_cast<double>(i) / static_cast<double>(blocks), 10.0, 0.0);
    pts[i].rotary = std::array<double, 2>{0.0, 0.0};
    pts[i].feed_mm_s = feed;
  }
  return make_path(std::move(pts)).value_or_throw();
}

TEST(Planner, StraightLineTakesTheClosedFormJerkLimitedTime) {
  // Rest to rest over L reaching V and A (V/A >= A/J, L >= V^2/A + V A/J):
  // t = L/V + V/A + A/J.
  const double V = 100.0, A = 1000.0, J = 20000.0, L = 100.0;
  const kinematics::Machine m = x_limited(V, A, J);
  const Path p = line_x(L, 200.0);
  auto pl = interp::Planner::plan(p, m, {}, 0.001, 0.0);
  ASSERT_TRUE(pl) << pl.error().message;
  const double t_ref = L / V + V / A + A / J;
  // Allowances: the 0.1 % margin on each limit (~1 ms), the grid and one cycle of the
  // discrete moving average.
  EXPECT_NEAR(pl->motion_time_s(), t_ref, 3e-3);
  EXPECT_TRUE(pl->stats().verified);
}

constexpr double k_line_v = 100.0, k_line_a = 1000.0, k_line_j = 20000.0, k_line_l = 4000.0;

/// The closed-form profile over a 4 m line in `blocks` blocks: programmed angles that do not
/// turn, so the middle of each segment is planned at 64 grid spacings (the ends, where the
/// speed changes, at the grid). Checks the time and the node count; returns the plan.
interp::Planner plan_long_line(std::size_t blocks) {
  const double V = k_line_v, A = k_line_a, J = k_line_j, L = k_line_l;
  const kinematics::Machine m = x_limited(V, A, J);
  const Path p = line_x(L, 200.0, blocks);
  const interp::PlannerConfig cfg;
  interp::Planner pl = interp::Planner::plan(p, m, cfg, 0.001, 0.0).value_or_throw();
  const double t_ref = L / V + V / A + A / J;
  // Allowances: the 0.1 % margin on each limit (L/V · 1e-3 = 40 ms here) and 3 ms as above.
  EXPECT_NEAR(pl.motion_time_s(), t_ref, 1e-3 * t_ref + 3e-3) << blocks << " blocks";
  EXPECT_GE(pl.motion_time_s(), t_ref - 3e-3) << blocks << " blocks";
  EXPECT_TRUE(pl.stats().verified);
  // Memory: far fewer nodes than the length over the grid (8 000).
  EXPECT_LT(static_cast<double>(pl.stats().nodes), 0.2 * L / cfg.grid_mm) << blocks << " blocks";
  return pl;
}

TEST(Planner, LongStraightLineOnTheCoarseGridTakesTheClosedFormTime) {
  const interp::Planner pl = plan_long_line(2);
  // And the finite differences of the commanded X stay within the limits.
  const kinematics::Machine m = x_limited(k_line_v, k_line_a, k_line_j);
  const Path p = line_x(k_line_l, 200.0);
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Planned;
  analysis::AxisLoadAccumulator loads(m, sim.filter.cycle_s);
  auto st = simulate(p, m, sim, [&](const Sample& s) { loads.add(s); });
  ASSERT_TRUE(st) << st.error().message;
  const analysis::AxisLoad x = loads.finish().axis[0];
  EXPECT_LE(x.velocity.value, k_line_v * (1.0 + 1e-6));
  EXPECT_LE(x.accel.value, k_line_a * (1.0 + 1e-6));
  EXPECT_LE(x.jerk.value, k_line_j * (1.0 + 1e-6));
  EXPECT_GT(x.velocity.value, 0.99 * k_line_v);  // it does reach the limit
}

TEST(Planner, LineInShortCollinearBlocksTakesTheClosedFormTimeOnACoarseGrid) {
  // Regression (the 45 mm blocks of process_bench.py planned 180 001 nodes, 0.5 mm apart):
  // no speed change starts at a vertex between collinear blocks of the same feed, so the
  // coarse grid runs through it. 4 m in 400 blocks of 10 mm: as the unsplit line.
  plan_long_line(400);
}

TEST(Planner, ExactReversalBelowHalfTheFeedBecomesAStandstill) {
  // The limit-derived feed at which the axes could cross the exact kink (below) is far
  // below half the feed: the plan stops there instead (its jerk stage then rests on it
  // rather than holding the tiny feed over its whole reach).
  const kinematics::Machine m = paper_bc();
  testpiece::ReversalConfig t;
  const Path p = testpiece::reversal_path(t, m).value_or_throw();
  interp::PlannerConfig cfg;
  cfg.tolerance_mm = 0.0;
  cfg.rotary_tolerance_rad = 0.0;
  const double dt = 0.001;
  auto pl = interp::Planner::plan(p, m, cfg, dt, 0.0);
  ASSERT_TRUE(pl) << pl.error().message;
  // Independent bound: the slope jumps of every axis at the reversal, from the kinematics
  // at ±1 mm (the axes are linear in s there up to the curvature of X, Y), then
  // σ̇ <= min_j min(A_j Δt, J_j Δt²) / |Δq'_j|.
  const double sm = 0.5 * p.length_mm();
  auto axes_at = [&](double s) {
    std::size_t h = 1;
    const PathSample ps = evaluate(p, s, h);
    const Vec3 lin = kinematics::linear_for(m, ps.tip, (*ps.rotary)[0], (*ps.rotary)[1]);
    return std::array<double, 5>{lin.x(), lin.y(), lin.z(), (*ps.rotary)[0], (*ps.rotary)[1]};
  };
  const double e = 1e-4;
  const auto q0 = axes_at(sm - e), q1 = axes_at(sm), q2 = axes_at(sm + e);
  const double A[5] = {m.linear[0].max_accel_mm_s2, m.linear[1].max_accel_mm_s2,
                       m.linear[2].max_accel_mm_s2, m.rotary[0].max_accel_rad_s2,
                       m.rotary[1].max_accel_rad_s2};
  const double Jk[5] = {m.linear[0].max_jerk_mm_s3, m.linear[1].max_jerk_mm_s3,
                        m.linear[2].max_jerk_mm_s3, m.rotary[0].max_jerk_rad_s3,
                        m.rotary[1].max_jerk_rad_s3};
  double bound = 1e300;
  for (std::size_t j = 0; j < 5; ++j) {
    const double jump = std::abs((q2[j] - q1[j]) / e - (q1[j] - q0[j]) / e);
    if (jump < 1e-9) continue;
    bound = std::min({bound, A[j] * dt / jump, Jk[j] * dt * dt / jump});
  }
  ASSERT_LT(bound, 1.0);  // mm/s: the reversal nearly stops the motion
  const auto& s = pl->nodes_mm();
  const auto v = pl->node_speeds_mm_s();
  const auto it = std::min_element(
      s.begin(), s.end(), [&](double a, double b) { return std::abs(a - sm) < std::abs(b - sm); });
  ASSERT_LT(std::abs(*it - sm), 1e-9);
  const double v_rev = v[static_cast<std::size_t>(it - s.begin())];
  ASSERT_LT(bound, 0.5 * t.feed_mm_min / 60.0);
  EXPECT_EQ(v_rev, 0.0);
}

/// Loads of the planned reversal test on paper-bc.
analysis::AxisLoads planned_loads(double feed, const interp::PlannerConfig& pc, SimStats* st) {
  const kinematics::Machine m = paper_bc();
  testpiece::ReversalConfig t;
  t.feed_mm_min = feed;
  const Path p = testpiece::reversal_path(t, m).value_or_throw();
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Planned;
  sim.planner = pc;
  return analysis::simulate_loads(p, m, analysis::reversal_sim_config(t, sim), st).value_or_throw();
}

TEST(Planner, FiniteDifferencesOfThePlannedAxesStayWithinEveryLimit) {
  for (double tol_deg : {0.0, 0.1, 1.0}) {
    interp::PlannerConfig pc;
    pc.rotary_tolerance_rad = deg_to_rad(tol_deg);
    SimStats st;
    const analysis::AxisLoads loads = planned_loads(9180.0, pc, &st);
    for (const auto& a : loads.axis) {
      EXPECT_LE(a.worst_ratio(), 1.0 + 1e-6) << a.name << " at rotary tolerance " << tol_deg;
    }
    EXPECT_TRUE(loads.violations.empty());
    EXPECT_LT(st.max_abs_error_mm, 1e-6);  // the tip stays on the line
    ASSERT_TRUE(st.plan);
    EXPECT_TRUE(st.plan->verified);
  }
}

TEST(Planner, BlendDeviatesWithinTheTolerances) {
  const kinematics::Machine m = paper_bc();
  // A tip corner (90°, then 45°) with a rotary kink at each vertex.
  std::vector<PathPoint> pts(4);
  const Vec3 tips[4] = {{0, 0, 0}, {20, 0, 0}, {20, 20, 0}, {40, 40, 0}};
  const double c[4] = {0.0, 0.3, -0.1, 0.2};
  for (std::size_t i = 0; i < 4; ++i) {
    pts[i].tip = tips[i];
    pts[i].rotary = std::array<double, 2>{0.1 * c[i], c[i]};
    pts[i].feed_mm_s = 100.0;
  }
  const Path p = make_path(std::move(pts)).value_or_throw();
  for (double tol : {0.001, 0.01, 0.5}) {
    const double rtol = deg_to_rad(10.0 * tol);
    auto b = interp::BlendedPath::make(p, tol, rtol);
    ASSERT_TRUE(b);
    double dev_tip = 0.0, dev_rot = 0.0;
    std::size_t hb = 1, hp = 1, hn = 1;
    for (int k = 0; k <= 200000; ++k) {
      const double s = p.length_mm() * k / 200000.0;
      const PathSample bs = b->at(s, hb);
      const PathSample ps = evaluate(p, s, hp);
      // Tip: distance to the programmed polyline; rotary: sum of the axes' deviations.
      dev_tip = std::max(dev_tip, closest_point(p, bs.tip, s - 5.0, s + 5.0, hn).distance_mm);
      dev_rot = std::max(dev_rot, std::abs((*bs.rotary)[0] - (*ps.rotary)[0]) +
                                      std::abs((*bs.rotary)[1] - (*ps.rotary)[1]));
    }
    EXPECT_LE(dev_tip, tol * (1.0 + 1e-9));
    EXPECT_LE(dev_rot, rtol * (1.0 + 1e-9));
    if (tol <= 0.01) {  // not capped by half a segment: the blends use their tolerances
      EXPECT_GT(dev_tip, 0.3 * tol);  // the corner is rounded, not left alone
      EXPECT_GT(dev_rot, 0.9 * rtol);
    }
    EXPECT_LE(b->max_orientation_deviation_rad(), rtol * (1.0 + 1e-12));
  }
}

TEST(Planner, HugeLimitsAndZeroTolerancesEqualTheWcsScheme) {
  kinematics::Machine m = paper_bc();
  // A/J = 1 ms: the jerk stage is a single cycle.
  for (auto& l : m.linear) l.max_velocity_mm_s = l.max_accel_mm_s2 = 1e12, l.max_jerk_mm_s3 = 1e15;
  for (auto& r : m.rotary)
    r.max_velocity_rad_s = r.max_accel_rad_s2 = 1e12, r.max_jerk_rad_s3 = 1e15;
  testpiece::ReversalConfig t;
  const Path p = testpiece::reversal_path(t, m).value_or_throw();
  SimConfig sim;
  sim.planner.tolerance_mm = 0.0;
  sim.planner.rotary_tolerance_rad = 0.0;
  sim.planner.grid_mm = 0.01;  // the start and stop take one grid interval each at the feed
  sim.scheme = smoothing::Scheme::Wcs;
  const auto wcs = simulate(p, m, analysis::reversal_sim_config(t, sim)).value_or_throw();
  sim.scheme = smoothing::Scheme::Planned;
  double max_cmd_minus_ref = 0.0;
  const auto pl = simulate(p, m, analysis::reversal_sim_config(t, sim), [&](const Sample& s) {
                    for (std::size_t j = 0; j < 5; ++j) {
                      max_cmd_minus_ref =
                          std::max(max_cmd_minus_ref, std::abs(s.cmd[j] - s.ref[j]));
                    }
                  }).value_or_throw();
  EXPECT_NEAR(pl.max_abs_error_mm, wcs.max_abs_error_mm, 1e-9);
  EXPECT_LT(pl.max_abs_error_mm, 1e-9);
  EXPECT_LT(max_cmd_minus_ref, 1e-9);  // the commanded pose is the programmed one
  // At the programmed feed all the way (the ends accelerate within a cycle).
  EXPECT_NEAR(pl.motion_time_s, t.length_mm / (t.feed_mm_min / 60.0), 2e-3);
}

TEST(Planner, ValidateRejectsBadSettings) {
  interp::PlannerConfig c;
  c.tolerance_mm = -1.0;
  EXPECT_FALSE(interp::validate(c));
  c = {};
  c.rotary_tolerance_rad = 1.0;
  EXPECT_FALSE(interp::validate(c));
  c = {};
  c.grid_mm = 0.0;
  EXPECT_FALSE(interp::validate(c));
  EXPECT_TRUE(interp::validate(interp::PlannerConfig{}));
}

}  // namespace
}  // namespace rotsync
