#pragma once
/// \file tradeoff.hpp
/// The time/error trade-off of one path at its programmed feeds (`rotsync tradeoff`): MCS
/// smoothing with every time constant scaled over a range, the ideal WCS scheme, and the
/// planned scheme over pairs of tip and rotary tolerances, each run once (on several
/// threads) with its settled time, max contour error and axis loads; then the Pareto front
/// of the feasible runs (analysis/tradeoff.hpp).

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "rotsync/analysis/tradeoff.hpp"
#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/path.hpp"
#include "rotsync/report/tradeoff_report.hpp"
#include "rotsync/run/parallel.hpp"
#include "rotsync/run/progress.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::run {

/// What to run.
struct TradeoffSpec {
  /// MCS: factors on every time constant of the chains (constant-acceleration stages: the
  /// acceleration divided by it), each in [0.01, 100]; 1 to 64 of them. The scaled
  /// chains must still be valid (every time constant >= the cycle).
  std::vector<double> filter_scales{0.125, 0.25, 0.5, 1.0, 2.0};
  bool wcs = true;  ///< one run of the ideal WCS scheme with the chains as given
  /// Planned: run i takes the pair (tolerances_mm[i], rotary_tolerances_rad[i]); a list of
  /// one value pairs with every value of the other. Each within the planner's ranges
  /// (interp::PlannerConfig); 0 to 64 values each (both empty: no planned run).
  std::vector<double> tolerances_mm{0.0, 0.001, 0.01, 0.1};
  std::vector<double> rotary_tolerances_rad{0.0, 0.01 * 3.14159265358979323846 / 180.0,
                                            0.1 * 3.14159265358979323846 / 180.0,
                                            1.0 * 3.14159265358979323846 / 180.0};
  unsigned threads = 0;  ///< 0 = every core
};

/// Check the ranges above. Errors name the field ("filter_scales", "tolerances_mm",
/// "rotary_tolerances_rad").
[[nodiscard]] Result<void> validate(const TradeoffSpec& spec);

/// `cfg` with every time constant of its chains (shared and per axis) multiplied by `scale`.
[[nodiscard]] SimConfig scale_filters(SimConfig cfg, double scale);

/// One simulation of the path under a config (scheme and chains set by the trade-off);
/// returns its statistics, `max_abs_error_mm` being the contour error the trade-off uses.
using TradeoffSimulation = std::function<Result<SimStats>(const SimConfig&, const SampleSink&)>;

/// Runs of `spec`: MCS scales + WCS (if on) + planned pairs (the weights of a ProgressMeter
/// for `run_tradeoff`, one each).
[[nodiscard]] std::size_t tradeoff_runs(const TradeoffSpec& spec);

/// One run of the trade-off: its point (scheme, scale or tolerances; no results yet) and the
/// controller model it runs with.
struct TradeoffJob {
  analysis::TradeoffPoint point;
  SimConfig sim;
};

/// The runs of `spec` on `base`, in the order of `run_tradeoff`, each config validated (the
/// error names the run; an MCS scale that makes the chain invalid: field "filter_scales").
[[nodiscard]] Result<std::vector<TradeoffJob>> tradeoff_jobs(const SimConfig& base,
                                                             const TradeoffSpec& spec);

/// One job: its point with the settled time, max error, loads and feasibility (not the
/// front: analysis::mark_pareto_front over every point). `cycles`, if set, is told of them.
[[nodiscard]] Result<analysis::TradeoffPoint> run_tradeoff_job(const TradeoffSimulation& simulate,
                                                               const kinematics::Machine& machine,
                                                               const TradeoffJob& job,
                                                               const CycleProgress& cycles = {});

/// `progress`, if given, is told of every run's cycles; the caller ends it (`finish`).
/// Every run of `spec` (order: MCS by scale as given, WCS, planned by pair), whatever the number of
/// threads, with the Pareto front marked. `base` gives the chains, servo, IK and error direction;
/// its scheme and planner tolerances are set per run. The first failing run's error (naming the
/// run) if any fails.
[[nodiscard]] Result<std::vector<analysis::TradeoffPoint>> run_tradeoff(
    const TradeoffSimulation& simulate, const kinematics::Machine& machine, const SimConfig& base,
    const TradeoffSpec& spec, ProgressMeter* progress = nullptr);

/// The trade-off of a path (the core `simulate`).
[[nodiscard]] Result<std::vector<analysis::TradeoffPoint>> run_tradeoff(
    const Path& path, const kinematics::Machine& machine, const SimConfig& base,
    const TradeoffSpec& spec, ProgressMeter* progress = nullptr);

/// The trade-off of a reversal test: its path, with the contour error signed along the
/// test's error direction (as `analysis::run_reversal`).
[[nodiscard]] Result<std::vector<analysis::TradeoffPoint>> run_tradeoff(
    const testpiece::ReversalConfig& test, const kinematics::Machine& machine,
    const SimConfig& base, const TradeoffSpec& spec, ProgressMeter* progress = nullptr);

/// The trade-off of a program (`simulate_program`: contour error of the feed moves only;
/// `reversal` as there).
[[nodiscard]] Result<std::vector<analysis::TradeoffPoint>> run_tradeoff(
    const nc::Program& program, const kinematics::Machine& machine, const SimConfig& base,
    const TradeoffSpec& spec, const std::optional<testpiece::ReversalConfig>& reversal,
    ProgressMeter* progress = nullptr);

/// A whole `rotsync tradeoff`: the runs for a reversal test or an NC program, then the output
/// directory (tradeoff.json, tradeoff.csv and the figure, written as one set).
struct TradeoffRequest {
  kinematics::Machine machine = kinematics::paper_machine();
  SimConfig base;     ///< chains, servo, IK (scheme and planner tolerances set per run)
  TradeoffSpec spec;  ///< its `threads` are the runs' threads
  std::optional<testpiece::ReversalConfig> test;  ///< the reversal test, if no program
  /// An NC program instead (read as `simulate` reads it, at its programmed feeds; a
  /// reversal-test header makes it that test).
  std::filesystem::path program;
  nc::Dialect dialect = nc::Dialect::Auto;
  std::filesystem::path out = "out";  ///< the output directory; empty: nothing written
  std::string out_name = "out";       ///< what errors about `out` call it
  bool plots = true;                  ///< the figure, if this build has PLplot
  /// Run the jobs on the Dask cluster of this scheduler (run_on_dask): job k is the command
  /// `worker_command(k)`, which must print `report::wire_json` of `tradeoff_job(request, k)`
  /// on one line. Empty: here.
  std::string scheduler;
  std::function<std::vector<std::string>(std::size_t)> worker_command;
};

/// What `tradeoff` did: the report (its points with the front) and whether the figure was
/// drawn.
struct TradeoffOutcome {
  report::TradeoffReport report;
  bool figure = false;
};

/// Read the program (if any), run every point (on `spec.threads` threads or the cluster),
/// mark the front, write the outputs. Nothing is written if a run fails. `progress` as for
/// `run_tradeoff` (ended here).
[[nodiscard]] Result<TradeoffOutcome> tradeoff(const TradeoffRequest& request,
                                               ProgressMeter* progress = nullptr);

/// Job k of the request (what a worker of a cluster runs): its point, not yet on a front.
[[nodiscard]] Result<analysis::TradeoffPoint> tradeoff_job(const TradeoffRequest& request,
                                                           std::size_t k);

/// The report `tradeoff` makes from points of `tradeoff_job(request, k)` for every k, in
/// order (e.g. from an executor's workers): the front marked, nothing written.
[[nodiscard]] Result<report::TradeoffReport> tradeoff_report(
    const TradeoffRequest& request, std::vector<analysis::TradeoffPoint> points);

}  // namespace rotsync::run
