#pragma once
/// \file html.hpp
/// The HTML report: one self-contained file (no network) with zoomable charts (uPlot from
/// web/node_modules, embedded at build time), the summary table, every parameter, the
/// machine and the rotsync version. Drag on a chart to zoom, double-click to reset.
///
/// The page checks itself after drawing and records the result on the element
/// `#selftest`: data-charts (charts made), data-drawn (charts whose canvas shows their first
/// series' colour), data-errors (script errors caught); tests read it with headless Chromium.

#include <filesystem>
#include <string>

#include "rotsync/error.hpp"

namespace rotsync::report {

/// True if the chart library was embedded (web/node_modules present at configure time).
[[nodiscard]] bool html_report_available() noexcept;

/// The report of a results directory holding summary.json (from `rotsync reversal`,
/// `analyze` or `sweep`), optional parameters.json, and the time series CSVs it names.
/// `machine_json` is a JSON object describing the machine ("" if unknown).
/// \return Unsupported without the chart library; Io/Parse for unreadable inputs.
[[nodiscard]] Result<std::string> html_report(const std::filesystem::path& dir,
                                              const std::string& machine_json,
                                              const std::string& title = "rotsync report");

}  // namespace rotsync::report
