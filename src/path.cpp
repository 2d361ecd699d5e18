#include "rotsync/path.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "rotsync/path_storage.hpp"

#ifdef __linux__
#include <sys/mman.h>
#endif

namespace rotsync {

void advise_huge_pages([[maybe_unused]] const void* data, [[maybe_unused]] std::size_t bytes) {
#ifdef __linux__
  constexpr std::size_t k_huge = std::size_t{2} << 20;
  if (bytes < 2 * k_huge) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t lo = (begin + k_huge - 1) & ~(k_huge - 1);
  const std::uintptr_t hi = (begin + bytes) & ~(k_huge - 1);
  if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
}

namespace {

/// `SegmentBoxes::levels[0]` holds boxes over 2^k_first_exponent segments: below them a
/// search tests the segments (6 bytes of boxes per segment in all, not 48 as from pairs).
constexpr std::size_t k_first_exponent = 3;

/// `v` with room for n elements (at least), huge pages asked for.
template <class T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

std::string where(const PathPoint& p, std::size_t i) {
  if (p.source_line > 0) return fmt::format("path point {} (line {})", i, p.source_line);
  return fmt::format("path point {}", i);
}

bool finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

namespace {

/// How far from its arc a point may lie: 1e-9 of the arc's size (rounding of the frames
/// the reader maps an arc through).
double on_arc_tol(const PathArc& a) {
  return 1e-9 * (1.0 + a.centre.cwiseAbs().maxCoeff() + a.radius + std::abs(a.rise));
}

Result<void> check_arc(const PathArc& a, std::size_t j) {
  const auto bad = [&](const char* what) {
    return fail(ErrorCode::InvalidArgument, fmt::format("path arc {}: {}", j, what));
  };
  if (!finite(a.centre) || !finite(a.e1) || !finite(a.e2) || !std::isfinite(a.sweep) ||
      !std::isfinite(a.rise)) {
    return bad("centre, axes, sweep and rise must be finite");
  }
  if (!(a.radius > 0.0 && a.radius <= 1e7)) return bad("radius must be in (0, 1e7] mm");
  if (std::abs(a.e1.norm() - 1.0) > 1e-9 || std::abs(a.e2.norm() - 1.0) > 1e-9 ||
      std::abs(a.e1.dot(a.e2)) > 1e-9) {
    return bad("e1 and e2 must be orthonormal");
  }
  if (!(std::abs(a.sweep) > 0.0 && std::abs(a.sweep) <= 2e6 * k_pi)) {
    return bad("sweep must be nonzero and at most 1e6 turns");
  }
  return {};
}

/// Check point i of an arc segment against its arc (the arc's last point may be off:
/// end_offset) and the start of the segment where it is not an earlier point of the arc.
Result<void> check_on_arc(std::vector<PathPoint>& points, std::vector<PathArc>& arcs,
                          std::size_t i) {
  PathPoint& b = points[i];
  if (b.arc < 0 || static_cast<std::size_t>(b.arc) >= arcs.size()) {
    return fail(ErrorCode::InvalidArgument,
                where(b, i) + fmt::format(": arc index {} is not one of the path's {} arcs", b.arc,
                                          arcs.size()));
  }
  PathArc& arc = arcs[static_cast<std::size_t>(b.arc)];
  const PathPoint& a = points[i - 1];
  const double f0 = a.arc == b.arc ? a.arc_f : 0.0;
  if (!(b.arc_f >= f0 && b.arc_f <= 1.0)) {
    return fail(ErrorCode::InvalidArgument,
                where(b, i) + fmt::format(": arc fraction {} must be in [{}, 1] (the previous "
                                          "point's on the arc)",
                                          b.arc_f, f0));
  }
  const double tol = on_arc_tol(arc);
  if ((a.arc != b.arc || i == 1) && !((a.tip - arc.at(f0)).norm() <= tol)) {
    return fail(ErrorCode::InvalidArgument,
                where(a, i - 1) + fmt::format(": the start of arc {} is {:.3g} mm off the arc",
                                              b.arc, (a.tip - arc.at(f0)).norm()));
  }
  const Vec3 off = b.tip - arc.at(b.arc_f);
  if (b.arc_f == 1.0) {
    if (!(off.norm() <= std::max(0.01, 1e-3 * arc.radius))) {
      return fail(ErrorCode::InvalidArgument,
                  where(b, i) + fmt::format(": the end of arc {} is {:.3g} mm off the arc "
                                            "(at most 0.01 mm or 1e-3 of the radius)",
                                            b.arc, off.norm()));
    }
    arc.end_offset = off;
  } else if (!(off.norm() <= tol)) {
    return fail(ErrorCode::InvalidArgument,
                where(b, i) + fmt::format(": {:.3g} mm off arc {}", off.norm(), b.arc));
  }
  return {};
}

}  // namespace

Vec3 arc_tip_at(const Path& path, const PathPosition& q) {
  const PathPoint& b = path.points[q.segment];
  if (q.u <= 0.0) return path.points[q.segment - 1].tip;
  if (q.u >= 1.0) return b.tip;
  const PathArc& arc = path.arcs[static_cast<std::size_t>(b.arc)];
  const auto [f0, f1] = arc_fractions(path, q.segment);
  Vec3 x = arc.at(f0 + q.u * (f1 - f0));
  if (f1 == 1.0) x += q.u * arc.end_offset;
  return x;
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

Box grown(Box x, double by) {
  for (int i = 0; i < 3; ++i) x.lo[i] -= by, x.hi[i] += by;
  return x;
}

Box merge(const Box& a, const Box& b) {
  Box x;
  for (int i = 0; i < 3; ++i)
    x.lo[i] = std::min(a.lo[i], b.lo[i]), x.hi[i] = std::max(a.hi[i], b.hi[i]);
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

/// The geometry of arc segment k: P(u) = c + r (cos θ e1 + sin θ e2) + z n + u δ with
/// θ = θ0 + u dθ, z = z0 + u dz, u in [0, 1] (δ: the arc's end offset on its last segment).
struct ArcPiece {
  Vec3 c, e1, e2, n, delta;
  double r, th0, dth, z0, dz;

  ArcPiece(const Path& path, std::size_t k) {
    const PathArc& a = path.arcs[static_cast<std::size_t>(path.points[k].arc)];
    const auto [f0, f1] = arc_fractions(path, k);
    c = a.centre, e1 = a.e1, e2 = a.e2, n = a.normal(), r = a.radius;
    th0 = f0 * a.sweep, dth = (f1 - f0) * a.sweep;
    z0 = f0 * a.rise, dz = (f1 - f0) * a.rise;
    delta = f1 == 1.0 ? a.end_offset : Vec3::Zero();
  }
  [[nodiscard]] bool plane() const { return dz == 0.0 && delta.isZero(); }
};

/// How far arc segment k may leave its chord: |P(u) − (A + u (B − A))| <= r ((1 − cos α) +
/// (α − sin α)), α = |dθ|/2 (the in-plane offset of a circle from its chord, parametrised
/// alike; the rise and the end offset are linear in u on both), and always <= 2r.
double arc_bulge(const Path& path, std::size_t k) {
  if (path.points[k].arc < 0) return 0.0;
  const ArcPiece g(path, k);
  const double al = 0.5 * std::abs(g.dth);
  const double b = al < 3.0 ? (1.0 - std::cos(al)) + (al - std::sin(al)) : 2.0;
  return g.r * std::min(2.0, b) + 1e-12 * (1.0 + g.c.cwiseAbs().maxCoeff() + g.r);
}

struct Near {
  double u = 0.0, d2 = 0.0;
};

/// The unclamped parameter of p's projection on straight segment k of length len > 0.
[[gnu::always_inline]] inline double projection(const PathPoint* pts, std::size_t k, const Vec3& p,
                                                double len) {
  const Vec3& a = pts[k - 1].tip;
  return (p - a).dot(pts[k].tip - a) / (len * len);
}

/// The nearest point of straight segment k for the projection parameter q: q clamped to
/// [0, 1], and its squared distance from p.
[[gnu::always_inline]] inline Near on_straight(const PathPoint* pts, std::size_t k, const Vec3& p,
                                               double q) {
  const Vec3& a = pts[k - 1].tip;
  const double u = std::clamp(q, 0.0, 1.0);
  return {u, (p - (a + u * (pts[k].tip - a))).squaredNorm()};
}

/// The band walk's margin (closest_point): more than the rounding of the coordinates along
/// a run's direction and of the distances, 1e-10 of the largest |coordinate| of p and of
/// the walk's start point `tip`, plus the run's arc bulge.
[[gnu::always_inline]] inline double band_margin(const Vec3& p, const Vec3& tip, double bulge) {
  const auto largest = [](const Vec3& v) {
    return std::max(std::max(std::abs(v.x()), std::abs(v.y())), std::abs(v.z()));
  };
  return 1e-10 * (1.0 + largest(p) + largest(tip)) + bulge;
}

/// Nearest point of a plane arc segment (closed form): in the arc's frame the query is at
/// height h above the plane and distance ρ from the axis, at angle φ from the start along
/// the sweep; d² = h² + (ρ − r)² + 4 r ρ sin²((t − φ)/2) at angle t, least at t = φ if the
/// segment reaches it, else at the end nearer in angle.
Near nearest_on_plane_arc(const ArcPiece& g, const Vec3& p) {
  const Vec3 d = p - g.c;
  const double sg = g.dth < 0.0 ? -1.0 : 1.0, span = std::abs(g.dth);
  const Vec3 u0 = std::cos(g.th0) * g.e1 + std::sin(g.th0) * g.e2;
  const Vec3 v0 = sg * (std::cos(g.th0) * g.e2 - std::sin(g.th0) * g.e1);
  const double x = d.dot(u0), y = d.dot(v0), h = d.dot(g.n) - g.z0;
  const double rho = std::hypot(x, y);
  double phi = rho > 0.0 ? std::atan2(y, x) : 0.0;
  if (phi < 0.0) phi += 2.0 * k_pi;
  double t = phi;
  if (!(phi <= span)) {
    // Outside the segment: the end nearer in angle (the start across 2π, or the end).
    t = (2.0 * k_pi - phi) < (phi - span) ? 0.0 : span;
  }
  const double sn = std::sin(0.5 * (t - phi));
  Near out;
  out.u = span > 0.0 ? t / span : 0.0;
  out.d2 = h * h + (rho - g.r) * (rho - g.r) + 4.0 * g.r * rho * sn * sn;
  return out;
}

/// Nearest point of a helical arc segment (or one with an end offset): g(u) = (P − p)·P'
/// is sampled at steps of at most 45° of turn; in each step where it turns from − to +
/// a Newton iteration, kept inside the bracket by bisection, finds the local minimum; the
/// least of those and of the two ends.
Near nearest_on_helix(const ArcPiece& g, const Vec3& p) {
  const Vec3 lin = g.dz * g.n + g.delta;  // dP/du of the rise and the offset
  const auto at = [&](double u, Vec3& P, Vec3& dP, Vec3& ddP) {
    const double th = g.th0 + u * g.dth, c = std::cos(th), s = std::sin(th);
    const Vec3 radial = c * g.e1 + s * g.e2;
    P = g.c + g.r * radial + (g.z0 + u * g.dz) * g.n + u * g.delta - p;
    dP = g.r * g.dth * (c * g.e2 - s * g.e1) + lin;
    ddP = -g.r * g.dth * g.dth * radial;
  };
  const auto deriv = [&](double u) {
    Vec3 P, dP, ddP;
    at(u, P, dP, ddP);
    return P.dot(dP);
  };
  const auto d2 = [&](double u) {
    Vec3 P, dP, ddP;
    at(u, P, dP, ddP);
    return P.squaredNorm();
  };
  Near best{0.0, d2(0.0)};
  if (const double e = d2(1.0); e < best.d2) best = {1.0, e};
  const int m = std::max(2, static_cast<int>(std::ceil(std::abs(g.dth) / (0.25 * k_pi))));
  double ua = 0.0, ga = deriv(0.0);
  for (int i = 1; i <= m; ++i) {
    const double ub = static_cast<double>(i) / m, gb = deriv(ub);
    if (ga < 0.0 && gb > 0.0) {
      double lo = ua, hi = ub, u = 0.5 * (ua + ub);
      for (int it = 0; it < 60 && hi - lo > 1e-15; ++it) {
        Vec3 P, dP, ddP;
        at(u, P, dP, ddP);
        const double gv = P.dot(dP), gd = dP.squaredNorm() + P.dot(ddP);
        if (gv == 0.0) break;  // at the root
        (gv < 0.0 ? lo : hi) = u;
        const double un = gd > 0.0 ? u - gv / gd : 0.5 * (lo + hi);
        if (un > lo && un < hi) {
          const bool settled = std::abs(un - u) <= 1e-15;
          u = un;
          if (settled) break;
        } else {
          u = 0.5 * (lo + hi);
        }
      }
      if (const double e = d2(u); e < best.d2) best = {u, e};
    }
    ua = ub, ga = gb;
  }
  return best;
}

/// The search of one closest_point call: segments are leaves j = k - 1 of the hierarchy;
/// leaf j spans path lengths [s_mm[j], s_mm[j + 1]]. The range is tested by path length, so
/// no search for its first and last segment is needed.
struct Search {
  static constexpr std::size_t k_first = k_first_exponent;
  const Path& path;
  const Vec3& p;
  double lo, hi;  ///< path-length range: leaves with s_mm[j + 1] >= lo and s_mm[j] <= hi
  std::size_t m;  ///< number of segments
  double best_d2 = std::numeric_limits<double>::infinity();
  std::size_t best_k = 0;
  double best_u = 0.0;
  std::size_t group = std::numeric_limits<std::size_t>::max();  ///< group_farther's last
  bool group_skip = false;

  /// Squared distance of p to segment k; keeps it if it is the best so far.
  double visit(std::size_t k) {
    if (path.points[k].arc >= 0) [[unlikely]] {
      const ArcPiece g(path, k);
      const Near q = g.plane() ? nearest_on_plane_arc(g, p) : nearest_on_helix(g, p);
      if (q.d2 < best_d2) best_d2 = q.d2, best_k = k, best_u = q.u;
      return q.d2;
    }
    const double len = path.s_mm[k] - path.s_mm[k - 1];
    const PathPoint* pts = path.points.data();
    const Near q = on_straight(pts, k, p, len > 0.0 ? projection(pts, k, p, len) : 0.0);
    if (q.d2 < best_d2) best_d2 = q.d2, best_k = k, best_u = q.u;
    return q.d2;
  }

  /// Whether no segment of k's level-0 group (2^k_first segments, their box) can be nearer
  /// than the best so far: the box, grown by 1e-10 of its coordinates' size (more than the
  /// rounding of a segment's computed distance, so that every skipped visit would have kept
  /// nothing), is no nearer. Decided as a walk enters the group (the best only shrinks).
  [[gnu::noinline]] bool group_farther(std::size_t k) {  // (off the walk's hot path)
    const std::size_t g = (k - 1) >> k_first;
    if (g != group) {
      const Box& x = path.boxes.levels[0][g];
      double size = p.cwiseAbs().maxCoeff();
      for (int i = 0; i < 3; ++i) size = std::max({size, std::abs(x.lo[i]), std::abs(x.hi[i])});
      group = g;
      group_skip = !(dist2(grown(x, 1e-10 * (1.0 + size)), p) < best_d2);
    }
    return group_skip;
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
    if (e >= k_first && !(dist2(path.boxes.levels[e - k_first][i], p) < best_d2)) return;
    descend(e - 1, 2 * i);
    descend(e - 1, 2 * i + 1);
  }

  /// Visit, as `descend`, the leaves a..b (inclusive) through the canonical nodes covering
  /// them (at most two per exponent), from the bottom up: the nodes next to a and b first.
  void range(std::size_t a, std::size_t b) {
    std::size_t l = a, r = b + 1;  // half-open at exponent e
    const std::size_t top = path.boxes.levels.size() + k_first - 1;
    for (std::size_t e = 0; l < r && e <= top; ++e, l >>= 1, r >>= 1) {
      if (l & 1U) descend(e, l++);
      if (r & 1U) descend(e, --r);
    }
  }
};

}  // namespace

namespace {

/// Builds `SegmentBoxes` segment by segment, in order of k, in one pass over the points: the
/// monotone runs, and the first level of boxes, a box over each 8 segments (the last over
/// the rest), each written once as it is appended (no clearing first), huge pages asked
/// for; `finish` adds the levels above. A run starts at a segment of nonzero length (its
/// direction is e) and takes the following segments while each advances along e by at
/// least a quarter of its length (zero-length segments always join).
class BoxBuilder {
 public:
  /// For m segments; false (nothing to build) where m < 1 or too many to index.
  BoxBuilder(SegmentBoxes& bx, std::size_t m) : bx_(bx), m_(m) {
    bx_.levels.clear();
    bx_.run_of.clear();
    bx_.runs.clear();
    bx_.segments = 0;
    ok_ = m >= 1 && m < std::numeric_limits<std::uint32_t>::max();
    if (!ok_) return;
    reserve_huge(level_, (m + k_span - 1) / k_span);
    reserve_huge(bx_.run_of, m);  // appended in order of k, once each
  }
  [[nodiscard]] bool ok() const { return ok_; }

  /// Segment k from a to b, of length len = (b - a).norm(), leaving its chord by `bulge`.
  [[gnu::always_inline]] void add(std::size_t k, const Vec3& a, const Vec3& b, double len,
                                  double bulge) {
    if (len > 0.0) {
      const Vec3 d = b - a;
      if (e_.isZero()) {
        e_ = d / len;
      } else if (!(d.dot(e_) >= 0.25 * len)) {
        close(k - 1);
        e_ = d / len;
      }
    }
    bx_.run_of.push_back(static_cast<std::uint32_t>(bx_.runs.size()));
    run_.bulge = std::max(run_.bulge, bulge);
    const Box x = grown(box_of(a, b), bulge);
    if ((k - 1) % k_span == 0) {
      if (k > 1) level_.push_back(open_);
      open_ = x;
    } else {
      open_ = merge(open_, x);
    }
  }

  void finish() {
    if (!ok_) return;
    level_.push_back(open_);
    close(m_);
    bx_.segments = m_;
    if (m_ < 2) return;
    const std::size_t boxes = level_.size();
    bx_.levels.reserve(std::bit_width(boxes) + 1);  // one level per halving, and the first
    bx_.levels.push_back(std::move(level_));
    while (bx_.levels.back().size() > 1) {
      const std::vector<Box>& below = bx_.levels.back();
      std::vector<Box> up;
      reserve_huge(up, (below.size() + 1) / 2);
      for (std::size_t i = 0; 2 * i < below.size(); ++i) {
        up.push_back(2 * i + 1 < below.size() ? merge(below[2 * i], below[2 * i + 1])
                                              : below[2 * i]);
      }
      bx_.levels.push_back(std::move(up));
    }
  }

 private:
  static constexpr std::size_t k_span = std::size_t{1} << k_first_exponent;

  /// The open run ends at segment `last`; the next opens after it.
  void close(std::size_t last) {
    run_.last = last;
    if (e_.isZero()) e_ = Vec3::UnitX();  // only zero-length segments: any direction
    run_.e = {e_.x(), e_.y(), e_.z()};
    bx_.runs.push_back(run_);
    run_ = SegmentBoxes::Run{};
    run_.first = last + 1;
    e_ = Vec3::Zero();
  }

  SegmentBoxes& bx_;
  std::size_t m_;
  bool ok_ = false;
  std::vector<Box> level_;
  Box open_{};               ///< the box of the group of segments being added (not yet in level_)
  SegmentBoxes::Run run_{};  ///< the open run (first = 1)
  Vec3 e_ = Vec3::Zero();    ///< its direction, zero until a segment of nonzero length
};

}  // namespace

void build_segment_boxes(Path& path) {
  const std::size_t m = path.points.size() < 2 ? 0 : path.points.size() - 1;
  BoxBuilder bb(path.boxes, m);
  if (!bb.ok()) return;
  for (std::size_t k = 1; k <= m; ++k) {
    const Vec3& a = path.points[k - 1].tip;
    const Vec3& b = path.points[k].tip;
    bb.add(k, a, b, (b - a).norm(), arc_bulge(path, k));
  }
  bb.finish();
}

void reserve_points(std::vector<PathPoint>& points, std::size_t n) { reserve_huge(points, n); }

// Built for AVX2 too (target_clones; "avx2" without FMA: the same bits).
[[gnu::target_clones("avx2", "default")]] Result<Path> make_path(std::vector<PathPoint> points,
                                                                 std::vector<PathArc> arcs) {
  if (points.size() < 2) {
    return fail(ErrorCode::InvalidArgument, "a path needs at least 2 points");
  }
  for (std::size_t j = 0; j < arcs.size(); ++j) {
    ROTSYNC_TRY(check_arc(arcs[j], j));
    arcs[j].end_offset = Vec3::Zero();
  }
  const bool with_rotary = points.front().rotary.has_value();
  Path path;
  reserve_huge(path.s_mm, points.size());
  // Without arcs, the search data is built in the same pass (the segment lengths are the
  // chords'); with arcs, after it, once every arc's end offset is known.
  BoxBuilder bb(path.boxes, arcs.empty() ? points.size() - 1 : 0);
  const bool boxes_here = bb.ok();
  double s = 0.0;
  const std::size_t n = points.size();
  for (std::size_t i = 0; i < n; ++i) {
    PathPoint& p = points[i];
    if (!finite(p.tip))
      return fail(ErrorCode::InvalidArgument, where(p, i) + ": tool tip is not finite");
    // (As Eigen's normalize(): divided by the norm; already unit, unchanged and not written.)
    const double on = p.orientation.norm();
    if (!finite(p.orientation) || std::abs(on - 1.0) > 1e-6) {
      return fail(ErrorCode::InvalidArgument,
                  where(p, i) + ": tool orientation must be a finite unit vector");
    }
    if (on != 1.0) p.orientation /= on;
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
      if (p.arc >= 0) {
        ROTSYNC_TRY(check_on_arc(points, arcs, i));
        const PathArc& arc = arcs[static_cast<std::size_t>(p.arc)];
        const double f0 = points[i - 1].arc == p.arc ? points[i - 1].arc_f : 0.0;
        s += (p.arc_f - f0) * arc.length_mm();
      } else {
        const double len = (p.tip - points[i - 1].tip).norm();
        s += len;
        if (boxes_here) bb.add(i, points[i - 1].tip, p.tip, len, 0.0);
      }
    }
    path.s_mm.push_back(s);
  }
  path.points = std::move(points);
  path.arcs = std::move(arcs);
  if (boxes_here) {
    bb.finish();
  } else {
    build_segment_boxes(path);
  }
  return path;
}

namespace {

/// An answer of the closest-point search: `point` (tip_at u on segment k), at squared
/// distance d2 from the query.
struct Found {
  std::size_t k = 1;
  double u = 0.0, d2 = 0.0;
  Vec3 point = Vec3::Zero();
};

/// The path length of an answer: its fraction u of segment k (s: the path's `s_mm`).
[[gnu::always_inline]] inline double path_length_of(const double* s, const Found& f) {
  return s[f.k - 1] + f.u * (s[f.k] - s[f.k - 1]);
}

/// closest_point's answer from the search's.
[[gnu::always_inline]] inline ClosestPoint answer(const Path& path, const Found& f) {
  ClosestPoint best;
  best.point = f.point;
  best.s_mm = path_length_of(path.s_mm.data(), f);
  best.distance_mm = std::sqrt(f.d2);
  best.segment = f.k;
  return best;
}

/// What `on_hinted_straight` reads of a path, loaded once: a block of queries keeps it in
/// registers.
struct StraightView {
  const PathPoint* pts;
  const double* s;
  const std::uint32_t* run_of;
  const SegmentBoxes::Run* runs;
  std::size_t m;  ///< segments
  bool ok;        ///< the search data is built for them
  explicit StraightView(const Path& path)
      : pts(path.points.data()),
        s(path.s_mm.data()),
        run_of(path.boxes.run_of.data()),
        runs(path.boxes.runs.data()),
        m(path.points.size() - 1),
        ok(path.boxes.segments == m && m >= 2) {}
};

/// The answer of `closest_point` where its search would visit one straight segment alone: the
/// hint walked (a few steps along its run) to the segment p projects into, then the search's
/// own tests for that start, decided without the search: the range inside the segment, or
/// neither neighbour in the run both in the range and within the band of p·e (the search's
/// walk conditions, its margin), and the range not reaching beyond the run (its box search).
/// The segment's point is then the search's, with its arithmetic (Search::visit, and the
/// search's result from it); false where any test fails (the search then runs; `hint` and
/// `f` unchanged). The answer is the exact minimum either way, whichever start it had: the
/// search, started from any hint, finds the one segment whose distance the band proves the
/// least. `lo` is already clamped to >= 0.
[[gnu::always_inline]] inline bool on_hinted_straight(const StraightView& v, const Vec3& p,
                                                      double lo, double hi, std::size_t& hint,
                                                      Found& f) {
  const std::size_t m = v.m;
  std::size_t k = hint;
  if (!v.ok || k < 1 || k > m) return false;
  const double* s = v.s;
  const PathPoint* pts = v.pts;
  const SegmentBoxes::Run& run = v.runs[v.run_of[k - 1]];
  double q = 0.0;
  for (int step = 0;; ++step) {
    if (pts[k].arc >= 0) return false;
    const double len = s[k] - s[k - 1];
    if (!(len > 0.0)) return false;
    q = projection(pts, k, p, len);
    if (step == 4) break;
    if (q > 1.0 && k < run.last) {
      ++k;
    } else if (q < 0.0 && k > run.first) {
      --k;
    } else {
      break;
    }
  }
  const auto in_range = [&](std::size_t j) __attribute__((always_inline)) {
    return j >= 1 && j <= m && s[j] >= lo && s[j - 1] <= hi;
  };
  if (!in_range(k)) return false;
  const Near near = on_straight(pts, k, p, q);
  const double u = near.u, d2 = near.d2;
  if (!(d2 < std::numeric_limits<double>::infinity())) return false;
  if (!(s[k - 1] < lo && hi < s[k])) {
    const bool next = k + 1 <= run.last && in_range(k + 1);
    const bool prev = k - 1 >= run.first && in_range(k - 1);
    if (next || prev) {
      const Vec3 e(run.e[0], run.e[1], run.e[2]);
      const double pe = p.dot(e);
      const double band = std::sqrt(d2) + band_margin(p, pts[k].tip, run.bulge);
      if (next && pts[k].tip.dot(e) < pe + band) return false;
      if (prev && pts[k - 1].tip.dot(e) > pe - band) return false;
    }
    if (run.first > 1 && in_range(run.first - 1)) return false;
    if (run.last < m && in_range(run.last + 1)) return false;
  }
  hint = k;
  const Vec3& a = pts[k - 1].tip;
  f.k = k, f.u = u, f.d2 = d2;
  f.point = a + u * (pts[k].tip - a);  // tip_at on a straight segment
  return true;
}

/// closest_point's search (docs/fine-segments.md); `lo` is already clamped to >= 0.
Found search_closest(const Path& path, const Vec3& p, double lo, double hi, std::size_t& hint) {
  const std::size_t m = path.points.size() - 1;
  Search sr{path, p, lo, hi, m};
  // Start from the previous answer, moved into the range.
  std::size_t k = std::clamp<std::size_t>(hint, 1, m);
  while (k < m && path.s_mm[k] < sr.lo) ++k;
  while (k > 1 && path.s_mm[k - 1] > sr.hi) --k;
  const SegmentBoxes& bx = path.boxes;
  if (path.s_mm[k - 1] < sr.lo && sr.hi < path.s_mm[k]) {
    // The range lies inside segment k: no other segment is in it (the search below would
    // visit k alone).
    sr.visit(k);
  } else if (bx.segments == m && m >= 1) {
    // 1. The run of the start segment: along it the tip's coordinate c = x·e is monotone, and
    //    |p·e − c| bounds the distance from p, so only segments whose c-interval comes within
    //    the best distance d of p·e can hold a nearer point: walk out from k until one lies
    //    beyond, both ways (the margin covers the rounding of c and of the distances).
    //    The band is needed only where a neighbour in the run is in the range (on a straight
    //    run inside one segment's range, usually neither is).
    const SegmentBoxes::Run& run = bx.runs[bx.run_of[k - 1]];
    const double d2k = sr.visit(k);
    if ((k + 1 <= run.last && sr.in_range(k + 1)) || (k - 1 >= run.first && sr.in_range(k - 1))) {
      const Vec3 e(run.e[0], run.e[1], run.e[2]);
      const double pe = p.dot(e);
      const double margin = band_margin(p, path.points[k].tip, run.bulge);
      const auto c = [&](std::size_t i) { return path.points[i].tip.dot(e); };
      double band = std::sqrt(d2k) + margin;
      // A group of 8 segments whose box is no nearer than the best is stepped over whole:
      // none of it would keep anything (nor change the band), and where the walk would have
      // stopped inside it, every segment after that point is beyond the band, farther than
      // the best (the band's proof): visiting them keeps nothing either. The answer and the
      // segments that improve it are the same.
      constexpr std::size_t k_group = std::size_t{1} << k_first_exponent;
      // (Only on long walks, past the first group: on a short one the test costs more.)
      for (std::size_t j = k + 1; j <= run.last && sr.in_range(j) && c(j - 1) < pe + band; ++j) {
        if (j > k + k_group && sr.group_farther(j)) {
          j = std::min(((j - 1) | (k_group - 1)) + 1, run.last);  // the group's last
          continue;
        }
        sr.visit(j);
        band = std::sqrt(sr.best_d2) + margin;
      }
      for (std::size_t j = k - 1; j >= run.first && sr.in_range(j) && c(j) > pe - band; --j) {
        if (j + k_group < k && sr.group_farther(j)) {
          j = std::max(((j - 1) & ~(k_group - 1)) + 1, run.first);  // the group's first
          continue;
        }
        sr.visit(j);
        band = std::sqrt(sr.best_d2) + margin;
      }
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
  if (sr.best_k == 0) [[unlikely]] {
    // No distance was below infinity: p lies so far (beyond ~1e154 mm) that its squared
    // distances overflow, or is not finite. The start segment's first point, at +inf.
    sr.best_k = k, sr.best_u = 0.0;
  }
  hint = sr.best_k;
  return Found{sr.best_k, sr.best_u, sr.best_d2, tip_at(path, PathPosition{sr.best_k, sr.best_u})};
}

}  // namespace

ClosestPoint closest_point(const Path& path, const Vec3& p, double s_lo_mm, double s_hi_mm,
                           std::size_t& hint) {
  const double lo = std::max(0.0, s_lo_mm);
  Found f;
  if (on_hinted_straight(StraightView(path), p, lo, s_hi_mm, hint, f)) return answer(path, f);
  return answer(path, search_closest(path, p, lo, s_hi_mm, hint));
}

// Built for AVX2 too (target_clones; "avx2" without FMA: the same bits).
[[gnu::target_clones("avx2", "default")]] void closest_points(const Path& path,
                                                              const ClosestQueries& in,
                                                              std::size_t& hint,
                                                              const ClosestColumns& out) {
  // Everything in locals, the outputs restrict: a store to them does not make the loop
  // reload the path's arrays or the hint.
  const StraightView v(path);
  const double* s = v.s;
  const double *px = in.x, *py = in.y, *pz = in.z, *plo = in.s_lo_mm, *phi = in.s_hi_mm;
  double* __restrict ox = out.x;
  double* __restrict oy = out.y;
  double* __restrict oz = out.z;
  double* __restrict os = out.s_mm;
  double* __restrict od = out.d2;
  std::size_t* __restrict og = out.segment;
  std::size_t k = hint;
  for (std::size_t i = 0; i < in.n; ++i) {
    const Vec3 p(px[i], py[i], pz[i]);
    const double lo = std::max(0.0, plo[i]), hi = phi[i];
    Found f;
    if (!on_hinted_straight(v, p, lo, hi, k, f)) f = search_closest(path, p, lo, hi, k);
    ox[i] = f.point.x(), oy[i] = f.point.y(), oz[i] = f.point.z();
    os[i] = path_length_of(s, f);
    od[i] = f.d2;
    og[i] = f.k;
  }
  hint = k;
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
