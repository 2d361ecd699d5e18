#pragma once
// Options of every simulating command for what it writes and how it runs:
//   --series csv|npz|none   time series format (docs/series.md)
//   --series-every N        keep every N-th cycle of the series
//   --jobs N                runs in parallel (default: the machine's cores)
//   --quiet                 no progress on stderr
//   --progress              progress also for short runs (docs/progress.md)
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands/progress.hpp"
#include "options.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/run/jobs.hpp"

namespace rotsync::cli {

struct RunOptions {
  std::string series = "csv";
  std::size_t series_every = 1;
  std::optional<unsigned> jobs;  ///< none: the machine's cores
  bool quiet = false;
  bool progress_always = false;  ///< --progress
  /// `series`: add --series and --series-every (commands that write time series);
  /// `jobs`: add --jobs (commands with several runs). --quiet and --progress always.
  void add_to(CLI::App& app, bool series = true, bool jobs = true);
  [[nodiscard]] Result<report::SeriesOptions> series_options() const;
  /// Threads for the runs, validated: 1 .. 256.
  [[nodiscard]] Result<unsigned> threads() const;
  /// The progress display of the command's runs, run k weighing weights[k] (its predicted
  /// duration, or 1 each).
  [[nodiscard]] std::unique_ptr<CommandProgress> progress(const std::string& command,
                                                          std::vector<double> weights) const;
  /// The progress printer of the command (null with --quiet).
  [[nodiscard]] std::unique_ptr<TerminalProgress> printer(const std::string& command) const;
  /// The library's run settings, `observer` (from `printer`, may be null) told the progress.
  [[nodiscard]] Result<run::RunSettings> settings(run::ProgressObserver* observer) const;
  /// `command(q)`, a library call, with q.run = settings() and the progress of `name` printed
  /// while it runs (a settings error is returned without calling it).
  template <class Request, class Command>
  auto call(const std::string& name, Request& q, Command&& command) const -> decltype(command(q)) {
    const auto p = printer(name);
    auto s = settings(p.get());
    if (!s) return Unexpected{s.error()};
    q.run = *s;
    return command(q);
  }
};

/// The options of a command that simulates under a set of schemes into a results directory
/// (reversal, singularity, simulate): the controller, the machine, --scheme, --out and the
/// RunOptions.
struct SimulatingOptions {
  SmoothingOptions smoothing;
  MachineOptions machine;
  std::string scheme = "both";
  std::string out = "out";
  RunOptions run;
  /// The controller, the machine, then add_outputs_to.
  void add_to(CLI::App& app);
  /// --scheme, --out and the RunOptions.
  void add_outputs_to(CLI::App& app);
};

}  // namespace rotsync::cli
