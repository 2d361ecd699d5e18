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

// ---- The lag term from the plateau tilts -------------------------------------------------

namespace rotsync::analysis {
namespace {

/// Noise-free contour error in the two steady windows of one simulated reversal test.
struct Plateaus {
  double F = 0.0, omega = 0.0, x0 = 0.0, t_rev = 0.0;
  std::vector<double> tb, eb, ta, ea;  // time, error
};

Plateaus simulate_plateaus(double feed_mm_min, const smoothing::FilterConfig& f) {
  testpiece::ReversalConfig t;
  t.feed_mm_min = feed_mm_min;
  SimConfig sim;
  sim.filter = f;
  const ReversalWindows w = reversal_windows(t, f);
  Plateaus p;
  p.F = mm_per_min_to_mm_per_s(feed_mm_min);
  p.omega = testpiece::reversal_omega(t);
  p.x0 = t.offset_mm;
  p.t_rev = w.before_hi_s;
  auto r = run_reversal(t, kinematics::paper_machine(), sim, [&](const Sample& s) {
    if (s.t_s >= w.before_lo_s && s.t_s <= w.before_hi_s) p.tb.push_back(s.t_s), p.eb.push_back(s.error_mm);
    if (s.t_s >= w.after_lo_s && s.t_s <= w.after_hi_s) p.ta.push_back(s.t_s), p.ea.push_back(s.error_mm);
  });
  EXPECT_TRUE(r);
  EXPECT_GT(p.tb.size(), 50u);
  EXPECT_GT(p.ta.size(), 50u);
  return p;
}

/// Least-squares line e = m + b (y − ȳ) with y = F t: slope b (mm/mm), mean m, the value
/// `at` the reversal (y_r = F t_rev) and, for a known per-sample noise sigma, the standard
/// errors of b, sigma / √Σ(y − ȳ)², and of the value at y_r, sigma √(1/n + (y_r − ȳ)²/Σ(y − ȳ)²).
struct Line {
  double mean, slope, slope_u, at, at_u;
};
Line fit_line(const std::vector<double>& t, const std::vector<double>& e, double F, double sigma,
              double t_rev = 0.0) {
  double ty = 0, te = 0;
  for (std::size_t i = 0; i < t.size(); ++i) ty += F * t[i], te += e[i];
  ty /= static_cast<double>(t.size());
  te /= static_cast<double>(t.size());
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    sxx += (F * t[i] - ty) * (F * t[i] - ty);
    sxy += (F * t[i] - ty) * (e[i] - te);
  }
  const double n = static_cast<double>(t.size()), d = F * t_rev - ty;
  return {te, sxy / sxx, sigma / std::sqrt(sxx), te + sxy / sxx * d, sigma * std::sqrt(1.0 / n + d * d / sxx)};
}

/// One measured observation: the plateaus with Gaussian noise `sigma` per sample and a
/// set-up tilt `setup` (mm/mm) common to both windows. Plateaus and step are the fitted lines'
/// values at the reversal, where the tilts' contributions cancel.
ReversalObservation noisy(const Plateaus& p, double sigma, double setup, std::mt19937& rng) {
  std::normal_distribution<double> nd(0.0, sigma);
  auto with_noise = [&](const std::vector<double>& t, const std::vector<double>& e) {
    std::vector<double> out(e.size());
    for (std::size_t i = 0; i < e.size(); ++i) out[i] = e[i] + setup * p.F * t[i] + nd(rng);
    return out;
  };
  const Line b = fit_line(p.tb, with_noise(p.tb, p.eb), p.F, sigma, p.t_rev);
  const Line a = fit_line(p.ta, with_noise(p.ta, p.ea), p.F, sigma, p.t_rev);
  ReversalObservation o;
  o.feed_mm_s = p.F;
  o.omega_rad_s = p.omega;
  o.offset_mm = p.x0;
  o.plateau_before_mm = b.at;
  o.plateau_after_mm = a.at;
  o.step_mm = a.at - b.at;
  o.step_u_mm = std::hypot(b.at_u, a.at_u);
  o.plateau_u_mm = std::max(b.at_u, a.at_u);
  o.tilt_before = b.slope;
  o.tilt_after = a.slope;
  o.tilt_u = std::max(b.slope_u, a.slope_u);
  return o;
}

smoothing::FilterConfig lag_plus_fir(double tau, double t_fir) {
  smoothing::FilterConfig f;
  f.cycle_s = 0.001;
  f.stages = {{smoothing::StageKind::Exponential, tau}, {smoothing::StageKind::MovingAverage, t_fir}};
  return f;
}

TEST(IdentifyLag, TiltOfALagEqualsTheQuadratureOfItsKernel) {
  // −s̄ = −∫ h(s) sin(ω(s − τ)) ds for h(s) = e^{−s/τ}/τ, by Simpson's rule on [0, 50τ].
  for (const auto [w, tau] : {std::pair{1.309, 0.02}, std::pair{0.4363, 0.05}, std::pair{5.0, 0.1}}) {
    const int n = 200000;
    const double ds = 50.0 * tau / n;
    double sbar = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double s = i * ds;
      const double c = i == 0 || i == n ? 1.0 : i % 2 == 1 ? 4.0 : 2.0;
      sbar += c * std::exp(-s / tau) / tau * std::sin(w * (s - tau)) * ds / 3.0;
    }
    EXPECT_NEAR(lag_tilt(w, tau), -sbar, 1e-9 * std::abs(sbar) + 1e-15) << w << " " << tau;
  }
  // The number: 5.98e-6 mm/mm at F9180 (C at 4500 deg/min) for exp:0.02.
  EXPECT_NEAR(lag_tilt(deg_to_rad(4500.0) / 60.0, 0.02), 5.98e-6, 0.005e-6);
}

TEST(IdentifyLag, SimulatedTiltsAreThoseOfTheLagWithOppositeSigns) {
  // The simulator's discrete exponential (first-order hold) against the continuous form.
  const Plateaus p = simulate_plateaus(9180, lag_plus_fir(0.02, 0.05));
  const Line b = fit_line(p.tb, p.eb, p.F, 0.0), a = fit_line(p.ta, p.ea, p.F, 0.0);
  const double expect = lag_tilt(p.omega, 0.02, 0.05 * 0.05 / 12.0);
  EXPECT_NEAR(b.slope, expect, 0.01 * expect);   // the paper's C: positive first plateau
  EXPECT_NEAR(a.slope, -expect, 0.01 * expect);
  // The summary's own line fit agrees with this one.
  testpiece::ReversalConfig t;
  SimConfig sim;
  sim.filter = lag_plus_fir(0.02, 0.05);
  auto s = run_reversal(t, kinematics::paper_machine(), sim);
  ASSERT_TRUE(s && s->plateau_before_tilt && s->plateau_after_tilt);
  EXPECT_NEAR(*s->plateau_before_tilt, b.slope, 1e-12);
  EXPECT_NEAR(*s->plateau_after_tilt, a.slope, 1e-12);
  // A moving-average chain is symmetric: no tilt (to rounding).
  auto f = run_reversal(t, kinematics::paper_machine(), SimConfig{});
  ASSERT_TRUE(f && f->plateau_before_tilt);
  EXPECT_LT(std::abs(*f->plateau_before_tilt), 1e-12);
  EXPECT_LT(std::abs(*f->plateau_after_tilt), 1e-12);
}

TEST(IdentifyLag, RecoversTheLagAndChoosesItOnlyWhereTheDataHasIt) {
  // Three feeds, 0.05 um noise per sample (a sub-micrometre sensor: the 20 ms lag tilts the
  // F9180 plateau by only 0.13 um over its 21 mm), a set-up tilt of 1e-4 mm/mm on top.
  const double tau = 0.02, sigma = 5e-5, setup = 1e-4;
  std::vector<Plateaus> lag, sym;
  for (double F : {3060.0, 7120.0, 9180.0}) {
    lag.push_back(simulate_plateaus(F, lag_plus_fir(tau, 0.05)));
    sym.push_back(simulate_plateaus(F, smoothing::moving_average_chain({0.05, 0.02}, 0.001)));
  }
  int chose_lag_with = 0, chose_lag_without = 0, tau_within_2u = 0, upper_ok = 0;
  const int seeds = 10;
  for (int seed = 1; seed <= seeds; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::vector<ReversalObservation> ol, os;
    for (const auto& p : lag) ol.push_back(noisy(p, sigma, setup, rng));
    for (const auto& p : sym) os.push_back(noisy(p, sigma, setup, rng));
    auto il = identify(ol), is = identify(os);
    ASSERT_TRUE(il && is);
    ASSERT_TRUE(il->lag && is->lag);
    if (il->lag->lag_supported) {
      ++chose_lag_with;
      EXPECT_EQ(il->lag->model, "symmetric+lag");
      ASSERT_TRUE(il->lag->tau_s);
      if (std::abs(il->lag->tau_s->value - tau) <= 2.0 * il->lag->tau_s->u) ++tau_within_2u;
      EXPECT_LT(il->lag->tau_s->u, 0.1 * tau);
      // The symmetric part: the moving average (T²/12, discrete) and the hold's Δt²/6.
      const double vs = (50.0 * 50 - 1) / 12 * 1e-6 + 1e-6 / 6;
      for (const auto& f : il->fits) {
        ASSERT_TRUE(f.variance_symmetric_s2);
        EXPECT_NEAR(f.variance_symmetric_s2->value, vs, 3.0 * f.variance_symmetric_s2->u + 0.03 * vs);
        // The set-up tilt is the common part, not the lag.
        EXPECT_NEAR(f.tilt_common->value, setup, 4.0 * f.tilt_common->u);
      }
    }
    if (is->lag->lag_supported) ++chose_lag_without;
    EXPECT_NE(is->lag->model, "neither");
    if (is->lag->model == "symmetric" && is->lag->tau_upper95_s < tau) ++upper_ok;
  }
  EXPECT_EQ(chose_lag_with, seeds);
  EXPECT_GE(tau_within_2u, seeds - 2);  // 2u: ~95 % each
  EXPECT_LE(chose_lag_without, 1);     // z >= 3 by chance: 0.3 % each
  EXPECT_GE(upper_ok, seeds - 1);
}

TEST(IdentifyLag, NoisyTiltsKeepTheSymmetricModelAndBoundTheLag) {
  // At 2 um per sample the same lag is far below the noise: not claimed, only bounded.
  const Plateaus p = simulate_plateaus(9180, lag_plus_fir(0.02, 0.05));
  std::mt19937 rng(11);
  auto id = identify({noisy(p, 2e-3, 0.0, rng)});
  ASSERT_TRUE(id && id->lag);
  EXPECT_FALSE(id->lag->lag_supported);
  EXPECT_EQ(id->lag->model, "symmetric");
  EXPECT_GT(id->lag->tau_upper95_s, 0.02);  // cannot exclude the true lag
  EXPECT_NE(id->lag->verdict.find("symmetric model suffices"), std::string::npos) << id->lag->verdict;
}

TEST(IdentifyLag, TiltsOfTheWrongSignAreNeitherModel) {
  const Plateaus p = simulate_plateaus(9180, lag_plus_fir(0.02, 0.05));
  std::mt19937 rng(5);
  ReversalObservation o = noisy(p, 5e-5, 0.0, rng);
  std::swap(*o.tilt_before, *o.tilt_after);  // a lead instead of a lag
  auto id = identify({o});
  ASSERT_TRUE(id && id->lag);
  EXPECT_EQ(id->lag->model, "neither");
  EXPECT_FALSE(id->lag->lag_supported);
  o.tilt_u = 0.0;
  EXPECT_FALSE(identify({o}));  // tilts need their uncertainty
  o.tilt_u = 1e-6;
  o.tilt_after.reset();
  EXPECT_FALSE(identify({o}));  // both or neither
}

TEST(IdentifyLag, ChiSquareProbabilitiesAreTheTabulatedOnes) {
  // One test with a given lag tilt: Δχ² = z², p = P(χ²₁ >= z²); 9.61 -> 0.00194, 4 -> 0.0455.
  ReversalObservation o;
  o.feed_mm_s = 153.0;
  o.omega_rad_s = 1.309;
  o.offset_mm = 121.286;
  o.step_mm = -0.16;
  o.tilt_u = 1e-6 * std::sqrt(2.0);  // u of the half-difference: 1e-6
  for (const auto [z, p] : {std::pair{3.1, 0.0019352}, std::pair{2.0, 0.0455003}}) {
    o.tilt_before = z * 1e-6;
    o.tilt_after = -z * 1e-6;
    auto id = identify({o});
    ASSERT_TRUE(id && id->lag);
    EXPECT_NEAR(id->lag->delta_chi2, z * z, 1e-9);
    EXPECT_NEAR(id->lag->p_symmetric, p, 1e-6);
    EXPECT_NEAR(id->lag->delta_aic, z * z - 2, 1e-9);
    EXPECT_EQ(id->lag->lag_supported, z >= 3.0);
  }
}

}  // namespace
}  // namespace rotsync::analysis
