// Acc/dec before interpolation: the S-curve profile stays on the path, respects the path
// acceleration and jerk limits (finite differences of s(t)) and each axis' velocity and
// acceleration limits (finite differences of the reference axes).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/smoothing/feed_profile.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync {
namespace {

struct Trace {
  std::vector<double> s, c;
  double max_err = 0.0;
};

Trace run(const kinematics::Machine& m, const smoothing::FeedProfileConfig& b) {
  testpiece::ReversalConfig t;
  const Path p = testpiece::reversal_path(t, m).value_or_throw();
  SimConfig sim;
  sim.filter = smoothing::moving_average_chain({0.001}, 0.001);  // identity: 1 tap
  sim.before = b;
  Trace tr;
  auto st = simulate(p, m, analysis::reversal_sim_config(t, sim), [&](const Sample& x) {
    tr.s.push_back(x.s_ref_mm);
    tr.c.push_back(x.ref[4]);
    tr.max_err = std::max(tr.max_err, std::abs(x.error_mm));
  });
  EXPECT_TRUE(st);
  return tr;
}

/// Max |k-th finite difference| / Δt^k.
double max_diff(const std::vector<double>& x, int k, double dt) {
  std::vector<double> d = x;
  for (int i = 0; i < k; ++i) {
    for (std::size_t j = 0; j + 1 < d.size(); ++j) d[j] = (d[j + 1] - d[j]) / dt;
    d.pop_back();
  }
  double m = 0.0;
  for (double v : d) m = std::max(m, std::abs(v));
  return m;
}

TEST(FeedProfile, StaysOnThePathAndRespectsAccelerationAndJerk) {
  const smoothing::FeedProfileConfig b{2000.0, 50000.0, true};
  const Trace tr = run(kinematics::paper_machine(), b);
  EXPECT_LT(tr.max_err, 1e-9);
  EXPECT_LE(max_diff(tr.s, 1, 0.001), 9180.0 / 60 * (1 + 1e-9));
  EXPECT_LE(max_diff(tr.s, 2, 0.001), 2000.0 * (1 + 1e-6));
  // Jerk: the acceleration steps become ramps of A/T_j = J (T_j = 40 cycles).
  EXPECT_LE(max_diff(tr.s, 3, 0.001), 50000.0 * (1 + 1e-3));
  EXPECT_GT(max_diff(tr.s, 3, 0.001), 0.9 * 50000.0);
}

TEST(FeedProfile, RespectsTheRotaryAxisVelocityAndAccelerationLimits) {
  kinematics::Machine m = kinematics::paper_machine();
  const int c = m.rotary_index('C');
  m.rotary[static_cast<std::size_t>(c)].max_velocity_rad_s = 0.5;  // the test needs 1.309
  m.rotary[static_cast<std::size_t>(c)].max_accel_rad_s2 = 4.0;
  const smoothing::FeedProfileConfig b{5000.0, 1e6, true};
  const Trace tr = run(m, b);
  EXPECT_LE(max_diff(tr.c, 1, 0.001), 0.5 * (1 + 1e-6));
  EXPECT_GT(max_diff(tr.c, 1, 0.001), 0.49);
  // Away from the reversal (a kink of C(s)) the acceleration limit holds.
  std::size_t k_rev = 0;
  while (k_rev < tr.s.size() && tr.s[k_rev] < 0.5 * 183.6) ++k_rev;
  const std::vector<double> c1(tr.c.begin(), tr.c.begin() + static_cast<long>(k_rev) - 10);
  const std::vector<double> c2(tr.c.begin() + static_cast<long>(k_rev) + 10, tr.c.end());
  EXPECT_LE(max_diff(c1, 2, 0.001), 4.0 * (1 + 1e-3));
  EXPECT_LE(max_diff(c2, 2, 0.001), 4.0 * (1 + 1e-3));
  // At the kink: planned corner speed a_jΔt/Δ plus what the jerk filter (T_j = 5 ms) lets
  // through, A_seg·T_j/4 with A_seg = a_j/|dC/ds|: a jump of at most (a_jΔt + a_j T_j/4·2)
  // per cycle in C velocity (Δ = 2|dC/ds|), i.e. 4·(1 + 0.005/0.001/2) = 14 rad/s².
  EXPECT_LE(max_diff(tr.c, 2, 0.001), 4.0 * (1 + 0.005 / 0.001 / 2) * (1 + 1e-3));
  // Without the axis limits the full feed is used.
  const Trace free = run(m, {5000.0, 1e6, false});
  EXPECT_GT(max_diff(free.c, 1, 0.001), 1.3);
}

TEST(FeedProfile, ValidateRejectsBadLimits) {
  EXPECT_FALSE(smoothing::validate(smoothing::FeedProfileConfig{0.0, 1.0, true}));
  EXPECT_FALSE(smoothing::validate(smoothing::FeedProfileConfig{100.0, -1.0, true}));
  EXPECT_FALSE(smoothing::validate(smoothing::FeedProfileConfig{1e4, 1.0, true}));  // A/J > 10 s
}

}  // namespace
}  // namespace rotsync
