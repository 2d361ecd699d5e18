// rotsync singularity: the near-singularity test (paper §5, Fig. 15-17) under MCS and/or
// WCS smoothing, with axis loads and, for WCS, the feed that keeps every axis within limits.
#include "rotsync/analysis/singularity.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands/commands.hpp"
#include "commands/run_options.hpp"
#include "commands/singularity_options.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/report/singularity_report.hpp"
#include "rotsync/run/jobs.hpp"

namespace rotsync::cli {
namespace {

struct SingularityOptions {
  SingularityTestOptions test;
  bool no_feed_limit = false;
  SimulatingOptions sim;
};

int run(const SingularityOptions& o) {
  auto tr = o.test.config();
  if (!tr) return report_error(tr.error());
  const testpiece::SingularityConfig& t = *tr;
  auto ik = o.test.ik();
  if (!ik) return report_error(ik.error());
  auto schemes = parse_schemes(o.sim.scheme);
  if (!schemes) return report_error(schemes.error());
  auto filter = o.sim.smoothing.filter();
  if (!filter) return report_error(filter.error());
  auto machine_r = o.sim.machine.resolve();
  if (!machine_r) return report_error(machine_r.error());
  const kinematics::Machine& machine = *machine_r;
  auto base_sim = o.sim.smoothing.sim_config(machine);  // --accdec/--axis-accdec/--servo
  if (!base_sim) return report_error(base_sim.error());
  const std::filesystem::path target(o.sim.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed

  report::SingularityReport rep;
  rep.test = t;
  rep.filter = *filter;
  rep.machine = machine;
  rep.ik = *ik;
  const auto printer = o.sim.run.printer("singularity");
  auto settings = o.sim.run.settings(printer.get());
  if (!settings) return report_error(settings.error());
  // One job per scheme, in parallel; each fills its own slot.
  struct Job {
    smoothing::Scheme scheme;
    std::optional<report::SingularityRun> run;
    std::optional<report::SeriesWriter> series;
    std::optional<Error> error;
  };
  std::vector<Job> jobs;
  for (smoothing::Scheme sch : *schemes) jobs.push_back(Job{sch, {}, {}, {}});
  auto run_one = [&](Job& job, const CycleProgress& cycles) -> Result<void> {
    auto w = report::SeriesWriter::open(dir, fmt::format("singularity_{}", to_string(job.scheme)),
                                        machine, base_sim->servo.has_value(), settings->series);
    if (!w) return Unexpected{w.error()};
    SimConfig sim = *base_sim;
    sim.scheme = job.scheme;
    sim.ik = rep.ik;
    sim.progress = cycles;
    auto s = analysis::run_singularity(
        t, machine, sim, [&](const Sample& smp) { w->add(smp); }, !o.no_feed_limit);
    if (!s) return Unexpected{s.error()};
    job.run = report::SingularityRun{job.scheme, *s, w->file_name()};
    job.series = std::move(*w);
    return {};
  };
  run::run_jobs(jobs.size(), *settings, {}, [&](std::size_t i, const CycleProgress& cycles) {
    if (auto r = run_one(jobs[i], cycles); !r) jobs[i].error = r.error();
  });
  std::size_t n_series = 0;
  for (Job& job : jobs) {  // the first failure in run order, whatever the thread count
    if (job.error) return report_error(*job.error);
    rep.runs.push_back(std::move(*job.run));
  }
  for (Job& job : jobs) n_series += job.series->file_name().empty() ? 0 : 1;
  if (auto c = report::commit_outputs(*out_dir, jobs, report::singularity_summary_json(rep)); !c) {
    return report_error(c.error());
  }
  std::fputs(report::singularity_table(rep).c_str(), stdout);
  for (const auto& run : rep.runs) {
    for (const auto& v : run.summary.loads.violations) {
      std::printf("%s: %s\n", std::string(to_string(run.scheme)).c_str(), v.c_str());
    }
  }
  std::printf(
      "contour error = distance of the tool (ball centre) to the path; surface = its "
      "component along the surface normal\nwrote %s and %zu time series to %s\n",
      (target / "summary.json").c_str(), n_series, target.c_str());
  return k_exit_ok;
}

void declare(CLI::App& sub, SingularityOptions& o) {
  sub.description(
      "Simulate the near-singularity test (paper §5, Fig. 15-17) under MCS and/or WCS smoothing");
  o.test.add_to(sub);
  o.sim.add_to(sub);
  sub.add_flag("--no-feed-limit", o.no_feed_limit,
               "WCS: skip the search of the feed that keeps every axis within its limits");
}

}  // namespace

void add_singularity_command(CLI::App& app, Action& action) {
  add_command(app, action, "singularity", run, declare);
}

}  // namespace rotsync::cli
