#pragma once
/// \file sweep.hpp
/// The reversal test over machines × filter settings × feeds × schemes, on several threads.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/report/sweep_report.hpp"
#include "rotsync/run/parallel.hpp"
#include "rotsync/run/progress.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/smoothing/scheme.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::run {

/// What to sweep. `tests[m][f]` is the test of feed f on machine m (the machines may need
/// different offsets or peaks, so each has its own).
struct SweepSpec {
  std::vector<kinematics::Machine> machines;
  std::vector<smoothing::FilterConfig> filters;
  std::vector<std::vector<testpiece::ReversalConfig>> tests;
  std::vector<smoothing::Scheme> schemes;
  unsigned threads = 0;  ///< 0 = every core
  /// Optional controller model per machine x filter (servos, per-axis chains, max_cycles);
  /// empty: the defaults. Its `filter` is replaced by `filters[i]`, its scheme by the run's.
  std::vector<std::vector<SimConfig>> sims;
};

/// One run of the sweep: indices into the spec and its summary.
struct SweepRun {
  std::size_t machine = 0, filter = 0, feed = 0, scheme = 0;
  analysis::ReversalSummary summary;
  analysis::AxisLoads loads;  ///< of the commands (violations become the run's warnings)
};

/// The share of the work of every run, in the order of run_sweep: its motion time, s (the
/// weights of a ProgressMeter for `run_sweep`).
[[nodiscard]] std::vector<double> sweep_weights(const SweepSpec& spec);

/// The jobs of a sweep, one per combination, in the order machine, filter, feed, scheme (the
/// last varies fastest): their indices, no results yet. Empty for an inconsistent spec.
[[nodiscard]] std::vector<SweepRun> sweep_jobs(const SweepSpec& spec);

/// One job of `sweep_jobs(spec)` (its indices; the results are ignored): the run, with its
/// summary and loads. Runs on its own (a worker of a cluster can run it from the spec alone).
/// `cycles`, if set, is told of its cycles. The error names the machine, filter and feed.
[[nodiscard]] Result<SweepRun> run_sweep_job(const SweepSpec& spec, const SweepRun& job,
                                             const CycleProgress& cycles = {});

/// A run as one line of exact JSON (report/wire_json.hpp), for sending it between processes:
/// {"machine", "filter", "feed", "scheme" (indices), "summary", "loads"}; and back (an error
/// naming what is wrong).
[[nodiscard]] std::string sweep_run_json(const SweepRun& run);
[[nodiscard]] Result<SweepRun> sweep_run_from_json(std::string_view text);

/// Every combination, in the order machine, filter, feed, scheme (the last varies fastest),
/// whatever the number of threads. The first failing run's error (naming its machine, filter
/// and feed) if any fails. `progress`, if given, is told of every run's cycles (made with
/// `sweep_weights(spec)`); the caller ends it (`finish`).
[[nodiscard]] Result<std::vector<SweepRun>> run_sweep(const SweepSpec& spec,
                                                      ProgressMeter* progress = nullptr);

/// The runs as the report layer's table (the writer of `rotsync reversal`'s summary.json):
/// `labels[f]` names filter setting f as given; with `accdec` the labels are --accdec specs
/// (each record then also has the resolved stages and the kernel's moments); `warnings[m]`
/// (may be empty) are kept in every run of machine m.
[[nodiscard]] Result<report::SweepTable> sweep_table(
    const SweepSpec& spec, const std::vector<SweepRun>& runs,
    const std::vector<std::string>& labels, bool accdec,
    const std::vector<std::vector<std::string>>& warnings);

/// A whole `rotsync sweep`: the runs, then the output directory (sweep.csv, summary.json and
/// the heat maps, written as one set: report::OutputDir).
struct SweepRequest {
  SweepSpec spec;                   ///< its `threads` also sets the processes drawing the heat maps
  std::vector<std::string> labels;  ///< per filter setting, as given (sweep_table)
  bool accdec = false;              ///< the labels are --accdec specs (sweep_table)
  std::vector<std::vector<std::string>> warnings;  ///< per machine, may be empty (sweep_table)
  std::filesystem::path out = "sweep";             ///< the output directory
  std::string out_name = "out";  ///< what errors about `out` call it (a front end: its flag)
  bool plots = true;             ///< heat maps, if this build has PLplot
  /// Draw shares of the heat maps in copies of this process (fork: draw_heatmaps), as many as
  /// `spec.threads`; for a program whose other threads hold no locks at the end of the runs
  /// (the CLI). False: every heat map drawn in this process.
  bool plot_processes = false;
  /// Run the jobs on the Dask cluster of this scheduler (run_on_dask) instead of here: job k
  /// is the command `worker_command(k)`, which must print `sweep_run_json` of
  /// `run_sweep_job(spec, sweep_jobs(spec)[k])` (the CLI: its own command line). Empty: here.
  std::string scheduler;
  std::function<std::vector<std::string>(std::size_t)> worker_command;
};

/// What `sweep` did.
struct SweepOutcome {
  report::SweepTable table;
  std::size_t runs = 0;
  unsigned threads = 1;        ///< threads the runs used
  std::size_t heatmaps = 0;    ///< heat maps written (each as PNG and SVG)
  std::size_t violations = 0;  ///< axis-limit violations over every run
};

/// Run the sweep on `spec.threads` threads, then write its outputs into `out`: the tables
/// and the heat maps (on as many processes as threads with `plot_processes`: draw_heatmaps),
/// the same files whatever the number of threads. Nothing is written if a run fails.
/// `progress` as for `run_sweep` (ended here).
[[nodiscard]] Result<SweepOutcome> sweep(const SweepRequest& request,
                                         ProgressMeter* progress = nullptr);

/// Draw `maps` into `dir` (file names: their `file_base`) on `processes` processes (PLplot
/// draws one figure at a time per process): map k by process k % n, 0 this one, the others
/// copies of it (fork, no exec: they start with what this thread has loaded,
/// report::warm_up_plots) that draw their share and end, sending back their first error.
/// Forks only once this process has one thread (its other threads are waited
/// for, up to 2 s; else every map is drawn here). The first error.
[[nodiscard]] Result<void> draw_heatmaps(const std::vector<report::SweepHeatMap>& maps,
                                         const std::filesystem::path& dir, unsigned processes);

}  // namespace rotsync::run
