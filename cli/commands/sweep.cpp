// rotsync sweep: the reversal test over feed x filter settings x scheme (x machine), on all
// cores; a CSV table and heat maps of the max contour error and the step.
#include "rotsync/run/sweep.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands/commands.hpp"
#include "commands/dask_worker.hpp"
#include "commands/measure_common.hpp"
#include "commands/run_options.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/parse.hpp"
#include "rotsync/report/plots.hpp"

namespace rotsync::cli {
namespace {

struct SweepOptions {
  ReversalTestOptions rev;
  std::string firs = "0.1,0.064;0.05,0.032;0.02,0.008";
  double cycle = 0.001;  ///< s
  std::string scheme = "both";
  std::string machines = "paper-bc";
  std::optional<unsigned> threads;  ///< --threads: the deprecated name of --jobs (0 = every core)
  RunOptions run;                   ///< --jobs, --quiet, --progress
  std::string out = "sweep";
  bool no_plots = false;
  /// The shared controller options: --accdec (filter settings to sweep instead of --firs,
  /// separated by ';'), --axis-accdec, --servo, --axis-servo, --max-cycles.
  SmoothingOptions ctl;
  std::string scheduler;           ///< --scheduler: a Dask scheduler's address
  std::optional<std::size_t> job;  ///< --job K (hidden): run job K only, print it as JSON
};

int run(const SweepOptions& o) {
  const auto* feeds = &o.rev.feeds();
  const bool by_accdec = !o.ctl.accdec.empty();
  std::vector<std::string> fir_text;
  for (std::string_view t : rotsync::split(by_accdec ? o.ctl.accdec : o.firs, ';'))
    fir_text.emplace_back(t);
  std::vector<SmoothingOptions> settings;  // one per filter setting
  for (const auto& f : fir_text) {
    SmoothingOptions so = o.ctl;
    so.fir_opt = nullptr;
    so.accdec = by_accdec ? f : std::string();
    if (!by_accdec) {
      auto t = parse_numbers(f);
      if (!t) return report_error(with_option("--firs", t.error()));
      so.fir = *t;
    }
    so.cycle = o.cycle;
    settings.push_back(std::move(so));
  }
  std::vector<smoothing::FilterConfig> filters;
  for (const auto& so : settings) {
    auto cfg = so.filter();
    if (!cfg) return report_error(cfg.error());
    filters.push_back(*cfg);
  }
  auto schemes = parse_schemes(o.scheme);
  if (!schemes) return report_error(schemes.error());
  std::vector<kinematics::Machine> machines;
  for (std::string_view name : rotsync::split(o.machines, ',')) {
    MachineOptions mo;
    mo.machine = std::string(name);
    auto m = resolve_machine(mo);
    if (!m) return report_error(m.error());
    machines.push_back(*m);
  }
  // Every machine x filter setting: the whole controller model (chains, servos, limits).
  std::vector<std::vector<SimConfig>> sims(machines.size());
  for (std::size_t mi = 0; mi < machines.size(); ++mi) {
    for (const auto& so : settings) {
      auto sc = so.sim_config(machines[mi]);
      if (!sc) return report_error(sc.error());
      sims[mi].push_back(*sc);
    }
  }
  std::vector<std::vector<testpiece::ReversalConfig>> tests(machines.size());
  std::vector<std::vector<std::string>> warnings(machines.size());  // kept in the outputs
  for (std::size_t mi = 0; mi < machines.size(); ++mi) {
    for (double f : *feeds) {
      auto t = o.rev.config(f, machines[mi], warnings[mi].empty() ? &warnings[mi] : nullptr);
      if (!t) return report_error(t.error());
      tests[mi].push_back(*t);
    }
  }
  for (std::size_t mi = 0; mi < machines.size(); ++mi) {
    for (const auto& w : warnings[mi]) {
      std::fprintf(stderr, "rotsync: warning: %s: %s\n", machines[mi].name.c_str(), w.c_str());
    }
  }
  unsigned n_jobs = 0;
  if (o.threads) {  // deprecated: --jobs
    std::fprintf(stderr, "rotsync: warning: --threads is deprecated; use --jobs\n");
    n_jobs = *o.threads == 0 ? run::default_jobs() : *o.threads;
  } else {
    auto j = o.run.threads();
    if (!j) return report_error(j.error());
    n_jobs = *j;
  }
  run::SweepRequest req;
  req.spec.machines = machines;
  req.spec.filters = filters;
  req.spec.tests = tests;
  req.spec.schemes = *schemes;
  req.spec.threads = n_jobs;
  req.spec.sims = sims;
  req.labels = fir_text;
  req.accdec = by_accdec;
  req.warnings = warnings;
  req.out = o.out;
  req.out_name = "--out";
  req.plots = !o.no_plots;
  req.plot_processes = true;  // copies of this process draw shares of the heat maps
  if (o.job) {                // a worker of --scheduler: one job, as JSON on stdout
    const auto jobs = run::sweep_jobs(req.spec);
    if (*o.job >= jobs.size()) {
      return report_error(
          Error{ErrorCode::InvalidArgument,
                fmt::format("--job must be in [0, {}) (got {})", jobs.size(), *o.job)});
    }
    auto r = run::run_sweep_job(req.spec, jobs[*o.job]);
    if (!r) return report_error(r.error());
    std::fputs(run::sweep_run_json(*r).c_str(), stdout);
    return k_exit_ok;
  }
  if (!o.scheduler.empty()) {
    req.scheduler = o.scheduler;
    req.worker_command = dask_worker_command();
  }
  const auto progress = o.run.progress("sweep", run::sweep_weights(req.spec));
  auto done = run::sweep(req, &progress->meter());
  if (!done) return report_error(done.error());
  if (!o.no_plots && !report::plots_available())
    std::printf("no heat maps: %s\n", report::plots_unavailable_reason().c_str());
  if (done->violations > 0) {
    std::printf("%zu axis-limit violations (in summary.json and sweep.csv, column warnings)\n",
                done->violations);
  }
  const std::filesystem::path target(o.out);
  const std::string where = o.scheduler.empty() ? fmt::format("on {} threads", done->threads)
                                                : "on the Dask cluster at " + o.scheduler;
  std::printf("%zu runs %s; wrote %s, %s and %zu heat maps (PNG + SVG)\n", done->runs,
              where.c_str(), (target / "sweep.csv").c_str(), (target / "summary.json").c_str(),
              done->heatmaps);
  return k_exit_ok;
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sub = app.add_subcommand("sweep",
                                     "Reversal test over feed x filter settings x scheme (x "
                                     "machine) on all cores: CSV and heat maps");
  o->rev.feed = {1500, 3060, 5000, 7120, 9180};
  o->rev.add_to(*sub, "Feeds, mm/min, comma-separated");
  sub->add_option("--firs", o->firs,
                  "Filter settings separated by ';', each FIR time constants in s, comma-separated")
      ->type_name("LISTS")
      ->capture_default_str();
  sub->add_option("--cycle", o->cycle, "Interpolation cycle, s, in [1e-6, 0.1]")
      ->type_name("S")
      ->check(finite_number())
      ->capture_default_str();
  o->ctl.add_controller_to(*sub);
  sub->add_option("--scheme", o->scheme, "mcs, wcs, planned, both (mcs, wcs) or all")
      ->type_name("SCHEME")
      ->capture_default_str();
  sub->add_option("--machine", o->machines, "Machines, comma-separated")
      ->type_name("LIST")
      ->capture_default_str();
  sub->add_option("--out", o->out, "Output directory")->type_name("DIR")->capture_default_str();
  o->run.add_to(*sub, false, true);
  sub->add_option("--threads", o->threads, "Deprecated name of --jobs (0 = every core), 0 .. 256")
      ->type_name("N")
      ->transform(whole_number(0, 256))
      ->excludes(sub->get_option("--jobs"));
  sub->add_flag("--no-plots", o->no_plots, "Skip the heat maps");
  add_scheduler_options(*sub, o->scheduler, o->job, "jobs", "job");
  sub->callback([o, &action] { action = [o] { return run(*o); }; });
}

}  // namespace rotsync::cli
