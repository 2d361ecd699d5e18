#include <gtest/gtest.h>

#include "rotsync/interp/interpolator.hpp"

using namespace rotsync;

namespace {
Path two_segments() {
  std::vector<PathPoint> pts(3);
  pts[0].tip = Vec3(0, 0, 0);
  pts[1].tip = Vec3(10, 0, 0);
  pts[1].feed_mm_s = 10.0;  // 1 s
  pts[2].tip = Vec3(10, 20, 0);
  pts[2].feed_mm_s = 40.0;  // 0.5 s
  return *make_path(pts);
}
}  // namespace

TEST(Interpolator, PathLengthAdvancesAtEachSegmentsFeedThenStandsStill) {
  const Path p = two_segments();
  interp::Interpolator ip(p, {0.001, 0.2});
  EXPECT_NEAR(ip.motion_time_s(), 1.5, 1e-12);
  EXPECT_EQ(ip.cycle_count(), 1701u);
  interp::RefSample r;
  std::size_t n = 0;
  while (ip.next(r)) {
    const double t = r.t_s;
    const double expect = t <= 1.0 ? 10.0 * t : (t <= 1.5 ? 10.0 + 40.0 * (t - 1.0) : 30.0);
    ASSERT_NEAR(r.s_mm, expect, 1e-9) << t;
    ++n;
  }
  EXPECT_EQ(n, ip.cycle_count());
  EXPECT_NEAR(ip.time_at(20.0), 1.25, 1e-12);
}

TEST(Path, EvaluateAndClosestPoint) {
  const Path p = two_segments();
  std::size_t hint = 1;
  const PathSample s = evaluate(p, 15.0, hint);
  EXPECT_NEAR((s.tip - Vec3(10, 5, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(s.segment, 2u);
  const ClosestPoint c = closest_point(p, Vec3(12, 7, 1), 0.0, 30.0, hint);
  EXPECT_NEAR(c.distance_mm, std::sqrt(4.0 + 1.0), 1e-12);
  EXPECT_NEAR(c.s_mm, 17.0, 1e-12);
}

TEST(Path, MakePathRejectsBadPoints) {
  std::vector<PathPoint> pts(2);
  pts[1].tip = Vec3(1, 0, 0);
  pts[1].feed_mm_s = 0.0;
  EXPECT_FALSE(make_path(pts));
  pts[1].feed_mm_s = 1.0;
  pts[1].orientation = Vec3(0, 0, 2);
  EXPECT_FALSE(make_path(pts));
  pts[1].orientation = Vec3::UnitZ();
  pts[1].tip = Vec3(NAN, 0, 0);
  EXPECT_FALSE(make_path(pts));
  pts[1].tip = Vec3(0, 0, 0);  // zero-length segment: legal
  EXPECT_TRUE(make_path(pts));
}
