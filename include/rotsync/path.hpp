#pragma once
/// \file path.hpp
/// The Path: what every stage exchanges. A sequence of WCS tool-tip positions with tool
/// orientations, optional programmed rotary angles and a feed per segment; a segment is
/// straight, or lies on a circular or helical arc (`PathArc`, an NC arc block), where
/// `tip_at`, `evaluate` and `closest_point` follow the arc exactly and the vertices are the
/// arc's tessellation for consumers that need a polyline (docs/arcs.md).

#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/types.hpp"

namespace rotsync {

/// How the segment that ends at a point is travelled.
enum class Motion : std::uint8_t { Feed, Rapid };

/// Programmed rotary angles [R1, R2], rad, or none: the interface of
/// `std::optional<std::array<double, 2>>` (to and from which it converts) in 16 bytes instead
/// of 24. None is held as a signalling NaN of its own payload in R1, told by its bits: no
/// arithmetic yields it (operations on NaNs give quiet ones), so every value, a NaN
/// included, is held as given.
class OptionalRotary {
 public:
  using value_type = std::array<double, 2>;

  constexpr OptionalRotary() noexcept = default;
  constexpr OptionalRotary(std::nullopt_t) noexcept {}               // NOLINT: as std::optional
  constexpr OptionalRotary(const value_type& v) noexcept : v_(v) {}  // NOLINT
  constexpr OptionalRotary(const std::optional<value_type>& o) noexcept {  // NOLINT
    if (o) v_ = *o;
  }
  constexpr operator std::optional<value_type>() const {  // NOLINT: as std::optional
    if (!has_value()) return std::nullopt;
    return v_;
  }

  [[nodiscard]] constexpr bool has_value() const noexcept {
    return std::bit_cast<std::uint64_t>(v_[0]) != k_none_bits;
  }
  constexpr explicit operator bool() const noexcept { return has_value(); }
  constexpr const value_type& operator*() const noexcept { return v_; }
  constexpr value_type& operator*() noexcept { return v_; }
  constexpr const value_type* operator->() const noexcept { return &v_; }
  constexpr value_type* operator->() noexcept { return &v_; }
  [[nodiscard]] const value_type& value() const {
    if (!has_value()) throw std::bad_optional_access();
    return v_;
  }
  [[nodiscard]] constexpr value_type value_or(const value_type& d) const {
    return has_value() ? v_ : d;
  }
  constexpr value_type& emplace(const value_type& v) noexcept { return v_ = v; }
  constexpr void reset() noexcept { v_ = none(); }

  friend constexpr bool operator==(const OptionalRotary& a, const OptionalRotary& b) {
    return a.has_value() == b.has_value() && (!a.has_value() || a.v_ == b.v_);
  }
  friend constexpr bool operator==(const OptionalRotary& a, std::nullopt_t) {
    return !a.has_value();
  }

 private:
  static constexpr std::uint64_t k_none_bits = 0x7FF4'0000'0052'0752ULL;  // signalling NaN
  static constexpr value_type none() { return {std::bit_cast<double>(k_none_bits), 0.0}; }
  value_type v_ = none();
};

/// A circular or helical arc of the tool tip (one NC arc block), WCS. The point at fraction
/// f in [0, 1] is centre + radius (cos(f sweep) e1 + sin(f sweep) e2) + f rise n, with the
/// axis n = e1 x e2 (e1, e2 orthonormal, sweep > 0 turns from e1 towards e2): a helix of
/// constant pitch, whose length hypot(radius sweep, rise) grows linearly with f.
struct PathArc {
  Vec3 centre = Vec3::Zero();  ///< centre at the start, mm
  Vec3 e1 = Vec3::UnitX();     ///< unit vector from the centre to the start point
  Vec3 e2 = Vec3::UnitY();     ///< unit, orthogonal to e1, in the arc's plane
  double radius = 0.0;         ///< mm, > 0
  double sweep = 0.0;          ///< signed angle, rad (nonzero)
  double rise = 0.0;           ///< mm along n over the whole arc (helix), 0 for a plane arc
  /// Set by make_path: the arc's last point minus at(1) (a programmed end point off the
  /// circle within the control's tolerance); the arc's last segment absorbs it linearly.
  Vec3 end_offset = Vec3::Zero();

  [[nodiscard]] Vec3 normal() const { return e1.cross(e2); }
  [[nodiscard]] double length_mm() const { return std::hypot(radius * sweep, rise); }
  /// The point at fraction f of the arc (without end_offset).
  [[nodiscard]] Vec3 at(double f) const {
    const double a = f * sweep;
    return centre + radius * (std::cos(a) * e1 + std::sin(a) * e2) + (f * rise) * normal();
  }
};

/// One vertex of a Path. The fields `feed_mm_s`, `motion` and `source_line` describe the
/// straight segment that arrives at this point (they are ignored on the first point).
/// 104 bytes (a path of 10^6 points is read and written several times as it is built: its
/// size is much of the time), the 8-byte fields first.
struct PathPoint {
  Vec3 tip = Vec3::Zero();           ///< tool tip, WCS, mm
  Vec3 orientation = Vec3::UnitZ();  ///< unit tool vector, tip -> spindle, WCS
  OptionalRotary rotary;             ///< programmed [R1, R2], rad, if given
  double feed_mm_s = 0.0;            ///< tool-tip feed on the arriving segment
  /// Standstill at this point after arriving, s (NC dwell G4). 0 = none.
  double dwell_s = 0.0;
  /// The fraction of `Path::arcs[arc]` at this point, in [0, 1] (see `arc`).
  double arc_f = 1.0;
  int source_line = 0;    ///< NC line (1-based), 0 if not from a file
  int block_number = -1;  ///< N number of that NC block, -1 if none
  /// The arriving segment lies on `Path::arcs[arc]` (-1: straight), from the previous
  /// point's `arc_f` (0 if that point is not on the same arc) to `arc_f` here.
  std::int32_t arc = -1;
  Motion motion = Motion::Feed;
  /// After arriving (and any dwell), stand still until the smoothed axes have settled (the
  /// interpolator's `exact_stop_s`, the filters' span in `simulate`) before the next
  /// segment, as controls do at the end of a rapid move.
  bool exact_stop = false;
};

/// Search data of `closest_point`, built by `make_path` (docs/fine-segments.md).
/// - Runs: maximal runs of consecutive segments that all advance along one unit direction
///   `e` (each segment's direction has a component >= 1/4 along it, zero-length segments
///   join any run). Along a run the coordinate p·e of the tip is monotone, so a query only
///   has to test the segments whose e-interval lies within the best distance so far of the
///   query's: a few segments around the previous answer, whatever the segmentation.
/// - Boxes: axis-aligned boxes of the tool tip over runs of consecutive segments, a complete
///   binary hierarchy over segment indices (level 0 holds runs of 8 segments, level L runs
///   of 2^(L+3) segments; below level 0 the search tests the segments themselves), searched
///   for the parts of the window outside the run.
/// Arc segments count by their chords, their boxes grown by how far the arc leaves the
/// chord (its bulge), and the run's band by the largest bulge in it.
/// About 16 bytes per segment in all (12 of boxes over every level, 4 of run index).
struct SegmentBoxes {
  struct Box {
    std::array<double, 3> lo, hi;
  };
  /// A monotone run: segments first..last (1-based, arriving point) advance along e.
  struct Run {
    std::size_t first = 1, last = 1;
    std::array<double, 3> e{};
    double bulge = 0.0;  ///< the most an arc segment of the run leaves its chord, mm
  };
  std::vector<std::vector<Box>> levels;
  std::vector<std::uint32_t> run_of;  ///< run index of segment k at [k - 1]
  std::vector<Run> runs;
  std::size_t segments = 0;  ///< number of segments the data was built for
};

/// A validated path. Build it with `make_path`; the cumulative path length `s_mm[i]` of
/// every point is Eq. 15 of the paper (sum of segment lengths of the tool tip).
struct Path {
  std::vector<PathPoint> points;
  std::vector<PathArc> arcs;  ///< the arcs that segments lie on (PathPoint::arc)
  std::vector<double> s_mm;   ///< cumulative tool-tip path length at each point, mm
  SegmentBoxes boxes;         ///< search hierarchy of `closest_point` (rebuilt by make_path)

  [[nodiscard]] double length_mm() const noexcept { return s_mm.empty() ? 0.0 : s_mm.back(); }
  [[nodiscard]] std::size_t size() const noexcept { return points.size(); }
};

/// Validate points (finite values, unit orientations within 1e-6, feed > 0 on every
/// segment, rotary angles given on all points or none) and arcs (finite, radius > 0,
/// orthonormal e1 e2, the fractions of each arc's points increasing, every point on its arc
/// within 1e-9 of the arc's size but the arc's last, which may be off by 1e-3 of the radius
/// or 0.01 mm: `end_offset`), and compute cumulative lengths (an arc segment's is its part
/// of the arc's length).
/// \return ErrorCode::InvalidArgument naming the point index (or NC line) on failure.
[[nodiscard]] Result<Path> make_path(std::vector<PathPoint> points, std::vector<PathArc> arcs = {});

/// (Re)build `path.boxes` from the points; make_path does it. Call it after changing the
/// tips of a path's points, or closest_point falls back to scanning the range.
void build_segment_boxes(Path& path);

/// A pose on the path at path length s.
struct PathSample {
  Vec3 tip = Vec3::Zero();
  Vec3 orientation = Vec3::UnitZ();
  std::optional<std::array<double, 2>> rotary;
  std::size_t segment = 0;  ///< index of the arriving point of the segment holding s (>= 1)
};

/// Where a path length falls on the path: the segment holding it and the fraction along it.
struct PathPosition {
  std::size_t segment = 1;  ///< index of the arriving point of the segment (>= 1)
  double u = 0.0;           ///< fraction of the segment's length, [0, 1]
};

/// Position of path length s (clamped to [0, length]); zero-length segments give u = 1.
/// `hint` as for `evaluate`.
[[nodiscard]] PathPosition position_at(const Path& path, double s_mm, std::size_t& hint);

/// Tool tip at a position on an arc segment (the exact arc).
[[nodiscard]] Vec3 arc_tip_at(const Path& path, const PathPosition& q);

/// Fractions [f0, f1] of its arc that arc segment k spans.
[[nodiscard]] inline std::array<double, 2> arc_fractions(const Path& path, std::size_t k) {
  const PathPoint& a = path.points[k - 1];
  const PathPoint& b = path.points[k];
  return {a.arc == b.arc ? a.arc_f : 0.0, b.arc_f};
}

/// Tool tip at a position: linear along a straight segment, on the arc along an arc segment.
[[nodiscard]] inline Vec3 tip_at(const Path& path, const PathPosition& q) {
  if (path.points[q.segment].arc >= 0) [[unlikely]]
    return arc_tip_at(path, q);
  const Vec3& a = path.points[q.segment - 1].tip;
  return a + q.u * (path.points[q.segment].tip - a);
}

/// Programmed rotary angles at a position (linear along the segment); the path must have
/// them (`points.front().rotary`).
[[nodiscard]] inline std::array<double, 2> rotary_at(const Path& path, const PathPosition& q) {
  const std::array<double, 2>& a = *path.points[q.segment - 1].rotary;
  const std::array<double, 2>& b = *path.points[q.segment].rotary;
  return {a[0] + q.u * (b[0] - a[0]), a[1] + q.u * (b[1] - a[1])};
}

/// Evaluate the path at s (clamped to [0, length]). Position (on an arc segment: the arc)
/// and rotary angles are linear in s within a segment; the orientation is interpolated
/// component-wise (I, J, K as in §4.4 of the paper) and normalised. `hint` is a segment index from
/// a previous call (searching starts there, so monotone sweeps are O(1) amortised); it is updated.
[[nodiscard]] PathSample evaluate(const Path& path, double s_mm, std::size_t& hint);

/// Closest point of the path to `p`, searched over segments overlapping [s_lo, s_hi] (on an
/// arc segment the nearest point of the arc: closed form on a plane arc, a safeguarded
/// Newton search on a helix).
/// `hint` is the segment of a previous answer (updated): the search starts there and tests
/// the neighbour segments of its monotone run (SegmentBoxes) whose coordinate along the run
/// lies within the best distance so far; where the range reaches beyond that run, the
/// `boxes` hierarchy is searched there, visiting only the runs of segments whose box is
/// nearer than the best so far. The answer is the exact minimum over the range; a path that
/// keeps close to the previous answer costs a few segment tests per call (O(1)), whatever
/// the segmentation. A `p` so far that its squared distances overflow (beyond about 1e154 mm),
/// or not finite, gets the first point of the start segment at distance +inf: callers bound
/// their points first (`analyze_log` refuses tips beyond k_max_log_tip_mm).
struct ClosestPoint {
  Vec3 point = Vec3::Zero();
  double s_mm = 0.0;
  double distance_mm = 0.0;
  std::size_t segment = 1;  ///< index of the arriving point of the segment holding the point
};
[[nodiscard]] ClosestPoint closest_point(const Path& path, const Vec3& p, double s_lo_mm,
                                         double s_hi_mm, std::size_t& hint);

/// Queries of `closest_points`: n points, each with its own range [s_lo, s_hi], as columns.
struct ClosestQueries {
  const double* x = nullptr;
  const double* y = nullptr;
  const double* z = nullptr;
  const double* s_lo_mm = nullptr;
  const double* s_hi_mm = nullptr;
  std::size_t n = 0;
};
/// Where `closest_points` writes its answers, element i for query i.
struct ClosestColumns {
  double* x = nullptr;  ///< the closest point
  double* y = nullptr;
  double* z = nullptr;
  double* s_mm = nullptr;          ///< its path length
  double* d2 = nullptr;            ///< its squared distance (distance_mm = std::sqrt(d2))
  std::size_t* segment = nullptr;  ///< its segment
};
/// closest_point of each query in turn, the hint carried from one to the next: answer i is
/// what closest_point(path, p_i, s_lo_i, s_hi_i, hint) returns after queries 0..i-1, bit for
/// bit, its distance as the square whose root closest_point returns. One call per block of
/// queries (the simulator's 256 cycles) keeps the common case, a point near a straight run,
/// in one loop.
void closest_points(const Path& path, const ClosestQueries& in, std::size_t& hint,
                    const ClosestColumns& out);

/// Highest programmed feed of the path's feed segments (of all segments if none is a feed),
/// mm/s: the feed at which constant-acceleration stages are resolved.
[[nodiscard]] double max_feed_mm_s(const Path& path);

}  // namespace rotsync
