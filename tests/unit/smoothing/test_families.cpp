// Acc/dec families: kernel moments against closed forms, step and ramp responses against
// the analytic responses of the continuous filters, streaming chain against its kernel.
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "rotsync/smoothing/filter.hpp"

namespace rotsync::smoothing {
namespace {

FilterConfig one(StageKind k, double t, double dt = 0.001, double acc = 0.0) {
  FilterConfig c;
  c.cycle_s = dt;
  c.stages = {Stage{k, t, acc}};
  return c;
}

std::vector<double> run(const FilterConfig& c, const std::vector<double>& x, double x0 = 0.0) {
  FilterChain<1> f(c);
  f.reset({x0});
  std::vector<double> y;
  for (double v : x) y.push_back(f.step({v})[0]);
  return y;
}

TEST(Families, ExponentialKernelHasMeanTAndVarianceTSquaredPlusCycleSquaredOverSix) {
  for (double T : {0.005, 0.03, 0.1}) {
    const FilterConfig c = one(StageKind::Exponential, T);
    const auto h = kernel(c);
    double sum = 0.0;
    for (double w : h) sum += w;
    EXPECT_NEAR(sum, 1.0, 2e-9);
    const KernelMoments m = moments(h, c.cycle_s);
    // Continuous first-order lag convolved with the linear-interpolation (hat) kernel.
    EXPECT_NEAR(m.mean_delay_s, T, 1e-7 * T);
    // The kernel is truncated where 1e-9 of its weight remains (beyond ~21 T): that tail
    // carries ~1e-9·(21T)² ≈ 5e-7·T² of variance.
    EXPECT_NEAR(m.variance_s2, T * T + 1e-6 / 6.0, 2e-5 * T * T);
    EXPECT_NEAR(stage_moments(c.stages[0], c.cycle_s).variance_s2, m.variance_s2, 2e-5 * T * T);
  }
}

TEST(Families, BellKernelMomentsMatchTheDiscreteAndContinuousHannForms) {
  for (double T : {0.02, 0.08, 0.2}) {
    const FilterConfig c = one(StageKind::Bell, T);
    const auto h = kernel(c);
    const double n = std::round(T / c.cycle_s);
    const KernelMoments m = moments(h, c.cycle_s);
    EXPECT_NEAR(m.mean_delay_s, (n - 1) * c.cycle_s / 2, 1e-12);
    // Continuous Hann window on [0, T]: variance T²(1/12 − 1/(2π²)); the discrete kernel
    // of n taps differs by O(Δt⁴/T²).
    const double pi = std::numbers::pi;
    EXPECT_NEAR(m.variance_s2, T * T * (1.0 / 12 - 1.0 / (2 * pi * pi)), 1e-3 * T * T);
    EXPECT_NEAR(stage_moments(c.stages[0], c.cycle_s).variance_s2, m.variance_s2, 1e-14);
    // Symmetric about its mean.
    for (std::size_t k = 0; k < h.size(); ++k) EXPECT_NEAR(h[k], h[h.size() - 1 - k], 1e-15);
  }
}

TEST(Families, ChainMomentsAddOverMixedStages) {
  FilterConfig c;
  c.stages = {{StageKind::MovingAverage, 0.05}, {StageKind::Bell, 0.03},
              {StageKind::Exponential, 0.01}};
  const KernelMoments m = moments(kernel(c), c.cycle_s);
  const KernelMoments s = chain_moments(c);
  EXPECT_NEAR(m.mean_delay_s, s.mean_delay_s, 1e-9);
  EXPECT_NEAR(m.variance_s2, s.variance_s2, 1e-9);
}

TEST(Families, ExponentialStepMatchesTheContinuousLagOfARampedStep) {
  // Input 0 before t = −Δt, rising linearly to 1 at t = 0 (the first-order-hold reading of
  // a step sample), then 1: y(0) = 1 − (T/Δt)(1 − e^{−Δt/T}), y(t) = 1 − (1 − y(0)) e^{−t/T}.
  const double T = 0.02, dt = 0.001;
  const auto y = run(one(StageKind::Exponential, T, dt), std::vector<double>(200, 1.0));
  const double y0 = 1.0 - (T / dt) * (1.0 - std::exp(-dt / T));
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * dt;
    EXPECT_NEAR(y[k], 1.0 - (1.0 - y0) * std::exp(-t / T), 1e-12) << k;
  }
}

TEST(Families, ExponentialRampLagsByTAfterTheTransient) {
  const double T = 0.03, dt = 0.001, v = 50.0;
  std::vector<double> x;
  for (int k = 0; k < 400; ++k) x.push_back(v * k * dt);
  const auto y = run(one(StageKind::Exponential, T, dt), x);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = static_cast<double>(k) * dt;
    EXPECT_NEAR(y[k], v * (t - T * (1.0 - std::exp(-t / T))), 1e-10) << k;
  }
}

TEST(Families, BellStepIsTheRaisedCosineIntegral) {
  // Σ_{k<=m} h_k = ((m+1) − sin(2π(m+1)/n) / (2 sin(π/n))) / n.
  const int n = 50;
  const auto y = run(one(StageKind::Bell, n * 0.001), std::vector<double>(80, 1.0));
  const double pi = std::numbers::pi;
  for (int m = 0; m < 80; ++m) {
    const double ref =
        m + 1 >= n ? 1.0 : ((m + 1) - std::sin(2 * pi * (m + 1) / n) / (2 * std::sin(pi / n))) / n;
    EXPECT_NEAR(y[static_cast<std::size_t>(m)], ref, 1e-12) << m;
  }
}

TEST(Families, BellAndFirRampsAreDelayedByTheirMeanAfterTheSpan) {
  const double v = 100.0, dt = 0.001;
  for (StageKind k : {StageKind::Bell, StageKind::MovingAverage}) {
    const FilterConfig c = one(k, 0.04, dt);
    std::vector<double> x;
    for (int i = 0; i < 200; ++i) x.push_back(v * i * dt);
    const auto y = run(c, x);
    for (std::size_t i = 40; i < y.size(); ++i) {
      EXPECT_NEAR(y[i], v * (static_cast<double>(i) * dt - 39 * dt / 2), 1e-9);
    }
  }
}

TEST(Families, StreamingChainEqualsConvolutionWithItsKernel) {
  FilterConfig c;
  c.stages = {{StageKind::Bell, 0.017}, {StageKind::Exponential, 0.004},
              {StageKind::MovingAverage, 0.009}};
  const auto h = kernel(c);
  std::mt19937 rng(5);
  std::normal_distribution<double> nd;
  std::vector<double> x(600);
  for (double& v : x) v = nd(rng);
  const auto y = run(c, x);
  for (std::size_t k = 0; k < x.size(); ++k) {
    double ref = 0.0;
    for (std::size_t j = 0; j <= k && j < h.size(); ++j) ref += h[j] * x[k - j];
    EXPECT_NEAR(y[k], ref, 1e-9) << k;
  }
}

TEST(Families, ConstAccelTimeConstantIsFeedOverAcceleration) {
  FilterConfig c;
  c.stages = {{StageKind::ConstAccel, 0.0, 2000.0}, {StageKind::MovingAverage, 0.02}};
  ASSERT_TRUE(validate(c));
  EXPECT_TRUE(depends_on_feed(c));
  auto r = resolve_feed(c, 153.0);  // 9180 mm/min
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->stages[0].time_constant_s, 153.0 / 2000.0, 1e-15);
  EXPECT_EQ(taps(*r)[0], 77);  // round(76.5) to whole cycles
  auto slow = resolve_feed(c, 51.0);
  ASSERT_TRUE(slow);
  EXPECT_NEAR(slow->stages[0].time_constant_s, 51.0 / 2000.0, 1e-15);
  // A feed so low that F/A is below the cycle is refused, naming the numbers.
  auto bad = resolve_feed(c, 1.0);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("F/A"), std::string::npos);
}

TEST(Families, ValidateRejectsBadAccelerationAndExponentialTimeConstants) {
  FilterConfig c;
  c.stages = {{StageKind::ConstAccel, 0.0, -1.0}};
  EXPECT_FALSE(validate(c));
  c.stages = {{StageKind::Exponential, 0.0}};
  EXPECT_FALSE(validate(c));
  c.stages = {{StageKind::Bell, 20.0}};
  EXPECT_FALSE(validate(c));
}

TEST(Families, OnlyExponentialStagesBreakSymmetry) {
  FilterConfig c;
  c.stages = {{StageKind::Bell, 0.02}, {StageKind::MovingAverage, 0.02}};
  EXPECT_TRUE(is_symmetric(c));
  c.stages.push_back({StageKind::Exponential, 0.01});
  EXPECT_FALSE(is_symmetric(c));
}

}  // namespace
}  // namespace rotsync::smoothing
