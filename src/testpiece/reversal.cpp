#include "rotsync/testpiece/reversal.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace rotsync::testpiece {

Result<ReversalGeometry> reversal_geometry(char axis) {
  switch (axis) {
    case 'C': return ReversalGeometry{Vec3::UnitX(), Vec3::UnitY()};
    case 'B': return ReversalGeometry{Vec3::UnitZ(), Vec3::UnitX()};
    case 'A': return ReversalGeometry{Vec3::UnitZ(), Vec3::UnitY()};
    default:
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("--axis must be one of C, A, B (got '{}')", axis));
  }
}

Result<void> validate(const ReversalConfig& c, const kinematics::Machine& m) {
  ROTSYNC_TRY(reversal_geometry(c.axis));
  if (!std::isfinite(c.feed_mm_min) || !(c.feed_mm_min > 0.0) || c.feed_mm_min > 1e6) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--feed must be in (0, 1e6] mm/min (got {})", c.feed_mm_min));
  }
  if (!std::isfinite(c.offset_mm) || std::abs(c.offset_mm) > 1e4) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--x0 must be in [-1e4, 1e4] mm (got {})", c.offset_mm));
  }
  if (!std::isfinite(c.length_mm) || !(c.length_mm > 0.0) || c.length_mm > 1e5) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--length must be in (0, 1e5] mm (got {})", c.length_mm));
  }
  if (!std::isfinite(c.y_start()) || std::abs(c.y_start()) > 1e5) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--y-start must be in [-1e5, 1e5] mm (got {})", c.y_start()));
  }
  if (!std::isfinite(c.peak_deg) || c.peak_deg == 0.0 || std::abs(c.peak_deg) > 180.0) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--peak must be non-zero, in [-180, 180] deg (got {}): a peak of 0 "
                            "has no reversal",
                            c.peak_deg));
  }
  if (c.blocks_per_half < 1 || c.blocks_per_half > 10000000) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--blocks must be in [1, 1e7] (got {})", c.blocks_per_half));
  }
  const int ri = m.rotary_index(c.axis);
  if (ri < 0) {
    return fail(ErrorCode::Unsupported,
                fmt::format("--axis {}: machine '{}' has rotary axes {} and {} (choose another "
                            "machine with --machine)",
                            c.axis, m.name, m.rotary[0].name, m.rotary[1].name));
  }
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(ri)];
  const double peak = deg_to_rad(c.peak_deg);
  if (peak < ax.min_rad - 1e-12 || peak > ax.max_rad + 1e-12 || ax.min_rad > 0.0 || ax.max_rad < 0.0) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--peak {:g} deg: the {} axis of machine '{}' travels over [{:g}, {:g}] deg "
                            "(from 0, the test's start, to the peak must lie within it; give a --peak "
                            "within the travel, or --allow-travel to clamp it)",
                            c.peak_deg, c.axis, m.name, rad_to_deg(ax.min_rad), rad_to_deg(ax.max_rad)));
  }
  return {};
}

std::optional<std::string> clamp_peak_to_travel(ReversalConfig& c, const kinematics::Machine& m) {
  const int ri = m.rotary_index(c.axis);
  if (ri < 0 || !std::isfinite(c.peak_deg)) return std::nullopt;
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(ri)];
  const double lo = std::min(0.0, rad_to_deg(ax.min_rad)), hi = std::max(0.0, rad_to_deg(ax.max_rad));
  const double clamped = std::clamp(c.peak_deg, lo, hi);
  if (clamped == c.peak_deg) return std::nullopt;
  std::string w = fmt::format("--peak {:g} deg clamped to {:g} deg, the end of the {} axis's travel [{:g}, {:g}] "
                              "deg on machine '{}' (--allow-travel)",
                              c.peak_deg, clamped, c.axis, rad_to_deg(ax.min_rad), rad_to_deg(ax.max_rad), m.name);
  c.peak_deg = clamped;
  return w;
}

Vec3 reversal_line_origin(const ReversalConfig& c, const kinematics::Machine& m) {
  const int ri = m.rotary_index(c.axis);
  if (ri < 0) return Vec3::Zero();
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(ri)];
  if (ax.mount != kinematics::Mount::Table) return Vec3::Zero();
  const Vec3 a = ax.direction.normalized();
  return ax.centre - ax.centre.dot(a) * a;
}

double reversal_omega(const ReversalConfig& c) {
  const double half_time_s = 0.5 * c.length_mm / mm_per_min_to_mm_per_s(c.feed_mm_min);
  return deg_to_rad(std::abs(c.peak_deg)) / half_time_s;
}

Result<Path> reversal_path(const ReversalConfig& c, const kinematics::Machine& m) {
  ROTSYNC_TRY(validate(c, m));
  const ReversalGeometry g = *reversal_geometry(c.axis);
  const int ri = m.rotary_index(c.axis);
  const Vec3 origin = reversal_line_origin(c, m);
  const double feed = mm_per_min_to_mm_per_s(c.feed_mm_min);
  const int nb = c.blocks_per_half;
  std::vector<PathPoint> pts;
  pts.reserve(static_cast<std::size_t>(2 * nb + 1));
  for (int i = 0; i <= 2 * nb; ++i) {
    const double frac = static_cast<double>(i) / (2.0 * nb);  // 0..1 along the line
    const double u = c.length_mm * frac;
    const double ramp = i <= nb ? static_cast<double>(i) / nb : static_cast<double>(2 * nb - i) / nb;
    std::array<double, 2> rot{0.0, 0.0};
    rot[static_cast<std::size_t>(ri)] = deg_to_rad(c.peak_deg) * ramp;
    PathPoint p;
    p.tip = origin + c.offset_mm * g.error_dir + (c.y_start() + u) * g.feed_dir;
    Axes5 ax;
    ax.v = {0.0, 0.0, 0.0, rot[0], rot[1]};
    p.orientation = kinematics::forward(m, ax).orientation;
    p.rotary = rot;
    p.feed_mm_s = feed;
    pts.push_back(p);
  }
  return make_path(std::move(pts));
}

}  // namespace rotsync::testpiece
