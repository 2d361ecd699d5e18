#include "rotsync/testpiece/singularity.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace rotsync::testpiece {
namespace {

double smoothstep5(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }

}  // namespace

Result<void> validate(const SingularityConfig& c) {
  auto range = [](const char* field, double v, double lo, double hi,
                  const char* unit) -> Result<void> {
    if (v >= lo && v <= hi) return {};
    return fail_field(ErrorCode::InvalidArgument, field,
                      fmt::format("{} must be in [{:g}, {:g}] {} (got {})", field, lo, hi, unit, v));
  };
  ROTSYNC_TRY(range("feed_mm_min", c.feed_mm_min, 1e-3, 1e5, "mm/min"));
  ROTSYNC_TRY(range("tilt_deg", c.tilt_deg, 1e-6, 10.0, "deg"));
  ROTSYNC_TRY(range("length_mm", c.length_mm, 1e-3, 1e4, "mm"));
  ROTSYNC_TRY(range("y_mm", c.y_mm, -1e4, 1e4, "mm"));
  ROTSYNC_TRY(range("ball_radius_mm", c.ball_radius_mm, 0.0, 100.0, "mm"));
  if (!(c.transition_mm >= 1e-6 && c.transition_mm <= 0.5 * c.length_mm)) {
    return fail_field(ErrorCode::InvalidArgument, "transition_mm",
                      fmt::format("transition_mm must be in [1e-06, length/2 = {:g}] mm (got {})",
                                  0.5 * c.length_mm, c.transition_mm));
  }
  if (c.transition_blocks < 0 || c.transition_blocks > 1000000) {
    return fail_field(ErrorCode::InvalidArgument, "transition_blocks",
                      fmt::format("transition_blocks must be in [0, 1e6] (got {})",
                                  c.transition_blocks));
  }
  return {};
}

Result<void> check_pole_tolerance(const SingularityConfig& c, double pole_tol_rad) {
  if (pole_tol_rad < deg_to_rad(c.tilt_deg)) return {};
  return fail_field(ErrorCode::InvalidArgument, "pole_tol_rad",
                    fmt::format("pole_tol_rad of {:g} deg is not below the test's tilt of {:g} "
                                "deg: every orientation of the test would count as at the "
                                "pole; give a pole tolerance below the tilt",
                                rad_to_deg(pole_tol_rad), c.tilt_deg));
}

Vec3 singularity_normal() { return Vec3(0.0, -1.0, 1.0).normalized(); }

Vec3 singularity_orientation(const SingularityConfig& c, double x) {
  const double t = deg_to_rad(c.tilt_deg);
  const double T = c.transition_mm;
  const double u = std::clamp((x + 0.5 * T) / T, 0.0, 1.0);
  const double b = smoothstep5(u);
  const Vec3 k = Eigen::AngleAxisd(b * 0.5 * k_pi, Vec3::UnitZ()) * (-Vec3::UnitY());
  return Eigen::AngleAxisd(t, k) * Vec3::UnitZ();
}

int singularity_transition_blocks(const SingularityConfig& c, double cycle_s) {
  if (c.transition_blocks > 0) return c.transition_blocks;
  const double block = 0.25 * mm_per_min_to_mm_per_s(c.feed_mm_min) * cycle_s;
  return static_cast<int>(std::clamp(std::ceil(c.transition_mm / block), 16.0, 4000.0));
}

Result<Path> singularity_path(const SingularityConfig& c, double cycle_s) {
  ROTSYNC_TRY(validate(c));
  if (!(cycle_s >= 1e-6 && cycle_s <= 0.1)) {
    return fail_field(ErrorCode::InvalidArgument, "cycle_s",
                      fmt::format("cycle_s must be in [1e-06, 0.1] s (got {})", cycle_s));
  }
  const double F = mm_per_min_to_mm_per_s(c.feed_mm_min);
  const double T = c.transition_mm;
  const int n = singularity_transition_blocks(c, cycle_s);
  const double y0 = c.y_mm, z0 = c.y_mm + c.ball_radius_mm * std::sqrt(2.0);
  std::vector<PathPoint> pts;
  pts.reserve(static_cast<std::size_t>(n) + 3);
  auto add = [&](double x) {
    PathPoint p;
    p.tip = Vec3(x, y0, z0);
    p.orientation = singularity_orientation(c, x);
    p.feed_mm_s = F;
    pts.push_back(p);
  };
  add(-0.5 * c.length_mm);
  for (int i = 0; i <= n; ++i) add(-0.5 * T + T * static_cast<double>(i) / n);
  add(0.5 * c.length_mm);
  if (0.5 * T >= 0.5 * c.length_mm - 1e-12) {  // transition spans the whole path: drop repeats
    pts.erase(pts.begin());
    pts.pop_back();
  }
  return make_path(std::move(pts));
}

}  // namespace rotsync::testpiece
