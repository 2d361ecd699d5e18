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

#include <filesystem>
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
};

/// How a scan file is laid out.
enum class ScanFormat {
  Points,  ///< rows "x y z" (mm); profiles are the runs of equal y
  Rows,    ///< one profile per line: z values at x = x0 + i·dx
};

/// Reading options.
struct ScanOptions {
  ScanFormat format = ScanFormat::Points;
  double z_unit_mm = 1.0;  ///< factor of the z values to mm (1e-3 for um)
  double dx_mm = 1.0;      ///< spacing in the Rows format
  double x0_mm = 0.0;      ///< first x in the Rows format
};

/// Read a scan (comma- or whitespace-separated, '#' comments, optional header).
/// \return Parse errors at FILE:LINE:COLUMN; Io if unreadable.
[[nodiscard]] Result<std::vector<Profile>> parse_scan(const std::string& text,
                                                      const std::string& name,
                                                      const ScanOptions& opt);
[[nodiscard]] Result<std::vector<Profile>> read_scan(const std::filesystem::path& file,
                                                     const ScanOptions& opt);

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

/// Step settings: reversal position (default: middle of the profile's x range) and the width
/// of the transition zone left out around it.
struct StepOptions {
  std::optional<double> reversal_x_mm;
  double transition_mm = 10.0;
};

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
};

/// Analyse one profile. \return InvalidArgument for fewer than 3 points or transition < 0.
[[nodiscard]] Result<ProfileResult> analyze_profile(const Profile& p, const StepOptions& opt);

}  // namespace rotsync::analysis
