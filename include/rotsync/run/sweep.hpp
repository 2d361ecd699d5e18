#pragma once
/// \file sweep.hpp
/// The reversal test over machines × filter settings × feeds × schemes, on several threads.

#include <cstddef>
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
[[nodiscard]] Result<report::SweepTable> sweep_table(const SweepSpec& spec,
                                                     const std::vector<SweepRun>& runs,
                                                     const std::vector<std::string>& labels,
                                                     bool accdec,
                                                     const std::vector<std::vector<std::string>>& warnings);

}  // namespace rotsync::run
