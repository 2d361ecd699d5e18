#pragma once
/// \file reversal_report.hpp
/// summary.json and the printed table of `rotsync reversal`.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/smoothing/scheme.hpp"

namespace rotsync::report {

/// One (feed, scheme) run of the reversal test.
struct ReversalRun {
  testpiece::ReversalConfig test;
  smoothing::Scheme scheme = smoothing::Scheme::Mcs;
  smoothing::FilterConfig filter;
  std::string machine;
  analysis::ReversalSummary summary;
  std::string series_file;  ///< CSV file name relative to the output directory
  /// Controller model as given on the command line; when set, summary.json also gets
  /// "accdec", "accdec_stages" (resolved) and the kernel's mean delay and variance.
  std::string accdec;
  std::optional<analysis::AxisLoads> loads;       ///< axis loads of the commands, if measured
  std::optional<analysis::FeedLimit> feed_limit;  ///< WCS: feed within every axis limit
  std::vector<std::string> warnings;  ///< e.g. a peak clamped to the travel (--allow-travel)
  /// The filter setting as given (a sweep's row label); when set, summary.json has "filter".
  std::string filter_label;
};

/// summary.json: a JSON array, one object per run. Units are in the key names; absent
/// values (no steady plateau, no closed form) are null, never NaN; "prediction_note" says
/// why a prediction is null; "warnings" lists the run's warnings (axis-limit violations of
/// its loads included). Optional keys
/// "axis_loads" and "feed_limit" appear when the run has them.
[[nodiscard]] std::string reversal_summary_json(const std::vector<ReversalRun>& runs);
/// The "predicted" object of a run's record in summary.json: the closed form's plateaus and
/// step, each null without one (a measured run has none).
[[nodiscard]] nlohmann::json predicted_record(
    const std::optional<analysis::ReversalPrediction>& predicted);

/// A readable fixed-width table of the runs.
[[nodiscard]] std::string reversal_table(const std::vector<ReversalRun>& runs);

/// The lines printed after the table of `rotsync reversal`: each run's prediction note (each
/// reason once), its axis-limit violations and, for a WCS run with a feed limit, the feed
/// within every limit or its estimate.
[[nodiscard]] std::string reversal_notes(const std::vector<ReversalRun>& runs);

}  // namespace rotsync::report
