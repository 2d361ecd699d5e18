// Identification round trip: simulate the reversal test with known smoothing, add measurement
// noise to the contour error, measure the plateaus and the step, identify, and recover the
// settings within the reported uncertainty (k = 2). Also the exact step inversions against
// the closed form.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "rotsync/analysis/identify.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/machine.hpp"

namespace rotsync::analysis {
namespace {

/// Simulated measurement: plateaus as means of noisy samples in the steady windows; the
/// uncertainties from the samples' scatter.
ReversalObservation measure(double feed_mm_min, const smoothing::FilterConfig& f, double noise_mm,
                            std::mt19937& rng) {
  testpiece::ReversalConfig t;
  t.feed_mm_min = feed_mm_min;
  SimConfig sim;
  sim.filter = f;
  const auto resolved = resolve_feed(sim, mm_per_min_to_mm_per_s(feed_mm_min)).value_or_throw();
  const ReversalWindows w = reversal_windows(t, longest_chain(resolved));
  std::normal_distribution<double> nd(0.0, noise_mm);
  std::vector<double> b, a;
  auto r = run_reversal(t, kinematics::paper_machine(), sim, [&](const Sample& s) {
    const double e = s.error_mm + nd(rng);
    if (s.t_s >= w.before_lo_s && s.t_s <= w.before_hi_s) b.push_back(e);
    if (s.t_s >= w.after_lo_s && s.t_s <= w.after_hi_s) a.push_back(e);
  });
  EXPECT_TRUE(r);
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / static_cast<double>(v.size());
  };
  auto var = [&](const std::vector<double>& v) {
    const double m = mean(v);
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return s / static_cast<double>(v.size() - 1);
  };
  ReversalObservation o;
  o.feed_mm_s = mm_per_min_to_mm_per_s(feed_mm_min);
  o.omega_rad_s = testpiece::reversal_omega(t);
  o.offset_mm = t.offset_mm;
  o.plateau_before_mm = mean(b);
  o.plateau_after_mm = mean(a);
  o.step_mm = *o.plateau_after_mm - *o.plateau_before_mm;
  o.step_u_mm = std::sqrt(var(b) / b.size() + var(a) / a.size());
  o.plateau_u_mm = std::sqrt(std::max(var(b) / b.size(), var(a) / a.size()));
  return o;
}

TEST(Identify, StepInversionsReproduceTheClosedFormStep) {
  const double F = 153.0, w = 1.309, T = 0.1;
  const auto p = predict_reversal_continuous(F, w, 121.286, {T});
  EXPECT_NEAR(step_box(F, w, T), std::abs(p.step_mm), 1e-12);
  // Gaussian: φ = exp(−σ²ω²/2), φ' = −σ²ω φ.
  const double v = 1e-3;
  EXPECT_NEAR(step_gauss(F, w, v), 2 * F * v * w * std::exp(-0.5 * v * w * w), 1e-15);
}

TEST(Identify, RecoversConstantAccelerationAndFixedPartFromThreeNoisyFeeds) {
  std::mt19937 rng(42);
  const double A = 1020.0;  // T = F/A = 0.05, 0.10, 0.15 s at 3060, 6120, 9180 mm/min
  smoothing::FilterConfig f;
  f.stages = {{smoothing::StageKind::ConstAccel, 0.0, A}, {smoothing::StageKind::MovingAverage, 0.02}};
  std::vector<ReversalObservation> obs;
  for (double F : {3060.0, 6120.0, 9180.0}) obs.push_back(measure(F, f, 0.002, rng));
  auto id = identify(obs);
  ASSERT_TRUE(id);
  ASSERT_TRUE(id->scaling);
  const FeedScaling& s = *id->scaling;
  EXPECT_TRUE(s.scales_with_feed) << s.verdict;
  ASSERT_TRUE(s.accel_mm_s2);
  EXPECT_NEAR(s.accel_mm_s2->value, A, 2 * s.accel_mm_s2->u);
  EXPECT_LT(s.accel_mm_s2->u, 0.05 * A);
  // Discrete moving averages: σ² = (n² − 1)Δt²/12; the −Δt²/12 of the const-acc stage goes to σ0².
  const double s0 = (20.0 * 20 - 1) * 1e-6 / 12 - 1e-6 / 12;
  EXPECT_NEAR(s.sigma0_s2.value, s0, 2 * s.sigma0_s2.u);
}

TEST(Identify, FixedTimeConstantsShowNoFeedScalingAndTheirVariance) {
  std::mt19937 rng(7);
  const auto f = smoothing::paper_filter();
  const double truth = smoothing::chain_moments(f).variance_s2;
  std::vector<ReversalObservation> obs;
  for (double F : {3060.0, 7120.0, 9180.0}) obs.push_back(measure(F, f, 0.002, rng));
  auto id = identify(obs);
  ASSERT_TRUE(id);
  for (const ObservationFit& fit : id->fits) {
    EXPECT_NEAR(fit.variance_s2.value, truth, 2 * fit.variance_s2.u);
    ASSERT_TRUE(fit.variance_plateau_s2);
    EXPECT_NEAR(fit.variance_plateau_s2->value, truth, 2 * fit.variance_plateau_s2->u + 0.02 * truth);
  }
  ASSERT_TRUE(id->scaling);
  EXPECT_FALSE(id->scaling->scales_with_feed) << id->scaling->verdict;
  EXPECT_NEAR(id->scaling->sigma0_s2.value, truth, 2 * id->scaling->sigma0_s2.u);
}

TEST(Identify, RejectsStepsNoKernelCanGive) {
  ReversalObservation o;
  o.feed_mm_s = 153.0;
  o.omega_rad_s = 1.309;
  o.offset_mm = 121.286;
  o.step_mm = 1e3;
  EXPECT_FALSE(identify({o}));
  o.step_mm = 0.0;
  EXPECT_FALSE(identify({o}));
}

TEST(Identify, StepAndPlateausAreCrossChecked) {
  // Consistent: the plateaus and step of a simulated FIR run (they equal the closed form).
  std::mt19937 rng(3);
  const ReversalObservation ok = measure(9180, smoothing::moving_average_chain({0.1, 0.064}, 0.001), 1e-4, rng);
  auto a = identify({ok});
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(a->fits[0].consistency_z);
  EXPECT_LT(*a->fits[0].consistency_z, 3.0);
  EXPECT_TRUE(a->fits[0].warning.empty());
  // Inconsistent (the example: step 0.16 mm, plateaus 0 and -0.5 mm at the paper's
  // F9180, X0 121.286 mm): sigma^2 from the step 2|step|/(4 F w) = 399.6 ms^2 small-w, from
  // the plateaus -2 mean/(X0 w^2) = 2406 ms^2.
  ReversalObservation bad;
  bad.feed_mm_s = 9180.0 / 60.0;
  bad.omega_rad_s = deg_to_rad(4500.0 / 60.0);
  bad.offset_mm = 121.286;
  bad.step_mm = 0.16;
  bad.plateau_before_mm = 0.0;
  bad.plateau_after_mm = -0.5;
  auto b = identify({bad});
  ASSERT_TRUE(b) << b.error().message;
  const double w = bad.omega_rad_s;
  const double v2 = 2 * 0.25 / (121.286 * w * w);  // small-w, then the mid-bracket mu4 term
  EXPECT_NEAR(b->fits[0].variance_plateau_s2->value, v2 * (1 + 2.4 * v2 * w * w / 12), 1e-12);
  EXPECT_GT(*b->fits[0].consistency_z, 3.0);
  EXPECT_NE(b->fits[0].warning.find("differ by"), std::string::npos) << b->fits[0].warning;
}

}  // namespace
}  // namespace rotsync::analysis
