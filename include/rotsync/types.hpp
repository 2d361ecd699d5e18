#pragma once
/// \file types.hpp
/// Units, vectors and axis sets. Internal units are fixed: mm, s, rad. Degrees and mm/min
/// appear only at the edges (NC programs, CLI, reports), converted with the helpers below.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <numbers>

namespace rotsync {

using Vec3 = Eigen::Vector3d;  ///< a point or direction, mm or unit vector
using Mat3 = Eigen::Matrix3d;  ///< a rotation matrix

inline constexpr double k_pi = std::numbers::pi;

[[nodiscard]] constexpr double deg_to_rad(double deg) noexcept { return deg * k_pi / 180.0; }
[[nodiscard]] constexpr double rad_to_deg(double rad) noexcept { return rad * 180.0 / k_pi; }
/// mm/min (NC feed) to mm/s.
[[nodiscard]] constexpr double mm_per_min_to_mm_per_s(double f) noexcept { return f / 60.0; }
[[nodiscard]] constexpr double mm_per_s_to_mm_per_min(double v) noexcept { return v * 60.0; }
/// rad/s to deg/min.
[[nodiscard]] constexpr double rad_per_s_to_deg_per_min(double w) noexcept {
  return rad_to_deg(w) * 60.0;
}

/// Machine axis positions: three linear axes X Y Z (mm) and two rotary axes (rad), in the
/// order [X, Y, Z, R1, R2]. Which rotary axes R1 and R2 are (A/B/C) is the machine's
/// `rotary_names`; on the paper's machine R1 = B, R2 = C.
struct Axes5 {
  std::array<double, 5> v{};

  [[nodiscard]] double& operator[](std::size_t i) noexcept { return v[i]; }
  [[nodiscard]] double operator[](std::size_t i) const noexcept { return v[i]; }
  [[nodiscard]] double x() const noexcept { return v[0]; }
  [[nodiscard]] double y() const noexcept { return v[1]; }
  [[nodiscard]] double z() const noexcept { return v[2]; }
  [[nodiscard]] double r1() const noexcept { return v[3]; }
  [[nodiscard]] double r2() const noexcept { return v[4]; }
  [[nodiscard]] Vec3 linear() const { return {v[0], v[1], v[2]}; }
};

inline constexpr std::size_t k_axis_count = 5;

/// A tool pose in the WCS: tool-tip position (mm) and tool orientation (unit vector from
/// the tip towards the spindle).
struct Pose {
  Vec3 tip = Vec3::Zero();
  Vec3 orientation = Vec3::UnitZ();
};

}  // namespace rotsync
