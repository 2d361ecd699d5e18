// rotsync reversal: the paper's reversal test (§2, §4) at several feeds and schemes.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "commands/commands.hpp"
#include "commands/measure_common.hpp"
#include "commands/run_options.hpp"
#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/report/reversal_report.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/run/parallel.hpp"

namespace rotsync::cli {
namespace {

struct ReversalOptions {
  ReversalTestOptions test = [] {
    ReversalTestOptions t;
    t.feed = {3060, 7120, 9180};  // the paper's three feeds
    return t;
  }();
  std::string scheme = "both";
  std::string out = "out";
  bool feed_limit = false;
  SmoothingOptions smoothing;
  MachineOptions machine;
  RunOptions run;
};

int run(const ReversalOptions& o) {
  // 1. Parse and validate everything before writing anything.
  const std::vector<double>& feeds = o.test.feeds();
  auto schemes = parse_schemes(o.scheme);
  if (!schemes) return report_error(schemes.error());
  auto machine_r = o.machine.resolve();
  if (!machine_r) return report_error(machine_r.error());
  const kinematics::Machine& machine = *machine_r;
  auto base_sim = o.smoothing.sim_config(machine);
  if (!base_sim) return report_error(base_sim.error());

  std::vector<testpiece::ReversalConfig> tests;
  std::vector<std::string> warnings;
  for (double f : feeds) {
    auto tr = o.test.config(f, machine, warnings.empty() ? &warnings : nullptr);
    if (!tr) return report_error(tr.error());
    const testpiece::ReversalConfig& t = *tr;
    // Constant-acceleration stages must give valid time constants at every feed.
    if (auto r = resolve_feed(*base_sim, mm_per_min_to_mm_per_s(f)); !r) {
      Error e = std::move(r).error();
      e.message = fmt::format("--feed {:g} with --accdec: {}", f, e.message);
      return report_error(e);
    }
    tests.push_back(t);
  }
  for (const auto& w : warnings) std::fprintf(stderr, "rotsync: warning: %s\n", w.c_str());
  const std::filesystem::path target(o.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed

  auto series_opts = o.run.series_options();
  if (!series_opts) return report_error(series_opts.error());
  auto threads = o.run.threads();
  if (!threads) return report_error(threads.error());

  // 2. Run, in parallel (each job fills its own slot); outputs stay temporary until every
  //    run succeeded.
  struct Job {
    const testpiece::ReversalConfig* test = nullptr;
    smoothing::Scheme scheme = smoothing::Scheme::Mcs;
    report::ReversalRun run;
    std::optional<report::SeriesWriter> series;
    std::optional<Error> error;
  };
  std::vector<Job> jobs;
  for (const auto& t : tests) {
    for (smoothing::Scheme sch : *schemes) jobs.push_back(Job{&t, sch, {}, {}, {}});
  }
  std::vector<double> weights;  // each run's share of the work: its motion time
  for (const Job& job : jobs) {
    weights.push_back(job.test->length_mm / mm_per_min_to_mm_per_s(job.test->feed_mm_min));
  }
  const auto progress = o.run.progress("reversal", std::move(weights));
  const bool controller_options = !o.smoothing.accdec.empty() ||
                                  !o.smoothing.axis_accdec.empty() ||
                                  !o.smoothing.servo.empty() || !o.smoothing.axis_servo.empty();
  auto run_one = [&](Job& job, std::size_t i) -> Result<void> {
    const testpiece::ReversalConfig& t = *job.test;
    const smoothing::Scheme sch = job.scheme;
    report::ReversalRun& run = job.run;
    run.test = t;
    run.scheme = sch;
    run.filter = resolve_feed(*base_sim, mm_per_min_to_mm_per_s(t.feed_mm_min))->filter;
    // Only with controller-model options, so that plain runs keep the core's keys.
    if (controller_options) run.accdec = o.smoothing.describe();
    run.machine = machine.name;
    run.warnings = warnings;
    auto w = report::SeriesWriter::open(
        dir, fmt::format("reversal_{}_F{:g}_{}", t.axis, t.feed_mm_min, to_string(sch)), machine,
        base_sim->servo.has_value(), *series_opts);
    if (!w) return Unexpected{w.error()};
    run.series_file = w->file_name();
    SimConfig sim = *base_sim;
    sim.scheme = sch;
    sim.progress = progress->meter().for_run(i);
    analysis::AxisLoadAccumulator loads(machine, base_sim->filter.cycle_s);
    auto summary = analysis::run_reversal(t, machine, sim, [&](const Sample& s) {
      w->add(s);
      loads.add(s);
    });
    if (!summary) return Unexpected{summary.error()};
    run.summary = *summary;
    run.loads = loads.finish();
    if (sch == smoothing::Scheme::Wcs && o.feed_limit) {
      const SimConfig rsim = analysis::reversal_sim_config(t, sim);
      const double motion_s = t.length_mm / mm_per_min_to_mm_per_s(t.feed_mm_min);
      auto fl = analysis::feed_within_limits(
          [&](double k) {
            testpiece::ReversalConfig tk = t;
            tk.feed_mm_min = t.feed_mm_min * k;
            return testpiece::reversal_path(tk, machine);
          },
          machine, rsim, *run.loads, motion_s);
      if (!fl) return Unexpected{fl.error()};
      run.feed_limit = *fl;
    }
    job.series = std::move(*w);
    return {};
  };
  run::parallel_for(jobs.size(), *threads, [&](std::size_t i) {
    if (auto r = run_one(jobs[i], i); !r) jobs[i].error = r.error();
    progress->meter().run_done(i);
  });
  progress->meter().finish();
  std::vector<report::ReversalRun> runs;
  for (Job& job : jobs) {  // the first failure in run order, whatever the thread count
    if (job.error) return report_error(*job.error);
    runs.push_back(job.run);
  }
  std::size_t n_series = 0;
  for (Job& job : jobs) {
    if (auto c = job.series->commit(); !c) return report_error(c.error());
    n_series += job.series->file_name().empty() ? 0 : 1;
  }
  if (auto c = report::write_file_atomic(dir / "summary.json", report::reversal_summary_json(runs)); !c) {
    return report_error(c.error());
  }
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  std::fputs(report::reversal_table(runs).c_str(), stdout);
  std::vector<std::string> notes;  // each reason once (the same for most runs)
  for (const auto& r : runs) {
    const std::string& n = r.summary.prediction_note;
    if (n.empty() || std::find(notes.begin(), notes.end(), n) != notes.end()) continue;
    notes.push_back(n);
    std::printf("F%g %s: %s\n", r.test.feed_mm_min, std::string(to_string(r.scheme)).c_str(), n.c_str());
  }
  for (const auto& r : runs) {
    if (!r.loads) continue;
    for (const auto& v : r.loads->violations) {
      std::printf("F%g %s: %s\n", r.test.feed_mm_min, std::string(to_string(r.scheme)).c_str(),
                  v.c_str());
    }
    if (r.feed_limit && r.feed_limit->scale && !r.feed_limit->within_at_programmed) {
      std::printf("F%g wcs: every axis within its limits at F%.1f (+%.3f s)\n", r.test.feed_mm_min,
                  *r.feed_limit->scale * r.test.feed_mm_min, *r.feed_limit->extra_time_s);
    } else if (r.feed_limit && r.feed_limit->estimated_scale) {
      std::printf("F%g wcs: %s; estimate F%.2f (motion %.1f s instead of %.3f s)\n",
                  r.test.feed_mm_min, r.feed_limit->note.c_str(),
                  *r.feed_limit->estimated_scale * r.test.feed_mm_min,
                  r.feed_limit->motion_time_s / *r.feed_limit->estimated_scale,
                  r.feed_limit->motion_time_s);
    }
  }
  std::printf("contour error along %s of the WCS (Eq. 16), mm; 'pred' = closed form "
              "(docs/math/reversal-closed-form.md)\nwrote %s and %zu time series to %s\n",
              o.test.axis == "C" ? "X" : "Z", (target / "summary.json").c_str(), n_series,
              target.c_str());
  return k_exit_ok;
}

}  // namespace

void add_reversal_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<ReversalOptions>();
  CLI::App* sub = app.add_subcommand(
      "reversal", "Simulate the reversal test (paper §2, §4) under MCS and/or WCS smoothing");
  opts->test.add_to(*sub, "Tool-tip feeds in the WCS, mm/min, comma-separated");
  opts->smoothing.add_to(*sub);
  opts->machine.add_to(*sub);
  sub->add_option("--scheme", opts->scheme, "Smoothing scheme: mcs, wcs, planned, both (mcs, wcs) or all")
      ->type_name("SCHEME")
      ->capture_default_str();
  sub->add_option("--out", opts->out, "Output directory")
      ->type_name("DIR")->capture_default_str();
  opts->run.add_to(*sub);
  sub->add_flag("--feed-limit", opts->feed_limit,
                "WCS runs: also search the feed that keeps every axis within the machine's "
                "limits (simulates the test again at lower feeds)");
  sub->callback([opts, &action] { action = [opts] { return run(*opts); }; });
}

}  // namespace rotsync::cli
