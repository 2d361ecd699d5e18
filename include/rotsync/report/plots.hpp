#pragma once
/// \file plots.hpp
/// Figures as PNG and SVG drawn with PLplot (optional at build time: without it
/// `plots_available()` is false and the writers return ErrorCode::Unsupported), and the
/// reading of time series CSV files that figures and reports are made from.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rotsync/error.hpp"

namespace rotsync::report {

/// A CSV table of numbers with a header (e.g. a time series of report/series.hpp).
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;  ///< columns[i] belongs to names[i]
  /// Column by name, or nullptr.
  [[nodiscard]] const std::vector<double>* column(const std::string& name) const;
  [[nodiscard]] std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
};

/// Read a comma-separated table with one header line. Errors at FILE:LINE:COLUMN.
[[nodiscard]] Result<Table> read_table(const std::filesystem::path& file);

/// One curve.
struct Curve {
  std::string label;
  std::vector<double> x, y;
  /// A glyph (UTF-8, e.g. "+", "×", "○", "●") drawn at every point; empty: none. With
  /// `line` false only the glyphs are drawn (a scatter).
  std::string symbol;
  bool line = true;
  std::vector<std::string> point_labels;  ///< text beside each point (empty: none)
};

/// One panel: axes with labels (units in the labels) and curves.
struct Panel {
  std::string title;
  std::string x_label, y_label;
  std::vector<Curve> curves;
  std::optional<std::array<double, 2>> y_range;  ///< fixed y axis (else from the data)
  std::optional<std::array<double, 2>> x_range;  ///< fixed x axis (else from the data)
};

/// A figure of panels stacked vertically.
struct Figure {
  std::vector<Panel> panels;
  int width_px = 1000;
  int height_px = 0;  ///< 0: 320 px per panel + margins
};

/// A heat map: z[j][i] at column label i, row label j.
struct HeatMap {
  std::string title, x_label, y_label, z_label;
  std::vector<std::string> x_ticks, y_ticks;
  std::vector<std::vector<double>> z;
};

/// True if this build draws figures (PLplot found at configure time).
[[nodiscard]] bool plots_available() noexcept;

/// Write `base`.png and `base`.svg. \return Unsupported without PLplot, Io on failure.
[[nodiscard]] Result<void> write_figure(const Figure& fig, const std::filesystem::path& base);
/// Write `base`.png and `base`.svg of a heat map.
[[nodiscard]] Result<void> write_heatmap(const HeatMap& map, const std::filesystem::path& base);

/// A time series file: .npz (report/npz.hpp) or CSV (read_table), by its extension.
[[nodiscard]] Result<Table> read_series(const std::filesystem::path& file);

/// The numerical floor of contour errors: 1e-9 mm (1 nm). Below it a value is noise.
inline constexpr double k_error_floor_mm = 1e-9;
/// True if every |v| is below k_error_floor_mm (then figures show "0 (< 1 nm)").
[[nodiscard]] bool below_floor(const std::vector<double>& v_mm);

/// Indices of at most ~`buckets` × (1 + 2 × ys.size()) samples that keep every local extreme:
/// the samples are split into `buckets` runs of consecutive indices, and of each run the
/// first sample and, for every series in `ys`, its minimum and maximum are kept (sorted,
/// unique; the last sample too). All of `x` when it is short enough.
[[nodiscard]] std::vector<std::size_t> decimation_indices(
    const std::vector<double>& x, const std::vector<const std::vector<double>*>& ys,
    std::size_t buckets);

/// At most about 3 × `max_points` / 2 points keeping each bucket's minimum and maximum of y
/// (decimation_indices with max_points / 2 buckets), so the drawn peak is the data's peak.
[[nodiscard]] Curve decimate(const Curve& c, std::size_t max_points);

/// Central finite-difference derivative dy/dx (one-sided at the ends).
[[nodiscard]] std::vector<double> derivative(const std::vector<double>& x, const std::vector<double>& y);

/// Figures of a results directory holding summary.json and time series CSVs (from
/// `rotsync reversal` or `rotsync analyze`): per run the moving axes against time (Fig. 4a,
/// 14a, 16) and their velocity and acceleration; per scheme the contour error along the WCS
/// path for every feed (Fig. 4b, 14b). \return the files written (without extension).
[[nodiscard]] Result<std::vector<std::filesystem::path>> plot_results_dir(
    const std::filesystem::path& dir);

}  // namespace rotsync::report
