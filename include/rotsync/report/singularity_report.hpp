#pragma once
/// \file singularity_report.hpp
/// summary.json and the printed table of `rotsync singularity`.

#include <string>
#include <vector>

#include "rotsync/analysis/singularity.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/smoothing/scheme.hpp"

namespace rotsync::report {

/// One scheme's run of the near-singularity test.
struct SingularityRun {
  smoothing::Scheme scheme = smoothing::Scheme::Mcs;
  analysis::SingularitySummary summary;
  std::string series_file;  ///< CSV file name relative to the output directory
};

/// Everything the summary names besides the runs.
struct SingularityReport {
  testpiece::SingularityConfig test;
  smoothing::FilterConfig filter;
  kinematics::Machine machine;
  kinematics::IkOptions ik;
  std::vector<SingularityRun> runs;
};

/// summary.json: {"test": {...}, "machine": ..., "runs": [{"scheme", "<C>_swing_deg",
/// "max_contour_error_mm" + location, "max_surface_error_mm" + location, "poles",
/// "axis_loads", "feed_limit" (WCS)}]}. Units in the key names; never NaN.
[[nodiscard]] std::string singularity_summary_json(const SingularityReport& r);

/// A readable table of the runs.
[[nodiscard]] std::string singularity_table(const SingularityReport& r);

}  // namespace rotsync::report
