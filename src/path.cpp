#include "rotsync/path.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <fmt/format.h>

namespace rotsync {
namespace {

std::string where(const PathPoint& p, std::size_t i) {
  if (p.source_line > 0) return fmt::format("path point {} (line {})", i, p.source_line);
  return fmt::format("path point {}", i);
}

bool finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

Result<Path> make_path(std::vector<PathPoint> points) {
  if (points.size() < 2) {
    return fail(ErrorCode::InvalidArgument, "a path needs at least 2 points");
  }
  const bool with_rotary = points.front().rotary.has_value();
  Path path;
  path.s_mm.reserve(points.size());
  double s = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    PathPoint& p = points[i];
    if (!finite(p.tip)) return fail(ErrorCode::InvalidArgument, where(p, i) + ": tool tip is not finite");
    if (!finite(p.orientation) || std::abs(p.orientation.norm() - 1.0) > 1e-6) {
      return fail(ErrorCode::InvalidArgument,
                  where(p, i) + ": tool orientation must be a finite unit vector");
    }
    p.orientation.normalize();
    if (p.rotary.has_value() != with_rotary) {
      return fail(ErrorCode::InvalidArgument,
                  where(p, i) + ": rotary angles must be given on every point or on none");
    }
    if (p.rotary && !(std::isfinite((*p.rotary)[0]) && std::isfinite((*p.rotary)[1]))) {
      return fail(ErrorCode::InvalidArgument, where(p, i) + ": rotary angle is not finite");
    }
    if (i > 0) {
      if (!(p.feed_mm_s > 0.0) || !std::isfinite(p.feed_mm_s)) {
        return fail(ErrorCode::InvalidArgument,
                    where(p, i) + fmt::format(": feed must be > 0 mm/min (got {} mm/min)",
                                              p.feed_mm_s * 60.0));
      }
      s += (p.tip - points[i - 1].tip).norm();
    }
    path.s_mm.push_back(s);
  }
  path.points = std::move(points);
  build_segment_boxes(path);
  return path;
}

namespace {

/// Move `hint` to the segment [hint-1, hint] that holds s (O(1) when it already does).
std::size_t locate(const Path& path, double s, std::size_t hint) {
  const std::size_t n = path.points.size();
  std::size_t k = std::clamp<std::size_t>(hint, 1, n - 1);
  while (k + 1 < n && s > path.s_mm[k]) ++k;
  while (k > 1 && s < path.s_mm[k - 1]) --k;
  return k;
}

}  // namespace

PathPosition position_at(const Path& path, double s_mm, std::size_t& hint) {
  const double s = std::clamp(s_mm, 0.0, path.length_mm());
  const std::size_t k = locate(path, s, hint);
  hint = k;
  const double s0 = path.s_mm[k - 1], len = path.s_mm[k] - s0;
  // Zero-length segments (legal) take the end point: no division by zero.
  return {k, len > 0.0 ? std::clamp((s - s0) / len, 0.0, 1.0) : 1.0};
}

PathSample evaluate(const Path& path, double s_mm, std::size_t& hint) {
  const PathPosition q = position_at(path, s_mm, hint);
  const PathPoint& a = path.points[q.segment - 1];
  const PathPoint& b = path.points[q.segment];
  PathSample out;
  out.segment = q.segment;
  out.tip = tip_at(path, q);
  if (a.orientation == b.orientation) {
    out.orientation = a.orientation;
  } else {
    const Vec3 o = a.orientation + q.u * (b.orientation - a.orientation);
    const double on = o.norm();
    out.orientation = on > 1e-12 ? Vec3(o / on) : b.orientation;
  }
  if (a.rotary) out.rotary = rotary_at(path, q);
  return out;
}

namespace {

using Box = SegmentBoxes::Box;

Box box_of(const Vec3& a, const Vec3& b) {
  Box x;
  for (int i = 0; i < 3; ++i) x.lo[i] = std::min(a[i], b[i]), x.hi[i] = std::max(a[i], b[i]);
  return x;
}

Box merge(const Box& a, const Box& b) {
  Box x;
  for (int i = 0; i < 3; ++i) x.lo[i] = std::min(a.lo[i], b.lo[i]), x.hi[i] = std::max(a.hi[i], b.hi[i]);
  return x;
}

double dist2(const Box& x, const Vec3& p) {
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double d = std::max({x.lo[i] - p[i], 0.0, p[i] - x.hi[i]});
    d2 += d * d;
  }
  return d2;
}

/// The search of one closest_point call: segments are leaves j = k - 1 of the hierarchy;
/// leaf j spans path lengths [s_mm[j], s_mm[j + 1]]. The range is tested by path length, so
/// no search for its first and last segment is needed.
struct Search {
  const Path& path;
  const Vec3& p;
  double lo, hi;  ///< path-length range: leaves with s_mm[j + 1] >= lo and s_mm[j] <= hi
  std::size_t m;  ///< number of segments
  double best_d2 = std::numeric_limits<double>::infinity();
  std::size_t best_k = 0;
  double best_u = 0.0;

  /// Squared distance of p to segment k; keeps it if it is the best so far.
  double visit(std::size_t k) {
    const Vec3& a = path.points[k - 1].tip;
    const Vec3 ab = path.points[k].tip - a;
    const double len = path.s_mm[k] - path.s_mm[k - 1];
    const double u = len > 0.0 ? std::clamp((p - a).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
    const double d2 = (p - (a + u * ab)).squaredNorm();
    if (d2 < best_d2) best_d2 = d2, best_k = k, best_u = u;
    return d2;
  }

  [[nodiscard]] bool in_range(std::size_t k) const {
    return k >= 1 && k <= m && path.s_mm[k] >= lo && path.s_mm[k - 1] <= hi;
  }

  /// Visit the leaves under node i of exponent e (it spans 2^e leaves) nearer than the best.
  void descend(std::size_t e, std::size_t i) {
    const std::size_t first = i << e;
    if (first >= m) return;
    const std::size_t last = std::min(((i + 1) << e) - 1, m - 1);
    if (path.s_mm[last + 1] < lo || path.s_mm[first] > hi) return;
    if (e == 0) {
      visit(i + 1);
      return;
    }
    if (!(dist2(path.boxes.levels[e - 1][i], p) < best_d2)) return;
    descend(e - 1, 2 * i);
    descend(e - 1, 2 * i + 1);
  }

  /// Visit, as `descend`, the leaves a..b (inclusive) through the canonical nodes covering
  /// them (at most two per exponent), from the bottom up: the nodes next to a and b first.
  void range(std::size_t a, std::size_t b) {
    std::size_t l = a, r = b + 1;  // half-open at exponent e
    for (std::size_t e = 0; l < r && e <= path.boxes.levels.size(); ++e, l >>= 1, r >>= 1) {
      if (l & 1U) descend(e, l++);
      if (r & 1U) descend(e, --r);
    }
  }
};

}  // namespace

void build_segment_boxes(Path& path) {
  SegmentBoxes& bx = path.boxes;
  bx.levels.clear();
  bx.run_of.clear();
  bx.runs.clear();
  const std::size_t m = path.points.size() < 2 ? 0 : path.points.size() - 1;
  bx.segments = 0;
  if (m < 1 || m >= std::numeric_limits<std::uint32_t>::max()) return;
  // Monotone runs: a run starts at a segment of nonzero length (its direction is e) and
  // takes the following segments while each advances along e by at least a quarter of its
  // length (zero-length segments always join).
  bx.run_of.resize(m);
  for (std::size_t k = 1; k <= m;) {
    SegmentBoxes::Run r;
    r.first = k;
    Vec3 e = Vec3::Zero();
    for (; k <= m; ++k) {
      const Vec3 d = path.points[k].tip - path.points[k - 1].tip;
      const double len = d.norm();
      if (len > 0.0) {
        if (e.isZero()) {
          e = d / len;
        } else if (!(d.dot(e) >= 0.25 * len)) {
          break;
        }
      }
      bx.run_of[k - 1] = static_cast<std::uint32_t>(bx.runs.size());
    }
    r.last = k - 1;
    if (e.isZero()) e = Vec3::UnitX();  // only zero-length segments: any direction
    r.e = {e.x(), e.y(), e.z()};
    bx.runs.push_back(r);
  }
  bx.segments = m;
  if (m < 2) return;
  std::vector<Box> level((m + 1) / 2);
  for (std::size_t i = 0; i < level.size(); ++i) {
    const std::size_t a = 2 * i, b = std::min(2 * i + 2, m);
    Box x = box_of(path.points[a].tip, path.points[a + 1].tip);
    if (b > a + 1) x = merge(x, box_of(path.points[a + 1].tip, path.points[b].tip));
    level[i] = x;
  }
  bx.levels.push_back(std::move(level));
  while (bx.levels.back().size() > 1) {
    const std::vector<Box>& below = bx.levels.back();
    std::vector<Box> up((below.size() + 1) / 2);
    for (std::size_t i = 0; i < up.size(); ++i) {
      up[i] = 2 * i + 1 < below.size() ? merge(below[2 * i], below[2 * i + 1]) : below[2 * i];
    }
    bx.levels.push_back(std::move(up));
  }
}

ClosestPoint closest_point(const Path& path, const Vec3& p, double s_lo_mm, double s_hi_mm,
                           std::size_t& hint) {
  const std::size_t m = path.points.size() - 1;
  Search sr{path, p, std::max(0.0, s_lo_mm), s_hi_mm, m};
  // Start from the previous answer, moved into the range.
  std::size_t k = std::clamp<std::size_t>(hint, 1, m);
  while (k < m && path.s_mm[k] < sr.lo) ++k;
  while (k > 1 && path.s_mm[k - 1] > sr.hi) --k;
  const SegmentBoxes& bx = path.boxes;
  if (bx.segments == m && m >= 1) {
    // 1. The run of the start segment: along it the tip's coordinate c = x·e is monotone, and
    //    |p·e − c| bounds the distance from p, so only segments whose c-interval comes within
    //    the best distance d of p·e can hold a nearer point: walk out from k until one lies
    //    beyond, both ways (the margin covers the rounding of c and of the distances).
    const SegmentBoxes::Run& run = bx.runs[bx.run_of[k - 1]];
    const Vec3 e(run.e[0], run.e[1], run.e[2]);
    const double pe = p.dot(e);
    const double margin =
        1e-10 * (1.0 + p.cwiseAbs().maxCoeff() + path.points[k].tip.cwiseAbs().maxCoeff());
    const auto c = [&](std::size_t i) { return path.points[i].tip.dot(e); };
    double band = std::sqrt(sr.visit(k)) + margin;
    for (std::size_t j = k + 1; j <= run.last && sr.in_range(j) && c(j - 1) < pe + band; ++j) {
      sr.visit(j);
      band = std::sqrt(sr.best_d2) + margin;
    }
    for (std::size_t j = k - 1; j >= run.first && sr.in_range(j) && c(j) > pe - band; --j) {
      sr.visit(j);
      band = std::sqrt(sr.best_d2) + margin;
    }
    // 2. Beyond the run, where the range reaches there: the box hierarchy over the segments
    //    before run.first and after run.last (their canonical nodes, nearest first, each
    //    entered only if its box is nearer than the best and it overlaps the range).
    if (run.first > 1 && sr.in_range(run.first - 1)) sr.range(0, run.first - 2);
    if (run.last < m && sr.in_range(run.last + 1)) sr.range(run.last, m - 1);
  } else {
    for (std::size_t q = 1; q <= m; ++q) {
      if (sr.in_range(q)) sr.visit(q);  // no search data: plain scan
    }
  }
  hint = sr.best_k;
  const std::size_t kb = sr.best_k;
  const Vec3& a = path.points[kb - 1].tip;
  const double len = path.s_mm[kb] - path.s_mm[kb - 1];
  ClosestPoint best;
  best.point = a + sr.best_u * (path.points[kb].tip - a);
  best.s_mm = path.s_mm[kb - 1] + sr.best_u * len;
  best.distance_mm = std::sqrt(sr.best_d2);
  best.segment = kb;
  return best;
}

double max_feed_mm_s(const Path& path) {
  double f = 0.0, any = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    any = std::max(any, path.points[i].feed_mm_s);
    if (path.points[i].motion == Motion::Feed) f = std::max(f, path.points[i].feed_mm_s);
  }
  return f > 0.0 ? f : any;
}

}  // namespace rotsync
