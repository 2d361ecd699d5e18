#pragma once
// The options of `rotsync analyze` and the request they describe (run/analyze.hpp).
#include <optional>
#include <string>

#include "commands/measure_common.hpp"
#include "commands/run_options.hpp"
#include "rotsync/report/analyze_parameters.hpp"
#include "rotsync/run/analyze.hpp"

namespace rotsync::cli {

struct AnalyzeOptions {
  std::string log;
  std::string test;
  std::string program;
  std::string polyline;
  std::string error_dir;
  std::string preset = "auto";
  std::string columns;
  std::optional<double> period;  ///< s
  std::string delimiter = "auto";
  std::string t0 = "auto";
  std::string lines;
  std::string skip_rows;
  std::string constant;
  std::string t_range;
  std::optional<double> tool_length;  ///< mm
  bool all_rows = false;
  std::string simulate;
  std::string out = "out";
  std::string report_file;
  bool plots = false;
  ReversalTestOptions rev;
  SmoothingOptions smoothing;
  MachineOptions machine;
  std::string control;  ///< "linuxcnc": also the LinuxCNC model of --program (--ini)
  std::string ini;
  const CLI::Option* machine_opt = nullptr;  ///< whether --machine was given
  RunOptions run;

  /// Declare the options on the subcommand.
  void add_to(CLI::App& sub);
  /// The request the options describe (its run settings not set); errors name the option.
  [[nodiscard]] Result<run::AnalyzeRequest> request() const;
  /// --skip-rows: auto (none) or a whole number (its range is the mapping's).
  [[nodiscard]] Result<std::optional<int>> skip_rows_value() const;
  /// --delimiter: auto, comma, semicolon or whitespace.
  [[nodiscard]] Result<analysis::Delimiter> delimiter_value() const;
  /// The options as given, for parameters.json.
  [[nodiscard]] report::AnalyzeParameters parameters() const;
  /// A library error in the options' terms: the request's field as the option and its text.
  [[nodiscard]] Error in_option_terms(Error e) const;
};

}  // namespace rotsync::cli
