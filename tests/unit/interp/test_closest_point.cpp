// closest_point with the segment-box hierarchy against a brute-force scan of every segment
// in the range, written here independently: random polylines that fold back on themselves
// (so that far-apart parts of the path come close), random query points and windows, and
// hints carried from call to call as the simulation does.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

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

/// A CAM-like fine polyline: blocks of 0.005-0.2 mm along arcs of random radius and sense,
/// straight runs, steps back (a reversal along the same line), zero-length blocks and a
/// slow rise in z, at coordinates far from the origin (as a large part's are).
Path fine_path(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<PathPoint> pts(static_cast<std::size_t>(n));
  Vec3 pos(1500.0, -820.0, 40.0);
  double heading = 0.0, curvature = 0.0;
  for (int i = 0; i < n; ++i) {
    pts[static_cast<std::size_t>(i)].tip = pos;
    pts[static_cast<std::size_t>(i)].feed_mm_s = 50.0;
    if (i % 200 == 0) {
      // A new arc (radius 0.2-20 mm), a straight run, or a sharp corner.
      const double r = u01(rng);
      curvature = r < 0.3 ? 0.0 : (u01(rng) < 0.5 ? -1.0 : 1.0) / (0.2 + 20.0 * u01(rng));
      if (r > 0.9) heading += 3.14159265358979323846 * (u01(rng) < 0.3 ? 1.0 : 0.5);
    }
    const double step = u01(rng) < 0.02 ? 0.0 : 0.005 + 0.195 * u01(rng);
    heading += curvature * step;
    pos += step * Vec3(std::cos(heading), std::sin(heading), 0.05 * std::sin(0.01 * i));
  }
  auto p = make_path(std::move(pts));
  EXPECT_TRUE(p.has_value());
  return *p;
}

TEST(ClosestPoint, EqualsBruteForceOnFinePolylines) {
  // The simulation's use: a query near a point that advances along the path by about a
  // block or a few per call, with an error up to a few blocks (now and then far off), over a window
  // of a few mm behind and ahead; the hint carried from call to call.
  std::mt19937 rng(20261216);
  for (int trial = 0; trial < 4; ++trial) {
    const Path path = fine_path(rng, 3000 + 1000 * trial);
    ASSERT_EQ(path.boxes.segments, path.size() - 1);
    ASSERT_EQ(path.boxes.run_of.size(), path.size() - 1);
    std::uniform_real_distribution<double> jitter(-1.0, 1.0), u01(0.0, 1.0);
    std::size_t hint = 1;
    double s = 0.0;
    int queries = 0;
    while (s < path.length_mm()) {
      std::size_t h = 1;
      const PathSample at = evaluate(path, s, h);
      const double err = (queries % 50 == 0) ? 2.0 : (queries % 7 == 0 ? 0.3 : 0.01);
      const Vec3 p = at.tip + err * Vec3(jitter(rng), jitter(rng), jitter(rng));
      const double lo = s - 1.0 - 3.0 * u01(rng), hi = s + 1.0;
      const ClosestPoint c = closest_point(path, p, lo, hi, hint);
      const double ref = brute_force(path, p, std::max(0.0, lo), hi);
      ASSERT_NEAR(c.distance_mm, ref, 1e-12) << "trial " << trial << " s " << s;
      ASSERT_NEAR((c.point - p).norm(), c.distance_mm, 1e-12);
      // On a segment that overlaps the range, at the reported s.
      ASSERT_GE(path.s_mm[c.segment], std::max(0.0, lo));
      ASSERT_LE(path.s_mm[c.segment - 1], hi);
      ASSERT_GE(c.s_mm, path.s_mm[c.segment - 1] - 1e-9);
      ASSERT_LE(c.s_mm, path.s_mm[c.segment] + 1e-9);
      // Queries exactly on vertices (ties between two segments) too.
      const std::size_t v = std::min(path.size() - 1, at.segment);
      const ClosestPoint cv = closest_point(path, path.points[v].tip, lo, hi, hint);
      ASSERT_NEAR(cv.distance_mm, brute_force(path, path.points[v].tip, std::max(0.0, lo), hi),
                  1e-12);
      s += 0.05 + 0.4 * u01(rng);
      ++queries;
    }
    EXPECT_GT(queries, 500);
  }
}

TEST(ClosestPoint, EqualsBruteForceFarOffVeryFineArcs) {
  // A CAM program's fine blocks (5 um) on an arc of 50 mm radius, queries 0.02-0.5 mm off it
  // (a contour error of tens to a hundred blocks' lengths): the walk along the run steps
  // over groups of segments that cannot be nearer; the answer must stay the exact minimum.
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int n = 20000;
  std::vector<PathPoint> pts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double t = 1e-4 * i;
    pts[static_cast<std::size_t>(i)].tip =
        Vec3(250.0 + 50.0 * std::cos(t), -40.0 + 50.0 * std::sin(t), 5.0 * std::sin(3.0 * t));
    pts[static_cast<std::size_t>(i)].feed_mm_s = 30.0;
  }
  auto made = make_path(std::move(pts));
  ASSERT_TRUE(made.has_value());
  const Path& path = *made;
  std::size_t hint = 1;
  int queries = 0;
  for (double s = 0.0; s < path.length_mm(); s += 0.03 + 0.1 * u01(rng), ++queries) {
    std::size_t h = 1;
    const PathSample at = evaluate(path, s, h);
    const double off = 0.02 + 0.48 * u01(rng);
    const Vec3 radial = (at.tip - Vec3(250.0, -40.0, at.tip.z())).normalized();
    const Vec3 p = at.tip + off * (u01(rng) < 0.5 ? 1.0 : -1.0) * radial +
                   0.3 * off * (u01(rng) - 0.5) * Vec3::UnitZ();
    const double lo = s - 2.0 * u01(rng) - 0.5, hi = s + 0.5 + u01(rng);
    const ClosestPoint c = closest_point(path, p, lo, hi, hint);
    ASSERT_NEAR(c.distance_mm, brute_force(path, p, std::max(0.0, lo), hi), 1e-12) << "s " << s;
    ASSERT_NEAR((c.point - p).norm(), c.distance_mm, 1e-12);
  }
  EXPECT_GT(queries, 1000);
}

TEST(ClosestPoint, RunsAdvanceAlongTheirDirection) {
  // The search data's invariant, checked on the points: every segment of a run advances
  // along the run's direction by at least a quarter of its length; a straight line cut into
  // many blocks is one run.
  std::mt19937 rng(7);
  const Path path = fine_path(rng, 20000);
  const SegmentBoxes& bx = path.boxes;
  ASSERT_FALSE(bx.runs.empty());
  EXPECT_EQ(bx.runs.front().first, 1u);
  EXPECT_EQ(bx.runs.back().last, path.size() - 1);
  for (std::size_t r = 0; r < bx.runs.size(); ++r) {
    const auto& run = bx.runs[r];
    if (r > 0) EXPECT_EQ(run.first, bx.runs[r - 1].last + 1);
    const Vec3 e(run.e[0], run.e[1], run.e[2]);
    EXPECT_NEAR(e.norm(), 1.0, 1e-12);
    for (std::size_t k = run.first; k <= run.last; ++k) {
      ASSERT_EQ(bx.run_of[k - 1], r);
      const Vec3 d = path.points[k].tip - path.points[k - 1].tip;
      ASSERT_GE(d.dot(e), 0.25 * d.norm() - 1e-12);
    }
  }
  std::vector<PathPoint> line;
  for (int i = 0; i <= 20000; ++i) line.push_back({Vec3(-45000.0 + 0.1 * i, 3.0, 1.0)});
  for (auto& p : line) p.feed_mm_s = 90.0;
  const Path l = *make_path(std::move(line));
  EXPECT_EQ(l.boxes.runs.size(), 1u);
  // On it, a query 0.2 mm off the line at every block gives the exact distance.
  std::size_t hint = 1;
  for (std::size_t k = 1; k < l.size(); k += 37) {
    const Vec3 p = l.points[k].tip + Vec3(0.05, 0.2, 0.0);
    const ClosestPoint c = closest_point(l, p, l.s_mm[k] - 5.0, l.s_mm[k] + 1.0, hint);
    ASSERT_NEAR(c.distance_mm, 0.2, 1e-9);
    ASSERT_NEAR(c.point.x(), p.x(), 1e-9);
  }
}

TEST(ClosestPoint, EqualsBruteForceAlongStraightRunsOfShortBlocks) {
  // The simulation's commonest case on a CAM program: a straight line cut into short blocks
  // (0.01-0.3 mm, a few with a kink of 1e-7 rad, far from the origin), a tip that advances a
  // block or less per call about 1e-4-0.05 mm off the line, over a window of 1 mm either
  // side, the hint carried: the answer (distance, segment, point) is the exact minimum, found
  // on the segment the tip projects into (the hinted segment walked to it), also where the
  // window reaches past the run's ends (a corner of 90 degrees at each end).
  std::mt19937 rng(20261224);
  std::uniform_real_distribution<double> u01(0.0, 1.0), jitter(-1.0, 1.0);
  std::vector<PathPoint> pts;
  Vec3 pos(-1200.0, 340.0, -75.0);
  const Vec3 e = Vec3(1.0, 0.3, -0.1).normalized();
  pts.push_back({pos + Vec3(0.0, 0.0, 5.0)});  // the corner before the run
  for (int i = 0; i < 4000; ++i) {
    pts.push_back({pos});
    const double kink = i % 500 == 250 ? 1e-7 : 0.0;
    pos += (0.01 + 0.29 * u01(rng)) * (e + kink * Vec3::UnitZ()).normalized();
  }
  pts.push_back({pos});
  pts.push_back({pos + Vec3(0.0, 0.0, -5.0)});  // the corner after it
  for (auto& q : pts) q.feed_mm_s = 50.0;
  const Path path = *make_path(std::move(pts));
  std::size_t hint = 1;
  int queries = 0;
  for (double s = 0.0; s < path.length_mm(); s += 0.02 + 0.2 * u01(rng), ++queries) {
    std::size_t h = 1;
    const PathSample at = evaluate(path, s, h);
    const double off = queries % 11 == 0 ? 0.05 : 1e-4 + 1e-3 * u01(rng);
    const Vec3 p = at.tip + off * Vec3(jitter(rng), jitter(rng), jitter(rng));
    const double lo = s - 1.0, hi = s + 1.0;
    const ClosestPoint c = closest_point(path, p, lo, hi, hint);
    const double ref = brute_force(path, p, std::max(0.0, lo), hi);
    ASSERT_NEAR(c.distance_mm, ref, 1e-12) << "s " << s;
    ASSERT_NEAR((c.point - p).norm(), c.distance_mm, 1e-12);
    ASSERT_GE(c.s_mm, path.s_mm[c.segment - 1] - 1e-9);
    ASSERT_LE(c.s_mm, path.s_mm[c.segment] + 1e-9);
    ASSERT_EQ(hint, c.segment);
  }
  EXPECT_GT(queries, 5000);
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

TEST(ClosestPoint, APointTooFarForItsSquaredDistanceGetsTheStartSegmentAtInfinity) {
  // |p - a|^2 overflows beyond about 1.3e154 mm (and is NaN for a NaN coordinate): no segment
  // is nearer than +inf, and the answer is the start segment's first point, not segment 0.
  std::vector<PathPoint> pts(3);
  pts[1].tip = Vec3(10, 0, 0);
  pts[2].tip = Vec3(10, 10, 5);
  for (auto& q : pts) q.feed_mm_s = 10.0;
  const auto path = make_path(pts);
  ASSERT_TRUE(path);
  for (const Vec3& p :
       {Vec3(1e300, -1e300, 0.0), Vec3(0.0, 0.0, 1e200), Vec3(std::nan(""), 0.0, 0.0)}) {
    for (std::size_t start : {0, 1, 2, 5}) {
      std::size_t hint = start;
      const ClosestPoint cp = closest_point(*path, p, 0.0, path->length_mm(), hint);
      const std::size_t k = std::clamp<std::size_t>(start, 1, 2);
      EXPECT_EQ(cp.segment, k);
      EXPECT_EQ(hint, k);
      EXPECT_TRUE(cp.point.isApprox(pts[k - 1].tip) || cp.point == pts[k - 1].tip);
      EXPECT_EQ(cp.s_mm, path->s_mm[k - 1]);
      EXPECT_EQ(cp.distance_mm, std::numeric_limits<double>::infinity());
    }
  }
  // 1e150 mm away the distance is still computed: the exact one to the far end (10, 10, 5).
  std::size_t hint = 1;
  const Vec3 far(0.0, 1e150, 0.0);
  const ClosestPoint cp = closest_point(*path, far, 0.0, path->length_mm(), hint);
  EXPECT_DOUBLE_EQ(cp.distance_mm, 1e150);
}

}  // namespace

namespace {

/// Queries as the simulator makes them: a tip that advances about one block per query
/// along the path, off it by a small error (now and then a large one, or not finite), over a
/// window of 1 mm either side (the start of the path clamped by closest_point itself).
struct Queries {
  std::vector<double> x, y, z, lo, hi;
};
Queries walk_along(const Path& path, std::mt19937& rng, double step) {
  std::uniform_real_distribution<double> u01(0.0, 1.0), jitter(-1.0, 1.0);
  Queries q;
  for (double s = 0.0; s < path.length_mm(); s += step * (0.5 + u01(rng))) {
    std::size_t h = 1;
    const PathSample at = evaluate(path, s, h);
    const std::size_t i = q.x.size();
    const double off = i % 97 == 0 ? 2.0 : (i % 13 == 0 ? 0.05 : 1e-3 * u01(rng));
    Vec3 p = at.tip + off * Vec3(jitter(rng), jitter(rng), jitter(rng));
    if (i == 333) p.x() = std::numeric_limits<double>::quiet_NaN();
    q.x.push_back(p.x()), q.y.push_back(p.y()), q.z.push_back(p.z());
    q.lo.push_back(s - 1.0), q.hi.push_back(s + 1.0);
  }
  return q;
}

/// Bit for bit the same double (NaN equal to NaN).
bool same(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

}  // namespace

TEST(ClosestPoint, ClosestPointsOfABlockAreClosestPointsOneByOne) {
  // `closest_points` answers a block of queries in one call: each answer must be what
  // closest_point gives for that query after the ones before it, bit for bit (the hint
  // carried), and so the exact minimum of the brute-force scan: on fine straight blocks, on
  // fine curves with corners, on a folded path (far-apart parts close), with arcs, and for
  // a query that is not finite.
  std::mt19937 rng(20261224);
  std::vector<Path> paths;
  paths.push_back(fine_path(rng, 4000));
  paths.push_back(folded_path(rng, 2000, 0.1));
  {
    std::vector<PathPoint> pts;
    Vec3 pos(-1200.0, 340.0, -75.0);
    const Vec3 e = Vec3(1.0, 0.3, -0.1).normalized();
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int i = 0; i < 3000; ++i) pts.push_back({pos}), pos += (0.05 + 0.1 * u01(rng)) * e;
    for (auto& p : pts) p.feed_mm_s = 50.0;
    paths.push_back(*make_path(std::move(pts)));
  }
  {
    // A quarter circle of radius 5 mm as an arc, between two straight blocks.
    PathArc arc;
    arc.centre = Vec3(0.0, 0.0, 0.0), arc.e1 = Vec3::UnitX(), arc.e2 = Vec3::UnitY();
    arc.radius = 5.0, arc.sweep = 0.5 * 3.14159265358979323846;
    std::vector<PathPoint> pts(5);
    pts[0].tip = Vec3(5.0, -3.0, 0.0), pts[1].tip = Vec3(5.0, 0.0, 0.0);
    for (int j = 2; j <= 3; ++j) {
      const double f = (j - 1) / 2.0;
      pts[j].tip = arc.at(f), pts[j].arc = 0, pts[j].arc_f = f;
    }
    pts[4].tip = Vec3(-3.0, 5.0, 0.0);
    for (auto& p : pts) p.feed_mm_s = 10.0;
    paths.push_back(*make_path(std::move(pts), {arc}));
  }
  for (std::size_t which = 0; which < paths.size(); ++which) {
    const Path& path = paths[which];
    const Queries q = walk_along(path, rng, which == 3 ? 0.02 : 0.1);
    const std::size_t n = q.x.size();
    ASSERT_GT(n, 200U);
    std::vector<double> x(n), y(n), z(n), s(n), d2(n);
    std::vector<std::size_t> seg(n);
    std::size_t hint_block = 1, hint_one = 1;
    // In blocks of 256 (the simulator's) and a ragged last one.
    for (std::size_t first = 0; first < n; first += 256) {
      const std::size_t m = std::min<std::size_t>(256, n - first);
      closest_points(
          path,
          ClosestQueries{&q.x[first], &q.y[first], &q.z[first], &q.lo[first], &q.hi[first], m},
          hint_block,
          ClosestColumns{&x[first], &y[first], &z[first], &s[first], &d2[first], &seg[first]});
    }
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 p(q.x[i], q.y[i], q.z[i]);
      const ClosestPoint c = closest_point(path, p, q.lo[i], q.hi[i], hint_one);
      ASSERT_TRUE(same(x[i], c.point.x()) && same(y[i], c.point.y()) && same(z[i], c.point.z()))
          << "path " << which << " query " << i;
      ASSERT_TRUE(same(s[i], c.s_mm)) << "path " << which << " query " << i;
      ASSERT_TRUE(same(std::sqrt(d2[i]), c.distance_mm)) << "path " << which << " query " << i;
      ASSERT_EQ(seg[i], c.segment) << "path " << which << " query " << i;
      if (which != 3 && std::isfinite(p.x())) {  // (the brute force knows straight segments)
        ASSERT_NEAR(std::sqrt(d2[i]), brute_force(path, p, std::max(0.0, q.lo[i]), q.hi[i]), 1e-12)
            << "path " << which << " query " << i;
      }
    }
    EXPECT_EQ(hint_block, hint_one);
  }
}

TEST(ClosestPoint, MakePathBuildsTheSearchDataThatBuildSegmentBoxesBuilds) {
  // make_path builds the runs and boxes in its own pass over the points (no arcs); they must
  // be what build_segment_boxes builds from the finished path, element for element.
  std::mt19937 rng(7);
  for (const Path& made : {fine_path(rng, 3001), folded_path(rng, 1234, 0.2),
                           folded_path(rng, 9, 0.5), folded_path(rng, 2, 1.0)}) {
    Path rebuilt = made;
    build_segment_boxes(rebuilt);
    const SegmentBoxes &a = made.boxes, &b = rebuilt.boxes;
    ASSERT_EQ(a.segments, b.segments);
    ASSERT_EQ(a.run_of, b.run_of);
    ASSERT_EQ(a.runs.size(), b.runs.size());
    for (std::size_t r = 0; r < a.runs.size(); ++r) {
      EXPECT_EQ(a.runs[r].first, b.runs[r].first);
      EXPECT_EQ(a.runs[r].last, b.runs[r].last);
      EXPECT_EQ(a.runs[r].e, b.runs[r].e);
      EXPECT_EQ(a.runs[r].bulge, b.runs[r].bulge);
    }
    ASSERT_EQ(a.levels.size(), b.levels.size());
    for (std::size_t l = 0; l < a.levels.size(); ++l) {
      ASSERT_EQ(a.levels[l].size(), b.levels[l].size());
      for (std::size_t i = 0; i < a.levels[l].size(); ++i) {
        EXPECT_EQ(a.levels[l][i].lo, b.levels[l][i].lo);
        EXPECT_EQ(a.levels[l][i].hi, b.levels[l][i].hi);
      }
    }
  }
}
