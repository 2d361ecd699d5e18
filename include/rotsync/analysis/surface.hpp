#pragma once
/// \file surface.hpp
/// Scans of the finished test piece (Fig. 5-6 of the paper): displacement-sensor profiles
/// across the reversal. Per profile: straightness (least squares and minimum zone) and the
/// step height at the reversal from two lines fitted either side, a transition zone left out.
///
/// All deviations are taken along z (the sensor's measuring direction), as heights
/// z(x) over the scan coordinate x:
/// - least-squares straightness: max − min of the residuals to the least-squares line;
/// - minimum-zone straightness: the smallest max − min of z − (a·x + b) over all slopes a
///   (a Chebyshev line fit). Its optimum lies at a slope of an edge of the profile's convex
///   hull, so it is found exactly;
/// - step: zR(xr) − zL(xr), zL/zR the least-squares lines of the points with x < xr − w/2 and
///   x > xr + w/2. The tilt of the piece cancels.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "rotsync/error.hpp"

namespace rotsync::analysis {

/// One profile: heights z (mm) at positions x (mm), increasing x not required.
struct Profile {
  std::vector<double> x_mm;
  std::vector<double> z_mm;
  double y_mm = 0.0;     ///< position of the profile across the scan direction
  int source_line = 0;   ///< first line of the profile in the scan file
  std::size_t invalid_points = 0;  ///< points of the profile dropped by the reader: marker
  std::size_t blank_points = 0;    ///< points of the profile dropped by the reader: NaN/blank
};

/// A straight line z = slope·x + intercept.
struct Line2 {
  double slope = 0.0;
  double intercept = 0.0;
  [[nodiscard]] double at(double x) const noexcept { return slope * x + intercept; }
};

/// Least-squares line of z over x (needs >= 2 distinct x).
[[nodiscard]] std::optional<Line2> fit_line(const std::vector<double>& x, const std::vector<double>& z);

/// Least-squares straightness, mm.
[[nodiscard]] double straightness_least_squares(const std::vector<double>& x,
                                                const std::vector<double>& z);

/// Minimum-zone straightness along z, mm, and the zone's slope.
struct MinimumZone {
  double width_mm = 0.0;
  double slope = 0.0;
};
[[nodiscard]] MinimumZone straightness_minimum_zone(const std::vector<double>& x,
                                                    const std::vector<double>& z);

/// Ranges of StepOptions: transition in [0, k_max_transition_mm] mm, outlier factor K in
/// [k_min_mad_k, k_max_mad_k]. Errors name the fields "transition_mm", "outlier_mad_k".
inline constexpr double k_max_transition_mm = 1e4;
inline constexpr double k_min_mad_k = 1.0;
inline constexpr double k_max_mad_k = 100.0;

/// Step settings: reversal position (default: middle of the profile's x range) and the width
/// of the transition zone left out around it.
struct StepOptions {
  std::optional<double> reversal_x_mm;
  double transition_mm = 10.0;
  /// Robust outlier rejection outside the transition zone: unset for none, else K of
  /// "mad:K". Residuals r to the line of the point's side; points with
  /// |r − median(r)| > K·1.4826·MAD(r) are left out and the lines refitted, until no point
  /// is beyond (1.4826·MAD is σ for normal noise). The transition zone is never touched: it
  /// holds the surface's own shape.
  std::optional<double> outlier_mad_k;
};

/// The ranges above; errors name the field.
[[nodiscard]] Result<void> validate(const StepOptions& opt);

/// Results for one profile.
struct ProfileResult {
  std::size_t points = 0;
  double y_mm = 0.0;
  double straightness_ls_mm = 0.0;
  double straightness_mz_mm = 0.0;
  double reversal_x_mm = 0.0;
  std::optional<double> step_mm;     ///< unset if a side has fewer than 2 points
  std::optional<Line2> left, right;  ///< the fitted lines either side
  std::string note;                  ///< why the step is missing
  std::size_t invalid_points = 0;    ///< dropped by the reader (copied from the Profile)
  std::size_t blank_points = 0;
  std::vector<double> outlier_x_mm;  ///< x of the points rejected as outliers
};

/// Analyse one profile (straightness and step of the points left after outlier rejection).
/// \return InvalidArgument for fewer than 3 points, transition < 0 or K <= 0.
[[nodiscard]] Result<ProfileResult> analyze_profile(const Profile& p, const StepOptions& opt);

}  // namespace rotsync::analysis
