#pragma once
/// \file tradeoff_report.hpp
/// The files and table of `rotsync tradeoff`: tradeoff.json, tradeoff.csv, the figure
/// tradeoff.png/.svg (settled time against max contour error, the Pareto front drawn).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/analysis/tradeoff.hpp"
#include "rotsync/error.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::report {

/// One trade-off: what was run, and its points.
struct TradeoffReport {
  std::string machine;
  std::optional<testpiece::ReversalConfig> test;  ///< the reversal test (one feed), if it is one
  std::string program;                            ///< the program's file, if from one
  smoothing::FilterConfig filter;                 ///< the chain the filter scales apply to
  std::vector<analysis::TradeoffPoint> points;
};

/// tradeoff.json: {"kind": "tradeoff", "machine", "cycle_s", "fir_s", "test" or "program",
/// "time_note", "runs": [{"scheme", "filter_scale" (null for planned), "fir_s",
/// "tolerance_mm", "rotary_tolerance_deg" (null unless planned), "motion_time_s",
/// "settled_time_s", "max_abs_contour_error_mm", "feasible", "pareto", "violations",
/// "axis_loads", "planned" (planned only)}]}. Units in the key names; no NaN.
[[nodiscard]] std::string tradeoff_json(const TradeoffReport& r);

/// tradeoff.csv: one row per run, header scheme,filter_scale,fir_s,tolerance_mm,
/// rotary_tolerance_deg,motion_time_s,settled_time_s,max_abs_contour_error_mm,feasible,pareto,
/// worst_axis_load_ratio (empty fields where a value does not apply).
[[nodiscard]] std::string tradeoff_csv(const TradeoffReport& r);

/// The printed table.
[[nodiscard]] std::string tradeoff_table(const TradeoffReport& r);

/// `base`.png and `base`.svg: max contour error (µm) against settled time (s), MCS points
/// joined by scale, WCS and planned points, infeasible points apart, the Pareto front as a
/// line. \return Unsupported without PLplot.
[[nodiscard]] Result<void> write_tradeoff_figure(const TradeoffReport& r,
                                                 const std::filesystem::path& base);

/// The largest peak/limit ratio of a point's axis loads (0 if nothing is limited).
[[nodiscard]] double worst_load_ratio(const analysis::TradeoffPoint& p);

/// What a point is, in words: the format `mcs` given its filter scale, "wcs", or the format
/// `planned` given its tolerance (mm) and rotary tolerance (deg), e.g. "mcs x{:g}",
/// "planned {:g} mm/{:g} deg".
[[nodiscard]] std::string point_words(const analysis::TradeoffPoint& p, std::string_view mcs,
                                      std::string_view planned);

}  // namespace rotsync::report
