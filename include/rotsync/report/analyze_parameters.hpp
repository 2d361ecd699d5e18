#pragma once
/// \file analyze_parameters.hpp
/// parameters.json of `rotsync analyze`: its options as the user gave them (texts as
/// written, numbers in the options' units: mm/min, mm, deg, s), beside the machine, so that
/// the run can be repeated.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace rotsync::report {

struct AnalyzeParameters {
  std::string log, preset = "auto", columns;
  std::optional<double> period;  ///< s
  std::string t0 = "auto", lines, skip_rows, constant, t_range;
  bool all_rows = false;
  std::optional<double> tool_length;  ///< mm
  std::string test, polyline;
  std::vector<double> feed;                   ///< mm/min
  double x0 = 0.0, length = 0.0, peak = 0.0;  ///< mm, mm, deg
  std::string axis;
  std::vector<double> fir;  ///< s
  double cycle = 0.0;       ///< s
  std::string simulate;
};

/// The record ("command": "analyze", then every field under its name; a missing number as
/// null); the caller adds "machine".
[[nodiscard]] nlohmann::json to_json(const AnalyzeParameters& p);

}  // namespace rotsync::report
