// Reversal test: simulation against the closed form, the WCS scheme, the paper's claims.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/catalog.hpp"

using namespace rotsync;
using namespace rotsync::analysis;

namespace {

constexpr double k_closed_form_tol_mm = 1e-9;  // sampled closed form vs simulation
constexpr double k_wcs_tol_mm = 1e-9;          // WCS scheme contour error

ReversalSummary run(const testpiece::ReversalConfig& t, smoothing::Scheme s,
                    const smoothing::FilterConfig& f = smoothing::paper_filter()) {
  SimConfig sim;
  sim.scheme = s;
  sim.filter = f;
  auto r = run_reversal(t, kinematics::paper_machine(), sim);
  EXPECT_TRUE(r) << r.error().message;
  return *r;
}

}  // namespace

TEST(ReversalClosedForm, MatchesSimulationOverARangeOfParameters) {
  struct Case {
    double feed, x0, peak, length;
    std::vector<double> fir;
    char axis;
  };
  const std::vector<Case> cases = {
      {3060, 121.286, 45, 183.6, {0.1, 0.064}, 'C'},
      {9180, 121.286, 45, 183.6, {0.1, 0.064}, 'C'},
      {9180, 121.286, 45, 160, {0.1, 0.064}, 'C'},
      {6000, 50.0, 30, 120, {0.032, 0.008}, 'C'},
      {12000, 250.0, -60, 300, {0.05}, 'C'},
      {5000, 0.0, 45, 183.6, {0.04, 0.03, 0.02}, 'C'},
      {7120, 121.286, 45, 183.6, {0.1, 0.064}, 'B'},
      {4000, -80.0, 20, 150, {0.06, 0.016}, 'B'},
  };
  for (const Case& c : cases) {
    testpiece::ReversalConfig t;
    t.feed_mm_min = c.feed;
    t.offset_mm = c.x0;
    t.peak_deg = c.peak;
    t.length_mm = c.length;
    t.y_start_mm = -c.length / 2;
    t.axis = c.axis;
    const auto f = smoothing::moving_average_chain(c.fir, 0.001);
    const ReversalSummary s = run(t, smoothing::Scheme::Mcs, f);
    ASSERT_TRUE(s.predicted && s.plateau_before_mm && s.plateau_after_mm);
    SCOPED_TRACE(testing::Message() << "F" << c.feed << " X0 " << c.x0 << " axis " << c.axis);
    EXPECT_NEAR(*s.plateau_before_mm, s.predicted->plateau_before_mm, k_closed_form_tol_mm);
    EXPECT_NEAR(*s.plateau_after_mm, s.predicted->plateau_after_mm, k_closed_form_tol_mm);
    EXPECT_NEAR(*s.step_mm, s.predicted->step_mm, 2 * k_closed_form_tol_mm);
    // The plateaus are flat (Eq. 14 would have them grow with t).
    EXPECT_LT(s.plateau_before_spread_mm, 1e-9);
    EXPECT_LT(s.plateau_after_spread_mm, 1e-9);
    // Continuous-time form (sinc) and the small-ω variance form agree to their accuracy.
    const double F = c.feed / 60.0;
    const double w = std::abs(*reversal_sense(t, kinematics::paper_machine())) *
                     (c.peak > 0 ? 1.0 : -1.0) * s.omega_rad_s;
    const auto pc = predict_reversal_continuous(F, w, c.x0, c.fir);
    EXPECT_NEAR(pc.step_mm, *s.step_mm, 0.01 * std::abs(*s.step_mm) + 1e-9);
    double var = 0.0;
    for (double T : c.fir) var += T * T / 12.0;
    const auto pm = predict_reversal_moments(F, w, c.x0, var);
    EXPECT_NEAR(pm.step_mm, *s.step_mm, 0.03 * std::abs(*s.step_mm) + 1e-9);
  }
}

TEST(ReversalClosedForm, StepScalesWithFeedTimesOmegaTimesVariance) {
  // Independent of the code: |step| ≈ 2 F σ² ω with σ² = (T1² + T2²)/12.
  testpiece::ReversalConfig t;  // paper defaults, F9180
  const ReversalSummary s = run(t, smoothing::Scheme::Mcs);
  const double F = 9180.0 / 60.0, w = deg_to_rad(4500.0 / 60.0);
  const double var = (0.1 * 0.1 + 0.064 * 0.064) / 12.0;
  EXPECT_NEAR(std::abs(*s.step_mm), 2 * F * var * w, 0.01 * 2 * F * var * w);
  EXPECT_NEAR(rad_per_s_to_deg_per_min(s.omega_rad_s), 4500.0, 1e-9);
}

TEST(ReversalPaper, McsErrorExceeds03mmAtF9180AndGrowsWithFeed) {
  double prev = 0.0;
  for (double feed : {3060.0, 7120.0, 9180.0}) {
    testpiece::ReversalConfig t;
    t.feed_mm_min = feed;
    const ReversalSummary s = run(t, smoothing::Scheme::Mcs);
    EXPECT_GT(s.max_abs_error_mm, prev);
    prev = s.max_abs_error_mm;
  }
  EXPECT_GT(prev, 0.3);  // §4.5: "the maximum contour error even exceeds 0.3 mm"
}

TEST(ReversalPaper, AngularVelocitiesAreThePapers) {
  const double expect[3] = {1500.0, 3490.196, 4500.0};
  const double feeds[3] = {3060.0, 7120.0, 9180.0};
  for (int i = 0; i < 3; ++i) {
    testpiece::ReversalConfig t;
    t.feed_mm_min = feeds[i];
    EXPECT_NEAR(rad_per_s_to_deg_per_min(testpiece::reversal_omega(t)), expect[i], 0.01);
  }
}

TEST(ReversalWcs, SmoothingAlongThePathLeavesNoContourError) {
  for (char axis : {'C', 'B'}) {
    for (double feed : {3060.0, 9180.0}) {
      testpiece::ReversalConfig t;
      t.feed_mm_min = feed;
      t.axis = axis;
      t.blocks_per_half = 7;
      const ReversalSummary s = run(t, smoothing::Scheme::Wcs);
      EXPECT_LT(s.max_abs_error_mm, k_wcs_tol_mm) << axis << feed;
    }
  }
}

TEST(ReversalPaper, Eq14GrowsWithTimeWhereTheSimulationIsFlat) {
  // The paper's test at F9180 (ω = 75 °/s) simulated under MCS smoothing: the contour error
  // is constant over the steady window before the reversal, while Eq. 14, evaluated at the
  // window's two ends, grows by F G12 G22 sin(ω(T1 + T2)/2) ≈ 16 mm/s (see docs).
  testpiece::ReversalConfig t;
  t.feed_mm_min = 9180.0;
  const ReversalSummary s = run(t, smoothing::Scheme::Mcs);
  const ReversalWindows w = reversal_windows(t, smoothing::paper_filter());
  ASSERT_GT(w.before_hi_s - w.before_lo_s, 0.2);
  ASSERT_TRUE(s.plateau_before_mm);
  EXPECT_LT(s.plateau_before_spread_mm, 1e-9);  // flat to rounding
  const double F = 153.0, omega = deg_to_rad(75.0);
  EXPECT_NEAR(s.omega_rad_s, omega, 1e-12);
  const double e_lo = paper_eq14(F, omega, 121.286, 0.1, 0.064, w.before_lo_s);
  const double e_hi = paper_eq14(F, omega, 121.286, 0.1, 0.064, w.before_hi_s);
  EXPECT_GT(std::abs(e_hi - e_lo), 1.0);  // over 1 mm of growth where the simulation is flat
}

TEST(ReversalSummaryTest, NoPlateauWhenTheHalfIsShorterThanTheFilter) {
  testpiece::ReversalConfig t;
  t.length_mm = 20.0;
  t.y_start_mm = -10.0;
  const ReversalSummary s = run(t, smoothing::Scheme::Mcs);
  EXPECT_FALSE(s.plateau_before_mm);
  EXPECT_FALSE(s.step_mm);
  EXPECT_FALSE(s.plateau_note.empty());
  EXPECT_TRUE(std::isfinite(s.max_abs_error_mm));
}

TEST(ReversalSummaryTest, AxisAIsRefusedOnAMachineWithoutA) {
  testpiece::ReversalConfig t;
  t.axis = 'A';
  SimConfig sim;
  auto r = run_reversal(t, kinematics::paper_machine(), sim);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("axis A"), std::string::npos);
}

// Every built-in machine, every reversing axis it has: X0 is measured from that axis wherever
// the machine puts it (ac-table's A runs 80 mm below the WCS origin), the closed form predicts
// the table axes, and a null prediction says why.
TEST(ReversalEveryMachine, TableAxesMatchTheClosedFormHeadAxesSayWhyNot) {
  const std::vector<double> fir{0.05, 0.02};
  const auto f = smoothing::moving_average_chain(fir, 0.001);
  int table_runs = 0, head_runs = 0;
  for (const kinematics::Machine& m : kinematics::builtin_machines()) {
    for (char axis : {'A', 'B', 'C'}) {
      if (m.rotary_index(axis) < 0) continue;
      SCOPED_TRACE(testing::Message() << m.name << " axis " << axis);
      testpiece::ReversalConfig t;
      t.axis = axis;
      t.feed_mm_min = 7120;
      t.peak_deg = 30;  // within every built-in travel
      t.offset_mm = 100;
      SimConfig sim;
      sim.scheme = smoothing::Scheme::Mcs;
      sim.filter = f;
      auto r = run_reversal(t, m, sim);
      ASSERT_TRUE(r) << r.error().to_string();
      const bool head =
          m.rotary[static_cast<std::size_t>(m.rotary_index(axis))].mount == kinematics::Mount::Head;
      if (head) {
        ++head_runs;
        EXPECT_FALSE(r->predicted);
        EXPECT_NE(r->prediction_note.find("in the head"), std::string::npos) << r->prediction_note;
        continue;
      }
      ++table_runs;
      ASSERT_TRUE(r->predicted && r->plateau_before_mm && r->plateau_after_mm)
          << r->prediction_note;
      EXPECT_TRUE(r->prediction_note.empty());
      EXPECT_NEAR(*r->plateau_before_mm, r->predicted->plateau_before_mm, k_closed_form_tol_mm);
      EXPECT_NEAR(*r->plateau_after_mm, r->predicted->plateau_after_mm, k_closed_form_tol_mm);
      // Independent of the sense: the continuous form (sinc) gives the mean of the plateaus,
      // X0 (φ − 1), and |step| = 2 F |φ'| to O((ω Δt)²) and the sampling of the averages.
      const auto pc = predict_reversal_continuous(7120 / 60.0, r->omega_rad_s, t.offset_mm, fir);
      const double mean = 0.5 * (*r->plateau_before_mm + *r->plateau_after_mm);
      const double mean_c = 0.5 * (pc.plateau_before_mm + pc.plateau_after_mm);
      EXPECT_NEAR(mean, mean_c, 0.01 * std::abs(mean_c));
      EXPECT_NEAR(std::abs(*r->step_mm), std::abs(pc.step_mm), 0.01 * std::abs(pc.step_mm));
    }
  }
  EXPECT_EQ(table_runs, 9);  // paper-bc B C, two linuxcnc B C, ac-table A C, bc-head-table C
  EXPECT_EQ(head_runs, 3);   // bc-head-head C B, bc-head-table B
}

TEST(ReversalEveryMachine, AsymmetricKernelAndPerAxisChainsGiveANote) {
  testpiece::ReversalConfig t;
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Mcs;
  sim.filter = smoothing::moving_average_chain({0.02}, 0.001);
  sim.filter.stages[0].kind = smoothing::StageKind::Exponential;
  auto r = run_reversal(t, kinematics::paper_machine(), sim);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_FALSE(r->predicted);
  EXPECT_NE(r->prediction_note.find("not symmetric"), std::string::npos) << r->prediction_note;
}

TEST(ReversalEveryMachine, PeakBeyondTheTravelIsRefusedOrClamped) {
  const auto m = kinematics::builtin_machine("ac-table");
  ASSERT_TRUE(m);
  testpiece::ReversalConfig t;
  t.axis = 'A';  // travel [-120, 30] deg, default peak 45
  const auto v = testpiece::validate(t, *m);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("[-120, 30]"), std::string::npos) << v.error().message;
  // In the library's words: the field, and the function that clamps as the advice.
  EXPECT_EQ(v.error().field, "peak_deg");
  EXPECT_EQ(v.error().message.rfind("peak_deg 45 deg: the A axis of machine 'ac-table'", 0), 0u);
  EXPECT_NE(v.error().message.find("or clamp it to the travel with clamp_peak_to_travel)"),
            std::string::npos);
  EXPECT_FALSE(testpiece::reversal_path(t, *m));
  const auto w = testpiece::clamp_peak_to_travel(t, *m);
  ASSERT_TRUE(w);
  EXPECT_EQ(
      w->rfind("peak_deg 45 deg clamped to 30 deg, the end of the A axis's travel [-120, 30] deg",
               0),
      0u)
      << *w;
  EXPECT_DOUBLE_EQ(t.peak_deg, 30.0);
  EXPECT_TRUE(testpiece::validate(t, *m));
  EXPECT_FALSE(testpiece::clamp_peak_to_travel(t, *m));  // already within
  t.peak_deg = -45;
  EXPECT_FALSE(testpiece::clamp_peak_to_travel(t, *m));
  t.peak_deg = 10;
  t.offset_mm = 50;
  // The line lies X0 from the A axis, which runs through z = -80 mm.
  auto p = testpiece::reversal_path(t, *m);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->points.front().tip.z(), 50.0 - 80.0, 1e-12);
}

// The plateaus' slope de/dt and its standard error against the textbook least-squares line
// computed two-pass in long double from the same samples; the accumulator fed one sample at a
// time, in Sample blocks and in column blocks of random sizes (its chunks are counted from
// each window's first sample, so all three give the same bits). A ramp with a curvature, a
// noise of 1e-9 mm and an offset of 0.03 mm, over windows of 1 to 2000 samples: within one
// chunk, across several and with a partial last one.
TEST(ReversalAccumulatorTest, PlateauSlopesAreTheLeastSquaresLineHoweverTheSamplesCome) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> noise(-1e-9, 1e-9);
  testpiece::ReversalConfig cfg;  // the tilts are the slopes over the feed F
  const double F = cfg.feed_mm_min / 60.0;
  const double dt = 1e-3;
  for (const std::size_t n_before : {std::size_t{1}, std::size_t{3}, std::size_t{255},
                                     std::size_t{256}, std::size_t{257}, std::size_t{2000}}) {
    SCOPED_TRACE(n_before);
    const std::size_t lead = 37, n_after = 700, gap = 11, total = lead + n_before + gap + n_after;
    ReversalWindows w;
    w.before_lo_s = lead * dt, w.before_hi_s = (lead + n_before - 1) * dt;
    w.after_lo_s = (lead + n_before + gap) * dt, w.after_hi_s = (total - 1) * dt;
    std::vector<double> t(total), e(total);
    for (std::size_t i = 0; i < total; ++i) {
      t[i] = static_cast<double>(i) * dt;
      const double x = t[i] - 0.3;
      e[i] = 0.03 + (i < lead + n_before ? 2e-4 : -3e-4) * x + 5e-5 * x * x + noise(rng);
    }
    // The reference: the samples of [lo, hi] (with the accumulator's half-cycle slack).
    const auto line = [&](double lo, double hi) {
      long double st = 0, se = 0, m = 0;
      for (std::size_t i = 0; i < total; ++i) {
        if (t[i] >= lo - 1e-9 && t[i] <= hi + 1e-9) st += t[i], se += e[i], ++m;
      }
      const long double tb = st / m, eb = se / m;
      long double ctt = 0, cte = 0, cee = 0;
      for (std::size_t i = 0; i < total; ++i) {
        if (t[i] < lo - 1e-9 || t[i] > hi + 1e-9) continue;
        ctt += (t[i] - tb) * (t[i] - tb), cte += (t[i] - tb) * (e[i] - eb);
        cee += (e[i] - eb) * (e[i] - eb);
      }
      const long double b = cte / ctt;
      const long double u = m > 2 ? std::sqrt(std::max(0.0L, cee - b * cte) / (m - 2) / ctt) : 0;
      return std::pair{static_cast<double>(b), static_cast<double>(u)};
    };
    std::vector<Sample> samples(total);
    for (std::size_t i = 0; i < total; ++i) samples[i].t_s = t[i], samples[i].error_mm = e[i];
    ReversalAccumulator one(cfg, w), blocks(cfg, w), columns(cfg, w);
    for (const Sample& s : samples) one.add(s);
    for (std::size_t i = 0; i < total;) {
      const std::size_t m = std::min<std::size_t>(total - i, 1 + rng() % 300);
      blocks.add_block({samples.data() + i, m});
      SampleColumns c;
      c.n = m, c.t_s = t.data() + i, c.error_mm = e.data() + i;
      columns.add_columns(c);
      i += m;
    }
    SimStats st;
    const ReversalSummary a = one.finish(st), b = blocks.finish(st), c = columns.finish(st);
    const auto [b_before, u_before] = line(w.before_lo_s, w.before_hi_s);
    const auto [b_after, u_after] = line(w.after_lo_s, w.after_hi_s);
    if (n_before < 3) {  // fewer than 3 samples: no slope (and no tilts reported)
      EXPECT_FALSE(a.plateau_before_tilt);
      EXPECT_FALSE(a.plateau_after_tilt);
    } else {
      ASSERT_TRUE(a.plateau_before_tilt && a.plateau_after_tilt);
      EXPECT_NEAR(*a.plateau_before_tilt * F, b_before, 1e-9 * std::abs(b_before));
      EXPECT_NEAR(a.plateau_before_tilt_u * F, u_before, 1e-6 * u_before);
      EXPECT_NEAR(*a.plateau_after_tilt * F, b_after, 1e-9 * std::abs(b_after));
      EXPECT_NEAR(a.plateau_after_tilt_u * F, u_after, 1e-6 * u_after);
    }
    for (const ReversalSummary* r : {&b, &c}) {
      EXPECT_EQ(r->plateau_before_mm, a.plateau_before_mm);
      EXPECT_EQ(r->plateau_after_spread_mm, a.plateau_after_spread_mm);
      EXPECT_EQ(r->plateau_before_tilt, a.plateau_before_tilt);
      EXPECT_EQ(r->plateau_before_tilt_u, a.plateau_before_tilt_u);
      EXPECT_EQ(r->plateau_after_tilt, a.plateau_after_tilt);
      EXPECT_EQ(r->plateau_after_tilt_u, a.plateau_after_tilt_u);
    }
  }
}
