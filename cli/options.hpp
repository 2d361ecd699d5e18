#pragma once
// Option helpers shared by the commands: number lists with clear messages, exit codes.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/simulation.hpp"

namespace rotsync::cli {

/// What a chosen subcommand does once options are parsed; returns the exit status.
using Action = std::function<int()>;

/// Exit statuses: 0 ok, 1 usage, 2 bad input, 3 numerical failure.
inline constexpr int k_exit_ok = 0;
inline constexpr int k_exit_usage = 1;
inline constexpr int k_exit_input = 2;
inline constexpr int k_exit_numerical = 3;

/// Print "rotsync: error: ..." (or "file:line:col: error: ...") and return its exit status.
int report_error(const Error& e);

/// Parse a comma-separated list of numbers; the error names the option and the range.
[[nodiscard]] Result<std::vector<double>> parse_number_list(const std::string& option,
                                                           const std::string& text,
                                                           const std::string& allowed);
/// Parse one number.
[[nodiscard]] Result<double> parse_number(const std::string& option, const std::string& text,
                                          const std::string& allowed);

/// Smoothing options common to every simulating command (--fir, --cycle).
struct SmoothingOptions {
  std::string fir = "0.1,0.064";
  std::string cycle = "0.001";
  void add_to(CLI::App& app);
  /// The filter they describe, validated.
  [[nodiscard]] Result<smoothing::FilterConfig> filter() const;
};

/// --machine NAME|FILE: a built-in name, or a path ending in .toml (or containing '/') to a
/// machine description file.
struct MachineOptions {
  std::string machine = "paper-bc";
  void add_to(CLI::App& app);
  [[nodiscard]] Result<kinematics::Machine> resolve() const;
};

/// Schemes from --scheme mcs|wcs|both.
[[nodiscard]] Result<std::vector<smoothing::Scheme>> parse_schemes(const std::string& text);

}  // namespace rotsync::cli
