// run::tradeoff: a whole `rotsync tradeoff` (the program read, the runs here or on a Dask
// cluster, the outputs written as one set).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/wire_json.hpp"
#include "rotsync/run/dask.hpp"
#include "rotsync/run/program.hpp"
#include "rotsync/run/tradeoff.hpp"
#include "rotsync/testpiece/markers.hpp"

namespace rotsync::run {
namespace {

/// The request's path and how each run simulates it; the report without its points.
struct Subject {
  std::optional<nc::Program> program;
  std::optional<Path> path;
  std::optional<testpiece::ReversalConfig> reversal;
  SimConfig base;
  report::TradeoffReport report;
  [[nodiscard]] TradeoffSimulation simulation(const kinematics::Machine& m) const {
    if (program) {
      return [this, &m](const SimConfig& sim, const SampleSink& sink) -> Result<SimStats> {
        auto r = simulate_program(*program, m, sim, sink, reversal);
        if (!r) return Unexpected{r.error()};
        return r->stats;
      };
    }
    return [this, &m](const SimConfig& sim, const SampleSink& sink) {
      return rotsync::simulate(*path, m, sim, sink);
    };
  }
};

Result<Subject> subject(const TradeoffRequest& q) {
  Subject s;
  s.report.machine = q.machine.name;
  s.report.filter = q.base.filter;
  s.base = q.base;
  if (!q.program.empty()) {
    nc::ReadOptions ro;
    ro.dialect = q.dialect;
    ro.machine = q.machine;
    auto p = nc::read_program_file(q.program, ro);
    if (!p) return Unexpected{p.error()};
    s.program = std::move(*p);
    s.reversal = testpiece::find_reversal_marker(s.program->header_comments);
    s.report.program = q.program.string();
    s.report.test = s.reversal;
    return s;
  }
  if (!q.test) return fail(ErrorCode::InvalidArgument, "tradeoff: neither a test nor a program");
  ROTSYNC_TRY(testpiece::validate(*q.test, q.machine));
  auto path = testpiece::reversal_path(*q.test, q.machine);
  if (!path) return Unexpected{path.error()};
  s.path = std::move(*path);
  s.base = analysis::reversal_sim_config(*q.test, q.base);
  s.report.test = q.test;
  return s;
}

Result<std::vector<analysis::TradeoffPoint>> points_on_dask(const TradeoffRequest& q,
                                                            std::size_t n) {
  std::vector<std::vector<std::string>> commands;
  for (std::size_t k = 0; k < n; ++k) commands.push_back(q.worker_command(k));
  std::error_code ec;
  auto outs = run_on_dask(q.scheduler, commands, std::filesystem::current_path(ec));
  if (!outs) return Unexpected{outs.error()};
  std::vector<analysis::TradeoffPoint> points;
  for (const auto& text : *outs) {
    auto p = report::tradeoff_point_from_wire(nlohmann::json::parse(text, nullptr, false));
    if (!p) return Unexpected{p.error()};
    points.push_back(std::move(*p));
  }
  analysis::mark_pareto_front(points);
  return points;
}

}  // namespace

Result<analysis::TradeoffPoint> tradeoff_job(const TradeoffRequest& request, std::size_t k) {
  ROTSYNC_TRY(validate(request.spec));
  auto s = subject(request);
  if (!s) return Unexpected{s.error()};
  auto jobs = tradeoff_jobs(s->base, request.spec);
  if (!jobs) return Unexpected{jobs.error()};
  if (k >= jobs->size()) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("tradeoff: job must be in [0, {}) (got {})", jobs->size(), k));
  }
  return run_tradeoff_job(s->simulation(request.machine), request.machine, (*jobs)[k]);
}

Result<report::TradeoffReport> tradeoff_report(const TradeoffRequest& request,
                                               std::vector<analysis::TradeoffPoint> points) {
  if (points.size() != tradeoff_runs(request.spec)) {
    return fail(
        ErrorCode::InvalidArgument,
        fmt::format("tradeoff: {} points for {} runs", points.size(), tradeoff_runs(request.spec)));
  }
  auto s = subject(request);
  if (!s) return Unexpected{s.error()};
  analysis::mark_pareto_front(points);
  s->report.points = std::move(points);
  return std::move(s->report);
}

Result<TradeoffOutcome> tradeoff(const TradeoffRequest& request, ProgressMeter* progress) {
  auto valid = validate(request.spec);
  auto s = valid ? subject(request) : Result<Subject>{Unexpected{valid.error()}};
  if (!s) {
    if (progress) progress->finish();
    return Unexpected{s.error()};
  }
  std::optional<report::OutputDir> out;
  if (!request.out.empty()) {
    auto o = report::OutputDir::create(request.out, request.out_name);  // one set
    if (!o) return Unexpected{o.error()};
    out.emplace(std::move(*o));
  }
  auto points = request.scheduler.empty()
                    ? run_tradeoff(s->simulation(request.machine), request.machine, s->base,
                                   request.spec, progress)
                    : points_on_dask(request, tradeoff_runs(request.spec));
  if (progress) progress->finish();
  if (!points) return Unexpected{points.error()};
  TradeoffOutcome o;
  o.report = std::move(s->report);
  o.report.points = std::move(*points);
  if (!out) return o;
  const std::filesystem::path dir = out->path();  // temporary until committed
  ROTSYNC_TRY(report::write_file_atomic(dir / "tradeoff.json", report::tradeoff_json(o.report)));
  ROTSYNC_TRY(report::write_file_atomic(dir / "tradeoff.csv", report::tradeoff_csv(o.report)));
  if (request.plots && report::plots_available()) {
    ROTSYNC_TRY(report::write_tradeoff_figure(o.report, dir / "tradeoff"));
    o.figure = true;
  }
  ROTSYNC_TRY(out->commit());
  return o;
}

}  // namespace rotsync::run
