#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "rotsync/interp/planner.hpp"

namespace rotsync::interp {

Result<void> validate(const PlannerConfig& c) {
  if (!std::isfinite(c.tolerance_mm) || c.tolerance_mm < 0.0 || c.tolerance_mm > 10.0) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("tip tolerance must be in [0, 10] mm (got {})", c.tolerance_mm));
  }
  if (!std::isfinite(c.rotary_tolerance_rad) || c.rotary_tolerance_rad < 0.0 ||
      c.rotary_tolerance_rad > 0.2) {
    return fail(
        ErrorCode::InvalidArgument,
        fmt::format("rotary tolerance must be in [0, 0.2] rad = [0, 11.46] deg (got {:g} rad = "
                    "{:.4g} deg)",
                    c.rotary_tolerance_rad,
                    c.rotary_tolerance_rad * 180.0 / 3.14159265358979323846));
  }
  if (!std::isfinite(c.grid_mm) || !(c.grid_mm > 0.0) || c.grid_mm > 100.0) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("planner grid must be in (0, 100] mm (got {})", c.grid_mm));
  }
  if (c.max_repairs < 0 || c.max_repairs > 1000) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("planner repairs must be in [0, 1000] (got {})", c.max_repairs));
  }
  return {};
}

namespace {

constexpr double k_eps = 1e-12;

/// Correction of a blend of half-width a at offset x from its vertex, per unit slope change.
inline double blend_shape(double x, double a) {
  const double r = a - std::abs(x);
  return r > 0.0 ? r * r * r / (6.0 * a * a) : 0.0;
}

}  // namespace

Result<BlendedPath> BlendedPath::make(const Path& path, double tol, double rtol,
                                      const std::vector<char>& exact) {
  if (path.size() < 2)
    return fail(ErrorCode::InvalidArgument, "the path needs at least two points");
  if (!(tol >= 0.0) || !(rtol >= 0.0)) {
    return fail(ErrorCode::InvalidArgument, "blend tolerances must be >= 0");
  }
  BlendedPath b;
  b.path_ = &path;
  b.programmed_ = path.points.front().rotary.has_value();
  const std::size_t n = path.size();
  b.a_tip_.assign(n, 0.0);
  b.a_rot_.assign(n, 0.0);
  b.d_tip_.assign(n, Vec3::Zero());
  b.d_rot_.assign(n, std::array<double, 3>{});
  b.kink_.assign(n, 0);
  auto len = [&](std::size_t i) { return path.s_mm[i] - path.s_mm[i - 1]; };
  auto tip_slope = [&](std::size_t i) -> Vec3 {
    const double l = len(i);
    return l > 0.0 ? Vec3((path.points[i].tip - path.points[i - 1].tip) / l) : Vec3::Zero();
  };
  auto rot_slope = [&](std::size_t i) {
    std::array<double, 3> d{};
    const double l = len(i);
    if (!(l > 0.0)) return d;
    if (b.programmed_) {
      for (std::size_t k = 0; k < 2; ++k) {
        d[k] = ((*path.points[i].rotary)[k] - (*path.points[i - 1].rotary)[k]) / l;
      }
    } else {
      for (int k = 0; k < 3; ++k) {
        d[static_cast<std::size_t>(k)] =
            (path.points[i].orientation[k] - path.points[i - 1].orientation[k]) / l;
      }
    }
    return d;
  };
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const PathPoint& p = path.points[i];
    b.d_tip_[i] = tip_slope(i + 1) - tip_slope(i);
    const auto r0 = rot_slope(i), r1 = rot_slope(i + 1);
    for (std::size_t k = 0; k < 3; ++k) b.d_rot_[i][k] = r1[k] - r0[k];
    const double dt = b.d_tip_[i].norm();
    // Programmed angles: the sum of the axes' deviations bounds the tool vector's angle.
    const double dr = b.programmed_ ? std::abs(b.d_rot_[i][0]) + std::abs(b.d_rot_[i][1])
                                    : std::hypot(b.d_rot_[i][0], b.d_rot_[i][1], b.d_rot_[i][2]);
    // A standstill at the vertex (dwell, exact stop) or a zero-length neighbour: no blend.
    const bool stop = p.dwell_s > 0.0 || p.exact_stop;
    const double cap = 0.5 * std::min(len(i), len(i + 1));
    const bool can = !stop && cap > 0.0 && (exact.empty() || exact[i] == 0);
    if (dt > k_eps && can && tol > 0.0) b.a_tip_[i] = std::min(cap, 6.0 * tol / dt);
    // Tool vectors: 10 % margin for the normalisation (the interpolated vector is shorter
    // than 1 near the vertex).
    const double rt = b.programmed_ ? rtol : 0.9 * rtol;
    if (dr > k_eps && can && rtol > 0.0) b.a_rot_[i] = std::min(cap, 6.0 * rt / dr);
    b.kink_[i] = (dt > k_eps && b.a_tip_[i] == 0.0) || (dr > k_eps && b.a_rot_[i] == 0.0);
    b.dev_tip_ = std::max(b.dev_tip_, dt * b.a_tip_[i] / 6.0);
    if (b.programmed_) {
      b.dev_rot_ = std::max(b.dev_rot_, dr * b.a_rot_[i] / 6.0);
    } else if (b.a_rot_[i] > 0.0) {
      std::size_t h = i;
      const PathSample ps = b.at(path.s_mm[i], h);
      const double c = std::clamp(ps.orientation.dot(p.orientation), -1.0, 1.0);
      b.dev_rot_ = std::max(b.dev_rot_, std::acos(c));
    }
  }
  return b;
}

PathSample BlendedPath::at(double s_mm, std::size_t& hint) const {
  const Path& path = *path_;
  const PathPosition q = position_at(path, s_mm, hint);
  const std::size_t k = q.segment;
  const PathPoint& pa = path.points[k - 1];
  const PathPoint& pb = path.points[k];
  const double s = std::clamp(s_mm, 0.0, path.length_mm());
  PathSample out;
  out.segment = k;
  out.tip = tip_at(path, q);
  Vec3 o = pa.orientation + q.u * (pb.orientation - pa.orientation);
  std::array<double, 2> rot{};
  if (programmed_) rot = rotary_at(path, q);
  // Only the segment's two end vertices have windows reaching into it (a <= half a segment).
  for (std::size_t v : {k - 1, k}) {
    if (v == 0 || v + 1 >= path.size()) continue;
    const double x = s - path.s_mm[v];
    if (a_tip_[v] > 0.0) out.tip += d_tip_[v] * blend_shape(x, a_tip_[v]);
    if (a_rot_[v] > 0.0) {
      const double g = blend_shape(x, a_rot_[v]);
      if (programmed_) {
        rot[0] += d_rot_[v][0] * g;
        rot[1] += d_rot_[v][1] * g;
      } else {
        o += Vec3(d_rot_[v][0], d_rot_[v][1], d_rot_[v][2]) * g;
      }
    }
  }
  const double on = o.norm();
  out.orientation = on > 1e-12 ? Vec3(o / on) : pb.orientation;
  if (programmed_) out.rotary = rot;
  return out;
}

void BlendedPath::tip_rotary(const double* s_in, std::size_t n, std::size_t& hint, double* x,
                             double* y, double* z, double* r1, double* r2) const {
  const Path& path = *path_;
  const std::size_t nv = path.size();
  const double len = path.length_mm();
  // The segment [k-1, k] of the last sample, and the stretch of it no window reaches.
  std::size_t k = 0;
  double s0 = 0.0, s1 = -1.0, l = 0.0, plain_lo = 0.0, plain_hi = -1.0;
  const PathPoint* pa = nullptr;
  const PathPoint* pb = nullptr;
  auto window = [&](std::size_t v) {
    return v == 0 || v + 1 >= nv ? 0.0 : std::max(a_tip_[v], a_rot_[v]);
  };
  std::size_t kh = std::clamp<std::size_t>(hint, 1, nv - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = std::clamp(s_in[i], 0.0, len);
    if (k == 0 || s > s1 || s < s0) {
      // The segment holding s, as position_at finds it.
      while (kh + 1 < nv && s > path.s_mm[kh]) ++kh;
      while (kh > 1 && s < path.s_mm[kh - 1]) --kh;
      k = kh;
      s0 = path.s_mm[k - 1], s1 = path.s_mm[k], l = s1 - s0;
      pa = &path.points[k - 1], pb = &path.points[k];
      plain_lo = s0 + window(k - 1), plain_hi = s1 - window(k);
    }
    const double u = l > 0.0 ? std::clamp((s - s0) / l, 0.0, 1.0) : 1.0;
    const std::array<double, 2>& ra = *pa->rotary;
    const std::array<double, 2>& rb = *pb->rotary;
    double tx = pa->tip.x() + u * (pb->tip.x() - pa->tip.x());
    double ty = pa->tip.y() + u * (pb->tip.y() - pa->tip.y());
    double tz = pa->tip.z() + u * (pb->tip.z() - pa->tip.z());
    double a1 = ra[0] + u * (rb[0] - ra[0]);
    double a2 = ra[1] + u * (rb[1] - ra[1]);
    if (!(s >= plain_lo && s <= plain_hi)) {
      // As `at`: the windows of the segment's two end vertices.
      for (std::size_t v = k - 1; v <= k; ++v) {
        if (v == 0 || v + 1 >= nv) continue;
        const double xv = s - path.s_mm[v];
        if (a_tip_[v] > 0.0) {
          const double g = blend_shape(xv, a_tip_[v]);
          tx += d_tip_[v].x() * g, ty += d_tip_[v].y() * g, tz += d_tip_[v].z() * g;
        }
        if (a_rot_[v] > 0.0) {
          const double g = blend_shape(xv, a_rot_[v]);
          a1 += d_rot_[v][0] * g;
          a2 += d_rot_[v][1] * g;
        }
      }
    }
    x[i] = tx, y[i] = ty, z[i] = tz, r1[i] = a1, r2[i] = a2;
  }
  hint = kh;
}

}  // namespace rotsync::interp
