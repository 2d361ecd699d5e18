#pragma once
/// \file sweep_report.hpp
/// The outputs of `rotsync sweep`: summary.json (the records of `rotsync reversal`, through
/// the same writer), sweep.csv (one row per run, numbers as numbers) and the heat maps.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/reversal_report.hpp"

namespace rotsync::report {

/// The runs of a sweep on its grid (machine × filter setting × feed × scheme).
struct SweepTable {
  std::vector<std::string> machines;  ///< names
  std::vector<std::string> filters;   ///< each setting as given (--firs or --accdec text)
  std::vector<double> feeds_mm_min;
  std::vector<smoothing::Scheme> schemes;
  struct Cell {
    std::size_t machine = 0, filter = 0, feed = 0, scheme = 0;  ///< indices into the above
    ReversalRun run;  ///< its `filter_label` is filters[filter]
  };
  std::vector<Cell> cells;
};

/// summary.json: `reversal_summary_json` of the cells' runs, in the cells' order.
[[nodiscard]] std::string sweep_summary_json(const SweepTable& t);

/// sweep.csv: a header and one row per cell. Absent values (no plateau, no closed form) are
/// empty fields; text fields are quoted where they hold a separator; "warnings" joins a run's
/// warnings with "; ".
[[nodiscard]] std::string sweep_csv(const SweepTable& t);

/// One heat map to write, with its file name (no extension) in the output directory.
struct SweepHeatMap {
  std::string file_base;
  HeatMap map;
};

/// Per machine and scheme: max |contour error| and the step (µm), rows the filter settings,
/// columns the feeds. Every map of one quantity has the same colour scale (HeatMap::half_range:
/// the largest |value| of that quantity over the whole sweep), centred on 0. Values below
/// the numerical floor (k_error_floor_mm) are 0.
[[nodiscard]] std::vector<SweepHeatMap> sweep_heatmaps(const SweepTable& t);

}  // namespace rotsync::report
