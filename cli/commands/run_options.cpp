#include "commands/run_options.hpp"

#include <fmt/format.h>

#include <cmath>

#include "commands/measure_common.hpp"
#include "rotsync/run/parallel.hpp"

namespace rotsync::cli {

namespace {
constexpr double k_max_jobs = 256;  ///< CLI-only settings: no library range
constexpr double k_max_series_every = 1e9;
}  // namespace

void RunOptions::add_to(CLI::App& app, bool with_series, bool with_jobs) {
  if (with_series) {
    add_text(app, "--series", series,
             "Time series of every run: csv, npz (numpy archive, one float64 array per column) "
             "or none",
             "FORMAT");
    app.add_option("--series-every", series_every,
                   "Keep every N-th cycle in the time series (1 .. 1e9); summaries use every "
                   "cycle")
        ->type_name("N")
        ->transform(whole_number(1, k_max_series_every))
        ->capture_default_str();
  }
  if (with_jobs) {
    app.add_option("--jobs", jobs,
                   fmt::format("Runs in parallel, 1 .. 256 (default: the machine's {} cores); "
                               "the output does not depend on it",
                               run::default_jobs()))
        ->type_name("N")
        ->transform(whole_number(1, k_max_jobs));
  }
  auto* q = app.add_flag("--quiet", quiet,
                         "No progress on stderr (shown by default for runs predicted to take "
                         "over 2 s: docs/progress.md)");
  app.add_flag("--progress", progress_always, "Show progress also for short runs")->excludes(q);
}

void SimulatingOptions::add_to(CLI::App& app) {
  smoothing.add_to(app);
  machine.add_to(app);
  add_outputs_to(app);
}

void SimulatingOptions::add_outputs_to(CLI::App& app) {
  add_text(app, "--scheme", scheme, "Smoothing scheme: mcs, wcs, planned, both (mcs, wcs) or all",
           "SCHEME");
  add_output_dir(app, out);
  run.add_to(app);
}

Result<report::SeriesOptions> RunOptions::series_options() const {
  report::SeriesOptions o;
  auto f = report::parse_series_format(series);
  if (!f) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--series must be csv, npz or none (got '{}')", series));
  }
  o.format = *f;
  o.every = series_every;
  return o;
}

Result<unsigned> RunOptions::threads() const { return jobs ? *jobs : run::default_jobs(); }

}  // namespace rotsync::cli

namespace rotsync::cli {

std::unique_ptr<CommandProgress> RunOptions::progress(const std::string& command,
                                                      std::vector<double> weights) const {
  return std::make_unique<CommandProgress>("rotsync " + command, std::move(weights), quiet,
                                           progress_always);
}

}  // namespace rotsync::cli

namespace rotsync::cli {

std::unique_ptr<TerminalProgress> RunOptions::printer(const std::string& command) const {
  if (quiet) return nullptr;
  return std::make_unique<TerminalProgress>("rotsync " + command, stderr_is_terminal());
}

Result<run::RunSettings> RunOptions::settings(run::ProgressObserver* observer) const {
  run::RunSettings s;
  auto series_opts = series_options();
  if (!series_opts) return Unexpected{series_opts.error()};
  s.series = *series_opts;
  auto t = threads();
  if (!t) return Unexpected{t.error()};
  s.threads = *t;
  s.observer = observer;
  if (progress_always) s.progress.show_after_s = 0.0;
  return s;
}

}  // namespace rotsync::cli
