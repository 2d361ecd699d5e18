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
  std::vector<double> feed = {9180.0};  ///< mm/min
  double x0 = 121.286;                  ///< mm
  std::optional<double> y_start;        ///< mm; none: -length/2
  double length = 183.6;                ///< mm
  double peak = 45.0;                   ///< deg
  std::string axis = "C";
  int blocks = 1;
  bool allow_travel = false;  ///< --allow-travel: clamp a peak beyond the axis's travel
  /// Add the options; `feed_help` describes --feed (one value or a list).
  void add_to(CLI::App& app, const std::string& feed_help);
  /// The test for one feed (mm/min), validated against the machine.
  /// A peak beyond the travel is an error, or with --allow-travel clamped: the warning is
  /// appended to `warnings` (when given).
  [[nodiscard]] Result<testpiece::ReversalConfig> config(double feed_mm_min, const kinematics::Machine& m,
                                                         std::vector<std::string>* warnings = nullptr) const;
  /// The feeds of --feed.
  [[nodiscard]] const std::vector<double>& feeds() const { return feed; }
};

/// Parse "x,y,z" into a vector; the error names the option.
[[nodiscard]] Result<Vec3> parse_vec3(const std::string& option, const std::string& text);

/// True when stderr is a terminal (progress bars).
[[nodiscard]] bool stderr_is_terminal();

}  // namespace rotsync::cli
