#pragma once
/// \file analyze.hpp
/// `rotsync analyze LOG` as one library call: read the log in its layout (recognised or
/// named, with the caller's column mapping over it), keep the rows asked for, compare them
/// with the nominal path (a reversal test, an NC program or a polyline), run the simulation
/// of the same test and the LinuxCNC model of the program when asked, write the time series,
/// summary.json, parameters.json and the figures, and return the report the CLI prints.

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rotsync/analysis/log_import.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"
#include "rotsync/report/analyze_parameters.hpp"
#include "rotsync/report/analyze_report.hpp"
#include "rotsync/run/jobs.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/smoothing/scheme.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::run {

/// The log's layout: a preset or the one recognised, with the caller's changes over it
/// (analysis/log_import.hpp; docs/traces.md).
struct LogLayoutRequest {
  std::string preset = "auto";     ///< auto (from the header), linuxcnc or csv
  std::string columns;             ///< KEY=[-]COLUMN[:UNIT][:scale=K][:offset=V],... over it
  std::string constant;            ///< AXIS=VALUE,... of axes not logged (mm, deg)
  std::optional<double> period_s;  ///< a fixed sampling period instead of a time column
  std::optional<int> skip_rows;    ///< lines before the header; none: detected
  analysis::Delimiter delimiter = analysis::Delimiter::Auto;
};

struct AnalyzeRequest {
  std::string log;  ///< the log file
  LogLayoutRequest layout;
  /// The machine whose kinematics convert the logged axes (its tool length the one of the
  /// logged run); `machine_given`: also the LinuxCNC model's kinematics (else the INI's).
  kinematics::Machine machine;
  bool machine_given = false;
  // The rows analysed.
  std::optional<std::pair<double, double>> t_range;  ///< log times kept, s (closed)
  std::optional<std::pair<int, int>> lines;          ///< program lines kept (closed)
  std::optional<double> t0_s;  ///< log time of the test's t = 0; none: the motion start
  bool all_rows = false;       ///< with a program: every row, not only its feed moves
  // The nominal path: the reversal test `test`, else the NC program `program`, else
  // `polyline` (its feed, mm/min, is the summary's).
  std::optional<testpiece::ReversalConfig> test;
  std::string program;
  Path polyline;
  double polyline_feed_mm_min = 0.0;
  std::optional<Vec3> error_dir;  ///< signed error along this WCS direction (else the test's)
  /// The controller model of the simulation (filter, per-axis chains, servo); each of
  /// `simulate` is run with it, for a reversal test (`test` or a program's header) only.
  SimConfig sim;
  std::vector<smoothing::Scheme> simulate;
  std::string linuxcnc_ini;  ///< non-empty: also the LinuxCNC model of `program` under it
  /// Output directory (created, or replaced if it holds an earlier output) and what errors
  /// about it call it.
  std::filesystem::path out = "out";
  std::string out_name = "out";
  bool plots = false;  ///< also draw the figures into it
  /// The front end's options as given, written to parameters.json with the machine (none:
  /// the machine only).
  std::optional<report::AnalyzeParameters> parameters;
  RunSettings run;
};

/// The whole command. Errors: the log's and the program's (file:line:column), the layout's
/// (`Error::field` "preset", "columns" or "constant" where the caller's text is wrong), no
/// rows left ("t_range", "lines"), "simulate" without a reversal test, the runs' and the
/// output's. Nothing is left in `out` on an error.
[[nodiscard]] Result<report::AnalyzeReport> analyze(const AnalyzeRequest& request);

/// Read a whole log file (`analysis::parse_log` of its text, located at FILE:LINE:COLUMN).
/// \return ErrorCode::Io "cannot read log 'FILE': ..." when it is not a readable regular file
///         within the input limit, else parse_log's errors.
[[nodiscard]] Result<std::vector<analysis::LogRecord>> read_log(
    const std::filesystem::path& file, const analysis::LogMapping& mapping,
    analysis::Delimiter delimiter = analysis::Delimiter::Auto);

}  // namespace rotsync::run
