#include "rotsync/run/sweep.hpp"

#include <fmt/format.h>

#include <exception>
#include <nlohmann/json.hpp>
#include <thread>

#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/wire_json.hpp"
#include "rotsync/run/dask.hpp"
#include "rotsync/run/jobs.hpp"

namespace rotsync::run {

namespace {

Result<void> check_spec(const SweepSpec& spec) {
  if (spec.tests.size() != spec.machines.size()) {
    return fail(ErrorCode::InvalidArgument, fmt::format("sweep: {} machines but tests for {}",
                                                        spec.machines.size(), spec.tests.size()));
  }
  return {};
}

}  // namespace

std::vector<double> sweep_weights(const SweepSpec& spec) {
  std::vector<double> w;
  if (!check_spec(spec)) return w;
  for (std::size_t mi = 0; mi < spec.machines.size(); ++mi)
    for (std::size_t fi = 0; fi < spec.filters.size(); ++fi)
      for (const auto& t : spec.tests[mi])
        for (std::size_t s = 0; s < spec.schemes.size(); ++s) {
          w.push_back(t.feed_mm_min > 0.0 ? t.length_mm / mm_per_min_to_mm_per_s(t.feed_mm_min)
                                          : 0.0);
        }
  return w;
}

std::vector<SweepRun> sweep_jobs(const SweepSpec& spec) {
  std::vector<SweepRun> runs;
  if (!check_spec(spec)) return runs;
  for (std::size_t mi = 0; mi < spec.machines.size(); ++mi)
    for (std::size_t fi = 0; fi < spec.filters.size(); ++fi)
      for (std::size_t v = 0; v < spec.tests[mi].size(); ++v)
        for (std::size_t s = 0; s < spec.schemes.size(); ++s)
          runs.push_back({mi, fi, v, s, {}, {}});
  return runs;
}

Result<SweepRun> run_sweep_job(const SweepSpec& spec, const SweepRun& job,
                               const CycleProgress& cycles) {
  ROTSYNC_TRY(check_spec(spec));
  if (job.machine >= spec.machines.size() || job.filter >= spec.filters.size() ||
      job.feed >= spec.tests[job.machine].size() || job.scheme >= spec.schemes.size() ||
      (!spec.sims.empty() &&
       (job.machine >= spec.sims.size() || job.filter >= spec.sims[job.machine].size()))) {
    return fail(ErrorCode::InvalidArgument, "sweep: a job outside the spec's grid");
  }
  SweepRun r = job;
  SimConfig sim = spec.sims.empty() ? SimConfig{} : spec.sims[r.machine][r.filter];
  sim.scheme = spec.schemes[r.scheme];
  sim.filter = spec.filters[r.filter];
  if (cycles) sim.progress = cycles;
  const kinematics::Machine& machine = spec.machines[r.machine];
  const testpiece::ReversalConfig& test = spec.tests[r.machine][r.feed];
  analysis::AxisLoadAccumulator loads(machine, sim.filter.cycle_s);
  auto got = analysis::run_reversal(test, machine, sim, [&](const Sample& s) { loads.add(s); });
  if (!got) {
    Error e = got.error();
    e.message =
        fmt::format("machine '{}', filter {}, feed {:g} mm/min, scheme {}: {}", machine.name,
                    r.filter + 1, test.feed_mm_min, smoothing::to_string(sim.scheme), e.message);
    return Unexpected{std::move(e)};
  }
  r.summary = *got;
  r.loads = loads.finish();
  return r;
}

std::string sweep_run_json(const SweepRun& run) {
  const nlohmann::json j = {{"machine", run.machine},
                            {"filter", run.filter},
                            {"feed", run.feed},
                            {"scheme", run.scheme},
                            {"summary", report::wire_json(run.summary)},
                            {"loads", report::wire_json(run.loads)}};
  return j.dump() + "\n";
}

Result<SweepRun> sweep_run_from_json(std::string_view text) {
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    return fail(ErrorCode::Parse, "a sweep run as JSON: not a JSON object");
  }
  SweepRun r;
  try {
    r.machine = j.at("machine").get<std::size_t>();
    r.filter = j.at("filter").get<std::size_t>();
    r.feed = j.at("feed").get<std::size_t>();
    r.scheme = j.at("scheme").get<std::size_t>();
  } catch (const nlohmann::json::exception& e) {
    return fail(ErrorCode::Parse, fmt::format("a sweep run as JSON: {}", e.what()));
  }
  auto summary = report::reversal_summary_from_wire(j.value("summary", nlohmann::json()));
  if (!summary) return Unexpected{summary.error()};
  auto loads = report::axis_loads_from_wire(j.value("loads", nlohmann::json()));
  if (!loads) return Unexpected{loads.error()};
  r.summary = std::move(*summary);
  r.loads = std::move(*loads);
  return r;
}

namespace {

/// The jobs on a Dask cluster; each run's indices must be its job's.
Result<std::vector<SweepRun>> run_sweep_on_dask(const SweepRequest& request) {
  const std::vector<SweepRun> jobs = sweep_jobs(request.spec);
  std::vector<std::vector<std::string>> commands;
  for (std::size_t k = 0; k < jobs.size(); ++k) commands.push_back(request.worker_command(k));
  std::error_code ec;
  auto outs = run_on_dask(request.scheduler, commands, std::filesystem::current_path(ec));
  if (!outs) return Unexpected{outs.error()};
  std::vector<SweepRun> runs;
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    auto r = sweep_run_from_json((*outs)[k]);
    if (!r) return Unexpected{r.error()};
    const SweepRun& want = jobs[k];
    if (r->machine != want.machine || r->filter != want.filter || r->feed != want.feed ||
        r->scheme != want.scheme) {
      return fail(ErrorCode::Io, fmt::format("Dask scheduler {}: job {} sent another job's run",
                                             request.scheduler, k));
    }
    runs.push_back(std::move(*r));
  }
  return runs;
}

}  // namespace

Result<std::vector<SweepRun>> run_sweep(const SweepSpec& spec, ProgressMeter* progress) {
  ROTSYNC_TRY(check_spec(spec));
  std::vector<SweepRun> runs = sweep_jobs(spec);
  // Job k reads its own row (the settings) before its result replaces it.
  ROTSYNC_TRY(run_into(runs, spec.threads, progress, [&](std::size_t k, const CycleProgress& cp) {
    return run_sweep_job(spec, runs[k], cp);
  }));
  return runs;
}

Result<report::SweepTable> sweep_table(const SweepSpec& spec, const std::vector<SweepRun>& runs,
                                       const std::vector<std::string>& labels, bool accdec,
                                       const std::vector<std::vector<std::string>>& warnings) {
  if (labels.size() != spec.filters.size()) {
    return fail(ErrorCode::InvalidArgument, fmt::format("sweep: {} filter settings but {} labels",
                                                        spec.filters.size(), labels.size()));
  }
  report::SweepTable t;
  for (const auto& m : spec.machines) t.machines.push_back(m.name);
  t.filters = labels;
  if (!spec.tests.empty()) {
    for (const auto& test : spec.tests.front()) t.feeds_mm_min.push_back(test.feed_mm_min);
  }
  t.schemes = spec.schemes;
  for (const SweepRun& r : runs) {
    report::SweepTable::Cell c{r.machine, r.filter, r.feed, r.scheme, {}};
    report::ReversalRun& rr = c.run;
    rr.test = spec.tests[r.machine][r.feed];
    rr.scheme = spec.schemes[r.scheme];
    SimConfig sim = spec.sims.empty() ? SimConfig{} : spec.sims[r.machine][r.filter];
    sim.filter = spec.filters[r.filter];
    auto resolved = resolve_feed(sim, mm_per_min_to_mm_per_s(rr.test.feed_mm_min));
    if (!resolved) return Unexpected{resolved.error()};
    rr.filter = resolved->filter;
    rr.machine = spec.machines[r.machine].name;
    rr.summary = r.summary;
    rr.loads = r.loads;
    if (accdec) rr.accdec = labels[r.filter];
    rr.filter_label = labels[r.filter];
    if (r.machine < warnings.size()) rr.warnings = warnings[r.machine];
    t.cells.push_back(std::move(c));
  }
  return t;
}

namespace {

/// The runs of a sweep, here or on its Dask cluster.
Result<std::vector<SweepRun>> sweep_runs(const SweepRequest& request, ProgressMeter* progress) {
  return request.scheduler.empty() ? run_sweep(request.spec, progress) : run_sweep_on_dask(request);
}

}  // namespace

Result<SweepOutcome> sweep(const SweepRequest& request, ProgressMeter* progress) {
  auto out_dir =
      report::OutputDir::create(request.out, request.out_name);  // one set: docs/errors.md
  if (!out_dir) return Unexpected{out_dir.error()};
  const std::filesystem::path dir = out_dir->path();  // temporary until committed
  const unsigned processes =
      request.plots && request.plot_processes
          ? thread_count(sweep_jobs(request.spec).size(), request.spec.threads)
          : 1;
  // The runs, their table, sweep.csv and summary.json.
  Result<report::SweepTable> table = report::SweepTable{};
  const auto tabulate = [&]() -> Result<void> {
    auto runs = sweep_runs(request, progress);
    if (progress) progress->finish();
    if (!runs) return Unexpected{runs.error()};
    table = sweep_table(request.spec, *runs, request.labels, request.accdec, request.warnings);
    if (!table) return Unexpected{table.error()};
    ROTSYNC_TRY(report::write_file_atomic(dir / "sweep.csv", report::sweep_csv(*table)));
    return report::write_file_atomic(dir / "summary.json", report::sweep_summary_json(*table));
  };
  // With copies to draw the heat maps (draw_heatmaps), the runs and the tables go on threads
  // of their own while this thread loads PLplot and its fonts (warm_up_plots): pango keeps
  // its fonts per thread, and a copy (fork) is a copy of this thread, so this thread's are
  // the ones a copy and this process draw with. One process: the runs, the tables, then the
  // libraries at the first map.
  Result<void> tabulated;
  bool plots = false;
  Result<void> warmed;
  if (processes > 1) {
    std::exception_ptr thrown;  // what the runs threw, thrown again here
    std::thread runner([&] {
      try {
        tabulated = tabulate();
      } catch (...) {
        thrown = std::current_exception();
      }
    });
    plots = report::plots_available();  // loads the libraries (or finds one missing)
    if (plots) warmed = report::warm_up_plots();
    runner.join();
    if (thrown) std::rethrow_exception(thrown);
  } else {
    tabulated = tabulate();
    plots = request.plots && report::plots_available();
  }
  ROTSYNC_TRY(tabulated);
  ROTSYNC_TRY(warmed);
  SweepOutcome o;
  o.table = std::move(*table);
  o.runs = o.table.cells.size();
  o.threads = thread_count(o.runs, request.spec.threads);
  if (plots) {
    const auto maps = report::sweep_heatmaps(o.table);
    ROTSYNC_TRY(draw_heatmaps(maps, dir, processes));
    o.heatmaps = maps.size();
  }
  ROTSYNC_TRY(out_dir->commit());
  for (const auto& c : o.table.cells)
    o.violations += c.run.loads ? c.run.loads->violations.size() : 0;
  return o;
}

}  // namespace rotsync::run
