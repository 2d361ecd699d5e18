// closest_point with the segment-box hierarchy against a brute-force scan of every segment
// in the range, written here independently: random polylines that fold back on themselves
// (so that far-apart parts of the path come close), random query points and windows, and
// hints carried from call to call as the simulation does.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "rotsync/path.hpp"

namespace {

using namespace rotsync;

/// Minimum distance from p to the segments k (1-based, arriving point) with
/// s[k] >= lo and s[k-1] <= hi.
double brute_force(const Path& path, const Vec3& p, double lo, double hi) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < path.size(); ++k) {
    if (path.s_mm[k] < lo || path.s_mm[k - 1] > hi) continue;
    const Vec3 a = path.points[k - 1].tip, b = path.points[k].tip;
    const Vec3 ab = b - a;
    const double l2 = ab.squaredNorm();
    double u = l2 > 0.0 ? (p - a).dot(ab) / l2 : 0.0;
    u = std::min(1.0, std::max(0.0, u));
    best = std::min(best, (p - (a + u * ab)).norm());
  }
  return best;
}

Path folded_path(std::mt19937& rng, int n, double step) {
  std::uniform_real_distribution<double> turn(-0.6, 0.6), fold(0.0, 1.0);
  std::vector<PathPoint> pts(static_cast<std::size_t>(n));
  Vec3 pos = Vec3::Zero(), dir = Vec3::UnitX();
  for (int i = 0; i < n; ++i) {
    pts[static_cast<std::size_t>(i)].tip = pos;
    pts[static_cast<std::size_t>(i)].feed_mm_s = 10.0;
    if (fold(rng) < 0.02) dir = -dir;  // hairpin: the path comes back along itself
    dir = (dir + Vec3(turn(rng), turn(rng), 0.3 * turn(rng))).normalized();
    // Now and then a zero-length segment (legal).
    pos += (fold(rng) < 0.03 ? 0.0 : step) * dir;
  }
  auto p = make_path(std::move(pts));
  EXPECT_TRUE(p.has_value());
  return *p;
}

TEST(ClosestPoint, HierarchyEqualsBruteForceOnFoldedPaths) {
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 50 + trial * 97;
    const Path path = folded_path(rng, n, 0.1 + 0.05 * trial);
    ASSERT_EQ(path.boxes.segments, path.size() - 1);
    std::uniform_real_distribution<double> jitter(-0.5, 0.5), width(0.0, 20.0);
    std::size_t hint = 1;
    std::size_t k = 1;
    for (int q = 0; q < 400; ++q) {
      // A query near a point that walks along the path (as a tool tip does), sometimes far.
      k = std::min(path.size() - 1, k + static_cast<std::size_t>(q % 3));
      const Vec3 base = path.points[k].tip;
      const double spread = (q % 17 == 0) ? 30.0 : 0.5;
      const Vec3 p = base + spread * Vec3(jitter(rng), jitter(rng), jitter(rng));
      const double s = path.s_mm[k];
      const double lo = s - width(rng), hi = s + width(rng);
      const ClosestPoint c = closest_point(path, p, lo, hi, hint);
      const double ref = brute_force(path, p, std::max(0.0, lo), hi);
      ASSERT_NEAR(c.distance_mm, ref, 1e-12) << "trial " << trial << " query " << q;
      // The reported point is on the reported segment at the reported s.
      ASSERT_GE(c.segment, 1u);
      ASSERT_NEAR((c.point - p).norm(), c.distance_mm, 1e-12);
      ASSERT_GE(c.s_mm, path.s_mm[c.segment - 1] - 1e-12);
      ASSERT_LE(c.s_mm, path.s_mm[c.segment] + 1e-12);
      ASSERT_EQ(hint, c.segment);
    }
  }
}

TEST(ClosestPoint, WithoutHierarchyScansTheRange) {
  std::mt19937 rng(99);
  Path path = folded_path(rng, 300, 0.2);
  path.boxes = {};  // as for a path whose boxes were not (re)built
  std::size_t hint = 1;
  const Vec3 p = path.points[150].tip + Vec3(0.3, -0.2, 0.1);
  const ClosestPoint c = closest_point(path, p, 0.0, path.length_mm(), hint);
  EXPECT_NEAR(c.distance_mm, brute_force(path, p, 0.0, path.length_mm()), 1e-12);
}

TEST(ClosestPoint, FindsTheNearerBranchOfAHairpin) {
  // Out along y = 0 in 0.1 mm blocks, back along y = 1: a point at y = 0.9 lies nearer to
  // the return leg, which the walk from the hint (on the outward leg) never reaches.
  std::vector<PathPoint> pts;
  for (int i = 0; i <= 1000; ++i) pts.push_back({Vec3(0.1 * i, 0.0, 0.0)});
  for (int i = 1000; i >= 0; --i) pts.push_back({Vec3(0.1 * i, 1.0, 0.0)});
  for (auto& p : pts) p.feed_mm_s = 1.0;
  const Path path = *make_path(std::move(pts));
  std::size_t hint = 500;  // segment near x = 50 on the outward leg
  const ClosestPoint c = closest_point(path, Vec3(50.05, 0.9, 0.0), 0.0, path.length_mm(), hint);
  EXPECT_NEAR(c.distance_mm, 0.1, 1e-12);
  EXPECT_NEAR(c.point.y(), 1.0, 1e-15);
  // Restricted to the outward leg, the answer is on it.
  const ClosestPoint d = closest_point(path, Vec3(50.05, 0.9, 0.0), 0.0, 100.0, hint);
  EXPECT_NEAR(d.distance_mm, 0.9, 1e-12);
}

}  // namespace
