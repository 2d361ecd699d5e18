// The near-singularity test (§5, Fig. 15-17): geometry, C swing, contour errors per scheme.
#include <cmath>

#include <gtest/gtest.h>

#include "rotsync/analysis/singularity.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/testpiece/singularity.hpp"

namespace rotsync::testpiece {
namespace {

double azimuth_deg(const Vec3& v) { return rad_to_deg(std::atan2(v.y(), v.x())); }
double tilt_deg(const Vec3& v) { return rad_to_deg(std::acos(std::clamp(v.z(), -1.0, 1.0))); }

TEST(Singularity, OrientationIsTiltedAboutYThenAboutX) {
  SingularityConfig c;
  const Vec3 v1 = singularity_orientation(c, -10.0), v2 = singularity_orientation(c, 10.0);
  // -0.1° about Y: (-sin t, 0, cos t); +0.1° about X: (0, -sin t, cos t).
  const double t = deg_to_rad(0.1);
  EXPECT_LT((v1 - Vec3(-std::sin(t), 0.0, std::cos(t))).norm(), 1e-15);
  EXPECT_LT((v2 - Vec3(0.0, -std::sin(t), std::cos(t))).norm(), 1e-15);
  // The tilt stays 0.1° through the transition and the azimuth turns 180° -> 270°.
  for (double x = -0.5; x <= 0.5; x += 0.05) {
    EXPECT_NEAR(tilt_deg(singularity_orientation(c, x)), 0.1, 1e-9);
  }
  EXPECT_NEAR(azimuth_deg(singularity_orientation(c, 0.0)), -135.0, 1e-9);
}

TEST(Singularity, PathIsAStraightLineAlongXOnTheBallCentreOffset) {
  SingularityConfig c;
  auto p = singularity_path(c, 0.001);
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_NEAR(p->length_mm(), c.length_mm, 1e-9);
  const double z0 = c.y_mm + c.ball_radius_mm * std::sqrt(2.0);
  for (const auto& pt : p->points) {
    EXPECT_NEAR(pt.tip.y(), c.y_mm, 1e-12);
    EXPECT_NEAR(pt.tip.z(), z0, 1e-12);
    EXPECT_FALSE(pt.rotary.has_value());
  }
  // The ball centre is R from the surface z = y along its normal (0, -1, 1)/√2.
  const Vec3 n = singularity_normal();
  EXPECT_NEAR((p->points[0].tip - Vec3(0, 0, 0)).dot(n) - 0.0, c.ball_radius_mm, 1e-12);
}

TEST(Singularity, CFollowsTheSmoothstepThroughTheTransitionOnThePaperMachine) {
  // Closed form: on the paper's machine the tool's azimuth is C (B > 0) or C + 180° (B < 0),
  // so C(x) = C0 + 90°·(10u³ − 15u⁴ + 6u⁵) and B stays at -0.1°.
  const kinematics::Machine m = kinematics::paper_machine();
  SingularityConfig c;
  Axes5 prev;
  for (double x = -1.0; x <= 1.0; x += 0.01) {
    auto a = kinematics::inverse(m, Pose{Vec3(x, 2.0, 3.0), singularity_orientation(c, x)}, prev);
    ASSERT_TRUE(a);
    const double u = std::clamp((x + 0.5) / 1.0, 0.0, 1.0);
    EXPECT_NEAR(rad_to_deg((*a)[4]), 90.0 * u * u * u * (10 - 15 * u + 6 * u * u), 1e-9) << x;
    EXPECT_NEAR(rad_to_deg((*a)[3]), -0.1, 1e-9);
    prev = *a;
  }
}

TEST(Singularity, BadParametersNameTheFieldInTheLibrarysTerms) {
  SingularityConfig c;
  c.transition_mm = 40.0;  // > length / 2
  auto v = validate(c);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().field, "transition_mm");
  EXPECT_NE(v.error().message.find("transition_mm"), std::string::npos) << v.error().message;
  EXPECT_EQ(v.error().message.find("--"), std::string::npos) << "no CLI flag: " << v.error().message;
  c = SingularityConfig{};
  c.tilt_deg = 0.0;
  EXPECT_FALSE(validate(c));
}

class SingularityRun : public ::testing::TestWithParam<const char*> {};

TEST_P(SingularityRun, CSwingsNinetyDegreesAndOnlyTheMcsSchemeLeavesTheSurface) {
  const kinematics::Machine m = *kinematics::builtin_machine(GetParam());
  SingularityConfig c;
  c.length_mm = 20.0;
  c.transition_blocks = 64;
  SimConfig mcs, wcs;
  mcs.scheme = smoothing::Scheme::Mcs;
  wcs.scheme = smoothing::Scheme::Wcs;
  auto rm = analysis::run_singularity(c, m, mcs, {}, false);
  auto rw = analysis::run_singularity(c, m, wcs, {}, false);
  ASSERT_TRUE(rm) << rm.error().message;
  ASSERT_TRUE(rw) << rw.error().message;
  EXPECT_NEAR(rad_to_deg(rm->ref_swing_rad), 90.0, 0.5);
  EXPECT_NEAR(rad_to_deg(rw->ref_swing_rad), 90.0, 0.5);
  EXPECT_NEAR(rad_to_deg(rw->cmd_swing_rad), 90.0, 0.5);
  EXPECT_LT(rw->max_distance.value_mm, 1e-6);
  EXPECT_LT(rw->max_normal.value_mm, 1e-6);
  // MCS: a bump, located where C swings (within the filter's reach of X = 0).
  const double reach_mm = mm_per_min_to_mm_per_s(c.feed_mm_min) * 0.164 + c.transition_mm;
  EXPECT_GT(rm->max_distance.value_mm, 1e-2);
  EXPECT_LT(std::abs(rm->max_distance.x_mm), reach_mm);
  EXPECT_GT(rm->max_distance.t_s, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Machines, SingularityRun,
                         ::testing::Values("paper-bc", "linuxcnc-xyzbc-trt-offsets", "ac-table",
                                           "bc-head-head", "bc-head-table"));

TEST(Singularity, WcsAxisLoadsOfCMatchTheSmoothstepClosedForms) {
  // C(x) = 90°·b((x + T/2)/T) at constant feed F: peak rate 90°·(15/8)·F/T and peak
  // acceleration 90°·(10/√3)·F²/T² (max of b' and b'' of the quintic smoothstep).
  const kinematics::Machine m = kinematics::paper_machine();
  SingularityConfig c;
  c.length_mm = 10.0;
  SimConfig wcs;
  wcs.scheme = smoothing::Scheme::Wcs;
  auto r = analysis::run_singularity(c, m, wcs, {}, false);
  ASSERT_TRUE(r);
  const double F = mm_per_min_to_mm_per_s(c.feed_mm_min), T = c.transition_mm;
  const auto& C = r->loads.axis[4];
  EXPECT_NEAR(C.velocity.value, deg_to_rad(90.0) * 1.875 * F / T, 0.005 * C.velocity.value);
  EXPECT_NEAR(C.accel.value, deg_to_rad(90.0) * 10.0 / std::sqrt(3.0) * F * F / (T * T),
              0.01 * C.accel.value);
}

TEST(Singularity, WcsFeedSearchReturnsAFeedWithinEveryLimit) {
  const kinematics::Machine m = *kinematics::builtin_machine("paper-bc");
  SingularityConfig c;
  c.length_mm = 12.0;     // short, with a long transition: the search runs the test ~10
  c.transition_mm = 4.0;  // times at lower feeds (blocks refined with the feed)
  SimConfig wcs;
  wcs.scheme = smoothing::Scheme::Wcs;
  auto r = analysis::run_singularity(c, m, wcs);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_TRUE(r->feed_limit);
  ASSERT_TRUE(r->feed_limit->scale);
  const double k = *r->feed_limit->scale;
  EXPECT_LT(k, 1.0);
  // Check independently: rerun at the found feed and at 2 % above it.
  SingularityConfig at = c, above = c;
  at.feed_mm_min *= k;
  above.feed_mm_min *= k * 1.02;
  auto ra = analysis::run_singularity(at, m, wcs, {}, false);
  auto rb = analysis::run_singularity(above, m, wcs, {}, false);
  ASSERT_TRUE(ra && rb);
  EXPECT_FALSE(ra->loads.dynamic_exceeded());
  EXPECT_TRUE(rb->loads.dynamic_exceeded());
  // Velocity bound of C from the closed form: 90°·(15/8)·F/T <= limit.
  const double F = mm_per_min_to_mm_per_s(at.feed_mm_min);
  EXPECT_LE(deg_to_rad(90.0) * 1.875 * F / c.transition_mm, m.rotary[1].max_velocity_rad_s * 1.01);
  EXPECT_GT(*r->feed_limit->extra_time_s, 0.0);
}

}  // namespace
}  // namespace rotsync::testpiece
