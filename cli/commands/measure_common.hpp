#pragma once
// Helpers shared by the measured-data commands (analyze, surface, sweep, plot, report).
#include <optional>
#include <string>
#include <vector>

#include "options.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::cli {


/// --machine NAME|FILE.
[[nodiscard]] Result<kinematics::Machine> resolve_machine(const MachineOptions& o);

/// The reversal test's geometry options (one feed), as in `rotsync reversal`.
struct ReversalTestOptions {
  std::string feed = "9180";
  std::string x0 = "121.286";
  std::string y_start;
  std::string length = "183.6";
  std::string peak = "45";
  std::string axis = "C";
  std::string blocks = "1";
  bool allow_travel = false;  ///< --allow-travel: clamp a peak beyond the axis's travel
  /// Add the options; `feed_help` describes --feed (one value or a list).
  void add_to(CLI::App& app, const std::string& feed_help);
  /// The test for one feed (mm/min), validated against the machine.
  /// A peak beyond the travel is an error, or with --allow-travel clamped: the warning is
  /// appended to `warnings` (when given).
  [[nodiscard]] Result<testpiece::ReversalConfig> config(double feed_mm_min, const kinematics::Machine& m,
                                                         std::vector<std::string>* warnings = nullptr) const;
  /// The feeds of --feed.
  [[nodiscard]] Result<std::vector<double>> feeds() const;
};

/// Parse "x,y,z" into a vector; the error names the option.
[[nodiscard]] Result<Vec3> parse_vec3(const std::string& option, const std::string& text);

/// True when stderr is a terminal (progress bars).
[[nodiscard]] bool stderr_is_terminal();

}  // namespace rotsync::cli
