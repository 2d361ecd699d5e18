// Axis loads against closed forms: constant rotation, a ramp, a cubic, and the FIR chain's
// velocity / acceleration / jerk plateaus F, F/T1, F/(T1 T2) on a straight line.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/kinematics/catalog.hpp"

namespace rotsync::analysis {
namespace {

constexpr double k_dt = 1e-3;

kinematics::Machine unlimited() {
  kinematics::Machine m = kinematics::paper_machine();
  return m;  // no dynamic limits (all 0), infinite travel
}

TEST(AxisLoads, ConstantRotationHasPeakVelocityOmegaAndNoAccelerationOrJerk) {
  const kinematics::Machine m = unlimited();
  AxisLoadAccumulator acc(m, k_dt);
  const double w = 2.0;  // rad/s
  for (int k = 0; k <= 1000; ++k) {
    Axes5 a;
    a[4] = w * k * k_dt;
    acc.add(k * k_dt, a);
  }
  const AxisLoads l = acc.finish();
  EXPECT_NEAR(l.axis[4].velocity.value, w, 1e-9);
  EXPECT_LT(l.axis[4].accel.value, 1e-6);
  EXPECT_LT(l.axis[4].jerk.value, 1e-2);
  EXPECT_EQ(l.axis[0].velocity.value, 0.0);
  EXPECT_NEAR(l.axis[4].max_pos, 2.0, 1e-12);
  EXPECT_TRUE(l.violations.empty());
}

TEST(AxisLoads, RampHasConstantAccelerationAndLinearVelocity) {
  const kinematics::Machine m = unlimited();
  AxisLoadAccumulator acc(m, k_dt);
  const double alpha = 300.0;  // mm/s²
  const int n = 500;
  for (int k = 0; k <= n; ++k) {
    const double t = k * k_dt;
    Axes5 a;
    a[0] = 0.5 * alpha * t * t;
    acc.add(t, a);
  }
  const AxisLoads l = acc.finish();
  // Backward difference of ½αt²: α(t_k − Δt/2), largest at the last sample.
  EXPECT_NEAR(l.axis[0].velocity.value, alpha * (n * k_dt - 0.5 * k_dt), 1e-8);
  EXPECT_DOUBLE_EQ(l.axis[0].velocity.t_s, n * k_dt);
  EXPECT_NEAR(l.axis[0].accel.value, alpha, 1e-5);
  EXPECT_LT(l.axis[0].jerk.value, 0.05);
}

TEST(AxisLoads, CubicHasConstantJerk) {
  const kinematics::Machine m = unlimited();
  AxisLoadAccumulator acc(m, k_dt);
  const double jerk = 5000.0;  // mm/s³
  for (int k = 0; k <= 200; ++k) {
    const double t = k * k_dt;
    Axes5 a;
    a[1] = jerk * t * t * t / 6.0;
    acc.add(t, a);
  }
  EXPECT_NEAR(acc.finish().axis[1].jerk.value, jerk, 0.05);
}

TEST(AxisLoads, LimitsAreFlaggedOnlyWhenExceeded) {
  kinematics::Machine m = unlimited();
  m.rotary[1].max_velocity_rad_s = 1.5;   // below ω = 2
  m.rotary[0].max_velocity_rad_s = 10.0;  // B does not move
  m.rotary[1].max_rad = 1.0;              // C reaches 2 rad
  m.rotary[1].min_rad = -1.0;
  AxisLoadAccumulator acc(m, k_dt);
  for (int k = 0; k <= 1000; ++k) {
    Axes5 a;
    a[4] = 2.0 * k * k_dt;
    acc.add(k * k_dt, a);
  }
  const AxisLoads l = acc.finish();
  EXPECT_TRUE(l.axis[4].velocity_exceeded);
  EXPECT_FALSE(l.axis[4].accel_exceeded);  // not limited
  EXPECT_FALSE(l.axis[3].velocity_exceeded);
  EXPECT_TRUE(l.axis[4].travel_exceeded);
  EXPECT_TRUE(l.dynamic_exceeded());
  ASSERT_EQ(l.violations.size(), 2u);
  EXPECT_NE(l.violations[0].find("C velocity"), std::string::npos) << l.violations[0];
  EXPECT_NE(l.violations[1].find("C travel"), std::string::npos) << l.violations[1];
}

// Samples are processed in blocks (AxisLoadAccumulator::k_block): a peak reached again and
// again must still name its first sample, also across blocks, and a non-finite sample in a
// block must be skipped as alone (the next difference spans it). Integer positions at a 1 s
// cycle make every difference exact.
TEST(AxisLoads, BlocksKeepTheFirstSampleOfAPeakAndSkipANonFiniteSample) {
  const kinematics::Machine m = unlimited();
  AxisLoadAccumulator acc(m, 1.0);
  const int n = static_cast<int>(3 * AxisLoadAccumulator::k_block) + 17;
  const int bad = static_cast<int>(AxisLoadAccumulator::k_block) + 40;
  for (int k = 0; k < n; ++k) {
    Axes5 a;
    a[0] = k;  // v = 1 at every sample
    a[1] = k == bad ? std::numeric_limits<double>::quiet_NaN() : 0.0;
    a[2] = k < 2 * static_cast<int>(AxisLoadAccumulator::k_block) ? -k : 0.0;  // one jump
    a[3] = k < 600 ? 0.0 : k < 700 ? 5.0 * (k - 600) : 500.0;                  // v = 5 at 601..699
    acc.add(k, a, 1000 + k);
  }
  const AxisLoads l = acc.finish();
  EXPECT_EQ(l.nonfinite_samples, 1u);
  // X: v = 1 from the second sample on, a = 1 once (there), then 0; the skipped sample
  // makes one difference of 2 (bad + 1 follows bad - 1).
  EXPECT_EQ(l.axis[0].velocity.value, 2.0);
  EXPECT_EQ(l.axis[0].velocity.t_s, bad + 1);
  EXPECT_EQ(l.axis[0].velocity.line, 1000 + bad + 1);
  EXPECT_EQ(l.axis[0].max_pos, n - 1);
  EXPECT_EQ(l.axis[0].max_pos_line, 1000 + n - 1);
  // Z: v = -1 from the second sample, then +511 at the jump back to 0.
  const int jump = 2 * static_cast<int>(AxisLoadAccumulator::k_block);
  EXPECT_EQ(l.axis[2].velocity.value, jump - 1);
  EXPECT_EQ(l.axis[2].velocity.t_s, jump);
  EXPECT_EQ(l.axis[2].min_pos, -(jump - 1));
  EXPECT_EQ(l.axis[2].min_pos_line, 1000 + jump - 1);
  EXPECT_EQ(l.axis[0].accel.value, 1.0);  // +1 at bad + 1, -1 at bad + 2
  EXPECT_EQ(l.axis[0].accel.t_s, bad + 1);
  EXPECT_EQ(l.axis[0].jerk.value, 2.0);  // 1, -2, 1 from bad + 1 on
  EXPECT_EQ(l.axis[0].jerk.t_s, bad + 2);
  // R1, within one block with every value finite: the first of 99 equal peaks (v = 5 from
  // 601 on; a = +5 at 601, -5 at 700).
  EXPECT_EQ(l.axis[3].velocity.value, 5.0);
  EXPECT_EQ(l.axis[3].velocity.t_s, 601.0);
  EXPECT_EQ(l.axis[3].velocity.line, 1601);
  EXPECT_EQ(l.axis[3].accel.value, 5.0);
  EXPECT_EQ(l.axis[3].accel.t_s, 601.0);
  EXPECT_EQ(l.axis[3].max_pos, 500.0);
  EXPECT_EQ(l.axis[3].max_pos_line, 1700);
  // Y never moves: the magnitude 0 is never a peak, so its sample stays at the default.
  EXPECT_EQ(l.axis[1].velocity.value, 0.0);
  EXPECT_EQ(l.axis[1].velocity.t_s, 0.0);
}

/// Peaks, travel and their samples straight from the definitions (backward differences,
/// the first sample of the largest magnitude, the first of the extreme position), for
/// samples k = 0 .. n - 1 at t = k * dt on line 1000 + k.
struct Brute {
  Peak v, a, j;
  double min_pos = 0.0, max_pos = 0.0;
  int min_line = 0, max_line = 0;
};
Brute brute_force(const std::vector<double>& q, double dt) {
  const double inv = 1.0 / dt;
  const std::size_t n = q.size();
  std::vector<double> v(n, 0.0), a(n, 0.0), j(n, 0.0);
  Brute b;
  b.min_pos = b.max_pos = q[0];
  b.min_line = b.max_line = 1000;
  for (std::size_t k = 1; k < n; ++k) {
    const int line = 1000 + static_cast<int>(k);
    const double t = static_cast<double>(k) * dt;
    if (q[k] < b.min_pos) b.min_pos = q[k], b.min_line = line;
    if (q[k] > b.max_pos) b.max_pos = q[k], b.max_line = line;
    v[k] = (q[k] - q[k - 1]) * inv;
    if (std::abs(v[k]) > b.v.value) b.v = {std::abs(v[k]), t, line};
    if (k >= 2) {
      a[k] = (v[k] - v[k - 1]) * inv;
      if (std::abs(a[k]) > b.a.value) b.a = {std::abs(a[k]), t, line};
    }
    if (k >= 3) {
      j[k] = (a[k] - a[k - 1]) * inv;
      if (std::abs(j[k]) > b.j.value) b.j = {std::abs(j[k]), t, line};
    }
  }
  return b;
}

// The block path (whole blocks of finite values within the limits, the extremes found a
// block at a time) against the definitions, bit for bit: random walks on every axis, one
// of steps in eighths that grow block by block (every block sets new peaks, among ties:
// the first sample of equal peaks), one of arbitrary doubles; axis Z stops for over two
// blocks (the held-axis path); lengths that leave a partial block of 77 samples and of 2.
TEST(AxisLoads, BlocksOfRandomMotionGiveThePeaksOfTheDefinitions) {
  const kinematics::Machine m = unlimited();
  constexpr std::size_t kb = AxisLoadAccumulator::k_block;
  std::mt19937_64 rng(20261225);
  for (const std::size_t n : {5 * kb + 77, 4 * kb + 2}) {
    for (const bool eighths : {true, false}) {
      const double dt = eighths ? 1.0 : k_dt;
      std::array<std::vector<double>, 5> q;
      for (std::size_t i = 0; i < 5; ++i) {
        std::uniform_int_distribution<int> step(-2, 2);
        std::uniform_real_distribution<double> real(-1e-4, 1e-4);
        q[i].resize(n);
        q[i][0] = eighths ? 0.5 * static_cast<double>(i) : real(rng);
        for (std::size_t k = 1; k < n; ++k) {
          const bool stopped = i == 2 && k >= kb + 100 && k < 3 * kb + 30;
          const double grow = static_cast<double>(1 + k / kb);  // exact: eighths times it
          const double d = eighths ? 0.125 * step(rng) * grow : real(rng) * grow;
          q[i][k] = q[i][k - 1] + (stopped ? 0.0 : d);
        }
      }
      AxisLoadAccumulator acc(m, dt);
      for (std::size_t k = 0; k < n; ++k) {
        Axes5 a;
        for (std::size_t i = 0; i < 5; ++i) a[i] = q[i][k];
        acc.add(static_cast<double>(k) * dt, a, 1000 + static_cast<int>(k));
      }
      const AxisLoads l = acc.finish();
      for (std::size_t i = 0; i < 5; ++i) {
        SCOPED_TRACE(::testing::Message()
                     << "axis " << i << ", " << n << " samples" << (eighths ? ", eighths" : ""));
        const Brute b = brute_force(q[i], dt);
        const AxisLoad& L = l.axis[i];
        EXPECT_EQ(L.min_pos, b.min_pos);
        EXPECT_EQ(L.min_pos_line, b.min_line);
        EXPECT_EQ(L.max_pos, b.max_pos);
        EXPECT_EQ(L.max_pos_line, b.max_line);
        for (const auto& [got, want] :
             {std::pair{L.velocity, b.v}, std::pair{L.accel, b.a}, std::pair{L.jerk, b.j}}) {
          EXPECT_EQ(got.value, want.value);
          EXPECT_EQ(got.t_s, want.t_s);
          EXPECT_EQ(got.line, want.line);
        }
        // Peaks set after the first block (the block path's own), as the walks intend.
        if (eighths) EXPECT_GT(b.v.t_s, static_cast<double>(kb));
      }
    }
  }
}

Result<Path> line(double feed_mm_s, double length_mm) {
  std::vector<PathPoint> pts(2);
  pts[1].tip = Vec3(length_mm, 0.0, 0.0);
  pts[1].feed_mm_s = feed_mm_s;
  return make_path(pts);
}

TEST(AxisLoads, FirChainOnALineGivesFThenFOverT1ThenFOverT1T2) {
  // A velocity step F through moving averages T1 = 0.1 s, T2 = 0.064 s: velocity F,
  // trapezoidal acceleration of height F/T1, jerk F/(T1·T2) (§4.1, Fig. 7).
  const kinematics::Machine m = unlimited();
  const double F = 100.0;  // mm/s
  auto p = line(F, 50.0);
  ASSERT_TRUE(p);
  for (smoothing::Scheme sch : {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs}) {
    SimConfig sim;
    sim.scheme = sch;
    auto l = simulate_loads(*p, m, sim);
    ASSERT_TRUE(l) << l.error().message;
    EXPECT_NEAR(l->axis[0].velocity.value, F, 1e-6);
    EXPECT_NEAR(l->axis[0].accel.value, F / 0.1, 1e-3);
    EXPECT_NEAR(l->axis[0].jerk.value, F / (0.1 * 0.064), 0.5);
    EXPECT_LT(l->axis[1].velocity.value, 1e-9);
  }
}

TEST(AxisLoads, FeedSearchHalvesTheFeedWhenAccelerationIsTwiceTheLimit) {
  // On a line the acceleration is k·F/T1 (filter part only): a limit of F/(2 T1) needs
  // k = 1/2; the motion then takes twice as long.
  kinematics::Machine m = unlimited();
  const double F = 100.0, L = 50.0;
  m.linear[0].max_accel_mm_s2 = 0.5 * F / 0.1;
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Wcs;
  auto p = line(F, L);
  ASSERT_TRUE(p);
  SimStats st;
  auto l = simulate_loads(*p, m, sim, &st);
  ASSERT_TRUE(l);
  ASSERT_TRUE(l->axis[0].accel_exceeded);
  auto fl =
      feed_within_limits([&](double k) { return line(F * k, L); }, m, sim, *l, st.motion_time_s);
  ASSERT_TRUE(fl) << fl.error().message;
  ASSERT_TRUE(fl->scale);
  EXPECT_NEAR(*fl->scale, 0.5, 0.5 * 0.006);
  EXPECT_LE(*fl->scale, 0.5 * (1 + 1e-9));
  EXPECT_NEAR(*fl->extra_time_s, L / (F * *fl->scale) - L / F, 1e-6);
  EXPECT_FALSE(fl->within_at_programmed);
}

TEST(AxisLoads, FeedSearchKeepsTheProgrammedFeedWhenWithinLimits) {
  kinematics::Machine m = unlimited();
  m.linear[0].max_velocity_mm_s = 1000.0;
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Wcs;
  auto p = line(100.0, 20.0);
  SimStats st;
  auto l = simulate_loads(*p, m, sim, &st);
  auto fl = feed_within_limits([&](double k) { return line(100.0 * k, 20.0); }, m, sim, *l,
                               st.motion_time_s);
  ASSERT_TRUE(fl);
  EXPECT_TRUE(fl->within_at_programmed);
  EXPECT_EQ(*fl->scale, 1.0);
  EXPECT_EQ(*fl->extra_time_s, 0.0);
  EXPECT_EQ(fl->simulations, 0);
}

}  // namespace
}  // namespace rotsync::analysis
