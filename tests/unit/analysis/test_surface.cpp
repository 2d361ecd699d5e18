// Surface scans: straightness and step height against synthetic profiles whose step, tilt
// and noise are known by construction.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "rotsync/analysis/surface.hpp"
#include "rotsync/types.hpp"

namespace rotsync::analysis {
namespace {

Profile synthetic(double tilt, double step, double noise, double amp, unsigned seed) {
  Profile p;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-noise, noise);
  for (int i = 0; i <= 400; ++i) {
    const double x = -100.0 + 0.5 * i;
    double z = 0.3 + tilt * x + (x > 0.0 ? step : 0.0) + amp * std::cos(2 * k_pi * x / 10.0);
    if (noise > 0) z += u(rng);
    p.x_mm.push_back(x);
    p.z_mm.push_back(z);
  }
  return p;
}

TEST(Surface, StepHeightRecoveredUnderTiltAndNoise) {
  // Uniform noise +-1 um: the fitted lines' value at x = 0 has a standard error of about
  // 2 sigma / sqrt(n) = 2 * 0.58 um / sqrt(190) = 0.08 um per side.
  for (double step : {0.012, -0.035, 0.0}) {
    const Profile p = synthetic(0.002, step, 0.001, 0.0, 7);
    auto r = analyze_profile(p, StepOptions{0.0, 5.0});
    ASSERT_TRUE(r);
    ASSERT_TRUE(r->step_mm);
    EXPECT_NEAR(*r->step_mm, step, 0.0004) << step;
    EXPECT_NEAR(r->left->slope, 0.002, 1e-5);
    EXPECT_NEAR(r->right->slope, 0.002, 1e-5);
  }
}

TEST(Surface, StepIsExactWithoutNoiseAndNeedsBothSides) {
  const Profile p = synthetic(-0.01, 0.02, 0.0, 0.0, 1);
  auto r = analyze_profile(p, StepOptions{0.0, 1.0});
  ASSERT_TRUE(r && r->step_mm);
  EXPECT_NEAR(*r->step_mm, 0.02, 1e-12);
  auto edge = analyze_profile(p, StepOptions{99.9, 1.0});
  ASSERT_TRUE(edge);
  EXPECT_FALSE(edge->step_mm);
  EXPECT_FALSE(edge->note.empty());
}

TEST(Surface, MinimumZoneOfTiltedSineIsTwiceTheAmplitude) {
  // A cos(2 pi x / 10) on x in [-100, 100]: peaks sampled (x = 5k), so the zone along z is
  // exactly 2A at the tilt's slope; the profile is even about x = 0 apart from the tilt, so
  // the least-squares slope is the tilt and its residual range is 2A too.
  const Profile p = synthetic(0.004, 0.0, 0.0, 0.003, 1);
  const MinimumZone mz = straightness_minimum_zone(p.x_mm, p.z_mm);
  EXPECT_NEAR(mz.width_mm, 0.006, 1e-12);
  EXPECT_NEAR(mz.slope, 0.004, 1e-12);
  const double ls = straightness_least_squares(p.x_mm, p.z_mm);
  EXPECT_NEAR(ls, 0.006, 1e-12);
  EXPECT_GE(ls, mz.width_mm - 1e-15);
}

TEST(Surface, MinimumZoneNeverExceedsLeastSquaresOnNoise) {
  for (unsigned seed = 1; seed < 6; ++seed) {
    const Profile p = synthetic(0.001, 0.0, 0.002, 0.0, seed);
    const double mz = straightness_minimum_zone(p.x_mm, p.z_mm).width_mm;
    const double ls = straightness_least_squares(p.x_mm, p.z_mm);
    EXPECT_LE(mz, ls + 1e-15);
    EXPECT_GT(mz, 0.9 * 0.004);  // uniform +-2 um over 401 points fills most of the band
    EXPECT_LE(mz, 0.004 + 1e-12);
  }
}

TEST(Surface, MadRejectionRemovesSpikesAndRecoversTheCleanFit) {
  // Exact surface plus a zero-mean, x-orthogonal noise of period 6 per side; spikes at the
  // pattern's zeros: once they are out, the fits are the noise-free lines exactly.
  Profile p;
  const double pattern[6] = {1, -1, 0, -1, 1, 0};
  for (int i = 0; i < 240; ++i) {  // left x in [-60, -0.5], right in [0.5, 60] (transition 0.9)
    const double x = i < 120 ? -60.0 + 0.5 * i : 0.5 + 0.5 * (i - 120);
    const int k = i < 120 ? i : i - 120;
    double z = 0.1 + 0.003 * x + (x > 0 ? 0.015 : 0.0) + 0.0004 * pattern[k % 6];
    if (i == 122 || i == 128 || i == 134 || i == 140) z += 0.05;  // k % 6 == 2: noise 0
    p.x_mm.push_back(x);
    p.z_mm.push_back(z);
  }
  auto plain = analyze_profile(p, StepOptions{0.0, 0.9});
  ASSERT_TRUE(plain && plain->step_mm);
  EXPECT_GT(std::abs(*plain->step_mm - 0.015), 1e-3);  // biased by the spikes
  auto r = analyze_profile(p, StepOptions{0.0, 0.9, 3.5});
  ASSERT_TRUE(r && r->step_mm);
  EXPECT_NEAR(*r->step_mm, 0.015, 1e-12);
  EXPECT_NEAR(r->right->slope, 0.003, 1e-12);
  ASSERT_EQ(r->outlier_x_mm.size(), 4u);
  EXPECT_DOUBLE_EQ(r->outlier_x_mm[0], 1.5);
  EXPECT_EQ(r->points, 236u);
  EXPECT_FALSE(analyze_profile(p, StepOptions{0.0, 0.9, 0.0}));
}

TEST(Surface, MadRejectionLeavesTheTransitionZoneAlone) {
  // A smooth ramp inside the zone is the surface's shape, not an outlier.
  Profile p;
  for (int i = 0; i <= 200; ++i) {
    const double x = -50.0 + 0.5 * i;
    p.x_mm.push_back(x);
    p.z_mm.push_back(x < -2.5 ? 0.0 : x > 2.5 ? 0.02 : 0.02 * (x + 2.5) / 5.0);
  }
  auto r = analyze_profile(p, StepOptions{0.0, 5.0, 3.0});
  ASSERT_TRUE(r && r->step_mm);
  EXPECT_TRUE(r->outlier_x_mm.empty());
  EXPECT_EQ(r->points, 201u);
  EXPECT_NEAR(*r->step_mm, 0.02, 1e-12);
}

}  // namespace
}  // namespace rotsync::analysis
