// rotsync singularity: the near-singularity test (paper §5, Fig. 15-17) under MCS and/or
// WCS smoothing, with axis loads and, for WCS, the feed that keeps every axis within limits.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "commands/commands.hpp"
#include "commands/singularity_options.hpp"
#include "rotsync/analysis/singularity.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/report/singularity_report.hpp"

namespace rotsync::cli {
namespace {

struct SingularityOptions {
  SingularityTestOptions test;
  std::string scheme = "both";
  std::string out = "out";
  bool no_feed_limit = false;
  SmoothingOptions smoothing;
  MachineOptions machine;
};

int run(const SingularityOptions& o) {
  auto tr = o.test.config();
  if (!tr) return report_error(tr.error());
  const testpiece::SingularityConfig& t = *tr;
  auto ik = o.test.ik();
  if (!ik) return report_error(ik.error());
  auto schemes = parse_schemes(o.scheme);
  if (!schemes) return report_error(schemes.error());
  auto filter = o.smoothing.filter();
  if (!filter) return report_error(filter.error());
  auto machine_r = o.machine.resolve();
  if (!machine_r) return report_error(machine_r.error());
  const kinematics::Machine& machine = *machine_r;
  auto base_sim = o.smoothing.sim_config(machine);  // --accdec/--axis-accdec/--servo
  if (!base_sim) return report_error(base_sim.error());
  const std::filesystem::path target(o.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed

  report::SingularityReport rep;
  rep.test = t;
  rep.filter = *filter;
  rep.machine = machine;
  rep.ik = *ik;
  std::vector<report::SeriesWriter> series;
  for (smoothing::Scheme sch : *schemes) {
    report::SingularityRun run;
    run.scheme = sch;
    run.series_file = fmt::format("singularity_{}.csv", to_string(sch));
    auto w = report::SeriesWriter::open(dir / run.series_file, machine, base_sim->servo.has_value());
    if (!w) return report_error(w.error());
    SimConfig sim = *base_sim;
    sim.scheme = sch;
    sim.ik = rep.ik;
    auto s = analysis::run_singularity(t, machine, sim, [&](const Sample& smp) { w->add(smp); },
                                       !o.no_feed_limit);
    if (!s) return report_error(s.error());
    run.summary = *s;
    rep.runs.push_back(std::move(run));
    series.push_back(std::move(*w));
  }
  for (auto& w : series) {
    if (auto c = w.commit(); !c) return report_error(c.error());
  }
  if (auto c = report::write_file_atomic(dir / "summary.json", report::singularity_summary_json(rep)); !c) {
    return report_error(c.error());
  }
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  std::fputs(report::singularity_table(rep).c_str(), stdout);
  for (const auto& run : rep.runs) {
    for (const auto& v : run.summary.loads.violations) {
      std::printf("%s: %s\n", std::string(to_string(run.scheme)).c_str(), v.c_str());
    }
  }
  std::printf("contour error = distance of the tool (ball centre) to the path; surface = its "
              "component along the surface normal\nwrote %s and %zu time series to %s\n",
              (target / "summary.json").c_str(), series.size(), target.c_str());
  return k_exit_ok;
}

}  // namespace

void add_singularity_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<SingularityOptions>();
  CLI::App* sub = app.add_subcommand(
      "singularity",
      "Simulate the near-singularity test (paper §5, Fig. 15-17) under MCS and/or WCS smoothing");
  opts->test.add_to(*sub);
  opts->smoothing.add_to(*sub);
  opts->machine.add_to(*sub);
  sub->add_option("--scheme", opts->scheme, "Smoothing scheme: mcs, wcs or both")
      ->capture_default_str();
  sub->add_option("--out", opts->out, "Output directory")->capture_default_str();
  sub->add_flag("--no-feed-limit", opts->no_feed_limit,
                "WCS: skip the search of the feed that keeps every axis within its limits");
  sub->callback([opts, &action] { action = [opts] { return run(*opts); }; });
}

}  // namespace rotsync::cli
