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
  std::string symbol{};  // `{}`: designated initialisers may leave these out (no warning)
  bool line = true;
  std::vector<std::string> point_labels{};  ///< text beside each point (empty: none)
  /// A value per point: the points drawn as dots coloured by it (blue the smallest, yellow,
  /// red the largest) instead of a line; the label should give the range.
  std::vector<double> colour{};
};

/// One panel: axes with labels (units in the labels) and curves.
struct Panel {
  std::string title;
  std::string x_label, y_label;
  std::vector<Curve> curves;
  std::optional<std::array<double, 2>> y_range{};  ///< fixed y axis (else from the data)
  std::optional<std::array<double, 2>> x_range{};  ///< fixed x axis (else from the data)
  bool equal_scales = false;  ///< one mm is as long on x as on y (a view of the XY plane)
  /// A logarithmic y axis; values at or below `log_floor` (> 0) are drawn at it (the
  /// label should say so).
  bool log_y = false;
  double log_floor = 1e-3;
};

/// A figure of panels stacked vertically.
struct Figure {
  std::vector<Panel> panels;
  int width_px = 1000;
  int height_px = 0;  ///< 0: 320 px per panel + margins
};

/// A heat map: z[j][i] at column label i, row label j (NaN: no value, drawn "-"). Colours
/// are diverging and centred on 0 (blue < 0, white 0, red > 0), so a sign always has the same
/// hue and 0 is white; a colour bar with `z_label` (units in it) shows the scale.
struct HeatMap {
  std::string title, x_label, y_label, z_label;
  std::vector<std::string> x_ticks, y_ticks;
  std::vector<std::vector<double>> z;
  /// The scale is [−half_range, +half_range]; empty: the largest |z| (so that several maps
  /// can share one scale). A constant field is one colour.
  std::optional<double> half_range;
  /// A signed quantity: the colour bar spans ±half_range even where every value has one sign.
  bool signed_values = false;
};

/// The colour scale of a heat map: values map to 0.5 + 0.5 v / half_range in the colour
/// map (clamped), so 0 is its centre. The colour bar spans [bar_lo, bar_hi]: [−half, half]
/// for signed values (HeatMap::signed_values, or any value < 0), else [0, half].
struct HeatScale {
  double half_range = 1.0;
  double bar_lo = -1.0, bar_hi = 1.0;
  bool constant = false;  ///< every finite value equal (or none): one colour
};
[[nodiscard]] HeatScale heatmap_scale(const HeatMap& map);
/// Position in the colour map (0 = blue end, 0.5 = white, 1 = red end) of value v.
[[nodiscard]] double heatmap_colour(const HeatScale& s, double v);

/// True if figures can be drawn: this build has PLplot (found at configure time) and its
/// libraries (PLplot, cairo, libpng, loaded with dlopen by the first call or figure) load. A
/// library missing at run time: false, and a figure writer reports Unsupported, naming the
/// library and its Debian package.
[[nodiscard]] bool plots_available() noexcept;
/// Why figures cannot be drawn ("this rotsync was built without PLplot...", or "figures are not
/// available: cannot load LIBRARY (...; install the Debian package PACKAGE...)"); empty if
/// they can (plots_available()).
[[nodiscard]] std::string plots_unavailable_reason();

/// Write `base`.png and `base`.svg. \return Unsupported without PLplot, Io on failure.
[[nodiscard]] Result<void> write_figure(const Figure& fig, const std::filesystem::path& base);
/// Write `base`.png and `base`.svg of a heat map.
[[nodiscard]] Result<void> write_heatmap(const HeatMap& map, const std::filesystem::path& base);
/// Load what drawing needs (the libraries, the fonts) with a throwaway page, so that it is
/// done before the figures are due (and inherited by run::draw_heatmaps' copies of this
/// process). Nothing without PLplot; the error of a missing library.
[[nodiscard]] Result<void> warm_up_plots();

/// A time series file: .npz (report/npz.hpp) or CSV (read_table), by its extension.
[[nodiscard]] Result<Table> read_series(const std::filesystem::path& file);

/// The numerical floor of contour errors: 1e-6 mm (1 nm). Below it a value is noise.
inline constexpr double k_error_floor_mm = 1e-6;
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
[[nodiscard]] std::vector<double> derivative(const std::vector<double>& x,
                                             const std::vector<double>& y);

/// Figures of a results directory holding summary.json and time series CSVs (from
/// `rotsync reversal` or `rotsync analyze`): per run the moving axes against time (Fig. 4a,
/// 14a, 16) and their velocity and acceleration; per scheme the contour error along the WCS
/// path for every feed (Fig. 4b, 14b). \return the files written (without extension).
[[nodiscard]] Result<std::vector<std::filesystem::path>> plot_results_dir(
    const std::filesystem::path& dir);

}  // namespace rotsync::report
