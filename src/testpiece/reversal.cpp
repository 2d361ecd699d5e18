#include "rotsync/testpiece/reversal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "rotsync/kinematics/prepared.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/path_storage.hpp"

namespace rotsync::testpiece {

Result<ReversalGeometry> reversal_geometry(char axis) {
  switch (axis) {
    case 'C':
      return ReversalGeometry{Vec3::UnitX(), Vec3::UnitY()};
    case 'B':
      return ReversalGeometry{Vec3::UnitZ(), Vec3::UnitX()};
    case 'A':
      return ReversalGeometry{Vec3::UnitZ(), Vec3::UnitY()};
    default:
      return fail_field(ErrorCode::InvalidArgument, "axis",
                        fmt::format("axis must be one of C, A, B (got '{}')", axis));
  }
}

namespace {

/// Fails about `field` unless lo <= |v| <= hi (`magnitude`) or lo <= v <= hi: the ranges keep
/// every derived quantity (durations, rates, angles) finite, denormals excluded.
Result<void> check_range(const char* field, double v, double lo, double hi, const char* unit,
                         const char* note = "") {
  if (v >= lo && v <= hi) return {};
  return fail_field(
      ErrorCode::InvalidArgument, field,
      fmt::format("{} must be in [{:g}, {:g}] {} (got {}){}", field, lo, hi, unit, v, note));
}

}  // namespace

Result<void> validate(const ReversalConfig& c, const kinematics::Machine& m) {
  ROTSYNC_TRY(reversal_geometry(c.axis));
  ROTSYNC_TRY(check_range("feed_mm_min", c.feed_mm_min, 1e-3, 1e6, "mm/min"));
  ROTSYNC_TRY(check_range("offset_mm", c.offset_mm, -1e4, 1e4, "mm"));
  ROTSYNC_TRY(check_range("length_mm", c.length_mm, 1e-3, 1e5, "mm"));
  ROTSYNC_TRY(check_range("y_start_mm", c.y_start(), -1e5, 1e5, "mm"));
  if (!(std::abs(c.peak_deg) >= 1e-6 && std::abs(c.peak_deg) <= 180.0)) {
    return fail_field(
        ErrorCode::InvalidArgument, "peak_deg",
        fmt::format("peak_deg must be in [-180, -1e-6] or [1e-6, 180] deg (got "
                    "{}){}",
                    c.peak_deg, c.peak_deg == 0.0 ? ": a peak of 0 has no reversal" : ""));
  }
  if (c.blocks_per_half < 1) {
    return fail_field(ErrorCode::InvalidArgument, "blocks_per_half",
                      fmt::format("blocks_per_half must be >= 1 (got {})", c.blocks_per_half));
  }
  ROTSYNC_TRY(check_size("blocks_per_half",
                         fmt::format("a path of {} blocks per half", c.blocks_per_half),
                         2.0 * c.blocks_per_half + 1.0, k_max_path_points, "points"));
  const int ri = m.rotary_index(c.axis);
  if (ri < 0) {
    return fail_field(ErrorCode::Unsupported, "axis",
                      fmt::format("axis {}: machine '{}' has rotary axes {} and {} (choose "
                                  "another machine)",
                                  c.axis, m.name, m.rotary[0].name, m.rotary[1].name));
  }
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(ri)];
  const double peak = deg_to_rad(c.peak_deg);
  if (peak < ax.min_rad - 1e-12 || peak > ax.max_rad + 1e-12 || ax.min_rad > 0.0 ||
      ax.max_rad < 0.0) {
    return fail_field(
        ErrorCode::InvalidArgument, "peak_deg",
        fmt::format("peak_deg {:g} deg: the {} axis of machine '{}' travels over [{:g}, {:g}] deg "
                    "(from 0, the test's start, to the peak must lie within it; give a peak_deg "
                    "within the travel, or clamp it to the travel with clamp_peak_to_travel)",
                    c.peak_deg, c.axis, m.name, rad_to_deg(ax.min_rad), rad_to_deg(ax.max_rad)));
  }
  return {};
}

std::optional<std::string> clamp_peak_to_travel(ReversalConfig& c, const kinematics::Machine& m) {
  const int ri = m.rotary_index(c.axis);
  if (ri < 0 || !std::isfinite(c.peak_deg)) return std::nullopt;
  const kinematics::RotaryAxis& ax = m.rotary[static_cast<std::size_t>(ri)];
  const double lo = std::min(0.0, rad_to_deg(ax.min_rad)),
               hi = std::max(0.0, rad_to_deg(ax.max_rad));
  const double clamped = std::clamp(c.peak_deg, lo, hi);
  if (clamped == c.peak_deg) return std::nullopt;
  std::string w = fmt::format(
      "peak_deg {:g} deg clamped to {:g} deg, the end of the {} axis's travel "
      "[{:g}, {:g}] deg on machine '{}'",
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

// Built for AVX2 too (target_clones; "avx2" without FMA: the same bits).
[[gnu::target_clones("avx2", "default")]] Result<Path> reversal_path(const ReversalConfig& c,
                                                                     const kinematics::Machine& m) {
  ROTSYNC_TRY(validate(c, m));
  const ReversalGeometry g = *reversal_geometry(c.axis);
  const int ri = m.rotary_index(c.axis);
  const Vec3 origin = reversal_line_origin(c, m);
  const double feed = mm_per_min_to_mm_per_s(c.feed_mm_min);
  const int nb = c.blocks_per_half;
  const kinematics::PreparedMachine pm(m);  // once, not per point
  std::vector<PathPoint> pts;
  reserve_points(pts, static_cast<std::size_t>(2 * nb + 1));
  // The way out's orientations in blocks (the machine's batch orientation, the same
  // arithmetic as one at a time) as its points are made; the way back has the way out's
  // angles (the same ramp value, 2 nb - i of nb): its orientations too, computed once.
  constexpr std::size_t k_block = 256;
  std::array<double, k_block> c1, s1, c2, s2, x, y, z;
  std::size_t pending = 0;
  const auto orient = [&] {
    pm.orientation(kinematics::PointBlock{x.data(), y.data(), z.data()},
                   kinematics::TrigBlock{{c1.data(), c2.data()}, {s1.data(), s2.data()}}, pending);
    const std::size_t first = pts.size() - pending;
    for (std::size_t j = 0; j < pending; ++j) pts[first + j].orientation = Vec3(x[j], y[j], z[j]);
    pending = 0;
  };
  for (int i = 0; i <= 2 * nb; ++i) {
    const double frac = static_cast<double>(i) / (2.0 * nb);  // 0..1 along the line
    const double u = c.length_mm * frac;
    const double ramp =
        i <= nb ? static_cast<double>(i) / nb : static_cast<double>(2 * nb - i) / nb;
    std::array<double, 2> rot{0.0, 0.0};
    rot[static_cast<std::size_t>(ri)] = deg_to_rad(c.peak_deg) * ramp;
    PathPoint p;
    p.tip = origin + c.offset_mm * g.error_dir + (c.y_start() + u) * g.feed_dir;
    if (i > nb) p.orientation = pts[static_cast<std::size_t>(2 * nb - i)].orientation;
    p.rotary = rot;
    p.feed_mm_s = feed;
    pts.push_back(p);
    if (i <= nb) {
      const kinematics::AxisTrig t = kinematics::axis_trig(rot[0], rot[1]);
      c1[pending] = t.c[0], s1[pending] = t.s[0], c2[pending] = t.c[1], s2[pending] = t.s[1];
      if (++pending == k_block || i == nb) orient();
    }
  }
  return make_path(std::move(pts));
}

}  // namespace rotsync::testpiece
