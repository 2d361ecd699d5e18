#pragma once
/// \file scan.hpp
/// Reading scans of the finished test piece as displacement sensors and their software export
/// them (the one home of the scan formats; the analysis is in analysis/surface.hpp).
///
/// What a real export brings, and how it is read:
/// - header lines before the data: auto-detected (every line before the first line whose
///   fields are all numbers, NaN or blank), or exactly `skip_rows` lines;
/// - any separator: comma, semicolon, tab or whitespace (auto: taken from the first data
///   line), with a decimal comma when the separator is a semicolon and the fields hold commas;
/// - layouts: `x y z` points, `x z` (one profile), one column of z at a pitch, or one profile
///   per row (auto: 3, 2, 1 or more fields in the first data line);
/// - invalid-point markers (e.g. Keyence's -99999.9999) and NaN, inf or blank fields: the
///   point is dropped and counted, and on a pitch (one column, rows) the positions of the
///   points after it do not shift;
/// - points in any order: profiles are the groups of y within `y_tolerance_mm` (single
///   linkage over sorted y), each profile's y the mean of its rows, its points sorted by x.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rotsync/analysis/surface.hpp"
#include "rotsync/error.hpp"

namespace rotsync::report {

/// How a scan file is laid out.
enum class ScanFormat {
  Points,  ///< rows "x y z" (mm); profiles are the groups of y
  Rows,    ///< one profile per line: z values at x = x0 + i·dx
  Xz,      ///< rows "x z": one profile (y = 0)
  Column,  ///< one z per row at x = x0 + i·dx: one profile (y = 0)
  Auto,    ///< from the first data line: 3 fields Points, 2 Xz, 1 Column, more Rows
};

/// Field separator.
enum class ScanSeparator { Auto, Comma, Semicolon, Tab, Whitespace };

/// The markers sensors write for a point without a valid reading: ±99999.9999 (Keyence
/// LJ/SI/CL series) and ±999999 (a common "out of range" fill).
[[nodiscard]] std::vector<double> default_invalid_markers();

/// Reading options.
/// Largest pitch and y tolerance of ScanOptions, mm, and largest number of rows to skip.
/// Errors name the fields "dx_mm", "y_tolerance_mm", "skip_rows".
inline constexpr double k_max_scan_mm = 1e4;
inline constexpr int k_max_skip_rows = 1000000;

struct ScanOptions {
  ScanFormat format = ScanFormat::Auto;
  double z_unit_mm = 1.0;  ///< factor of the z values to mm (1e-3 for um)
  double dx_mm = 1.0;      ///< pitch of the Rows and Column formats, mm, in (0, k_max_scan_mm]
  double x0_mm = 0.0;      ///< first x of the Rows and Column formats, mm
  std::optional<int> skip_rows;  ///< lines skipped before the data, in [0, k_max_skip_rows]; unset: auto-detected
  ScanSeparator separator = ScanSeparator::Auto;
  std::optional<bool> decimal_comma;  ///< unset: auto (semicolon separator with commas)
  std::vector<double> invalid = default_invalid_markers();  ///< raw values of no reading
  double y_tolerance_mm = 0.05;  ///< Points: rows within this of each other in y are one profile, mm, in [0, k_max_scan_mm]
};

/// A scan as read, with what was left out.
struct ScanData {
  std::vector<analysis::Profile> profiles;
  ScanFormat format = ScanFormat::Points;  ///< the layout used (resolved from Auto)
  ScanSeparator separator = ScanSeparator::Whitespace;
  bool decimal_comma = false;
  int header_lines = 0;             ///< lines skipped before the data (comments excluded)
  std::size_t rows = 0;             ///< data lines
  std::size_t points = 0;           ///< points kept
  std::size_t invalid_points = 0;   ///< dropped: a field equal to an invalid marker
  std::size_t blank_points = 0;     ///< dropped: a NaN, inf or blank field
};

/// Name of a layout ("points", "rows", "xz", "column", "auto") and of a separator.
[[nodiscard]] const char* to_string(ScanFormat f) noexcept;
[[nodiscard]] const char* to_string(ScanSeparator s) noexcept;

/// Read a scan from text ('#' lines are comments). `name` locates errors.
/// \return Parse errors at NAME:LINE:COLUMN (a non-number after the data started, a wrong
///   number of fields, |value| > 1e9, no valid point); InvalidArgument for bad options.
[[nodiscard]] Result<ScanData> parse_scan_data(const std::string& text, const std::string& name,
                                               const ScanOptions& opt);
/// Same, from a file; Io if unreadable.
[[nodiscard]] Result<ScanData> read_scan_data(const std::filesystem::path& file,
                                              const ScanOptions& opt);

/// The profiles only.
[[nodiscard]] Result<std::vector<analysis::Profile>> parse_scan(const std::string& text,
                                                                const std::string& name,
                                                                const ScanOptions& opt);
[[nodiscard]] Result<std::vector<analysis::Profile>> read_scan(const std::filesystem::path& file,
                                                               const ScanOptions& opt);

}  // namespace rotsync::report
