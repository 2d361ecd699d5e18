// rotsync tradeoff: motion time against contour error of MCS (filter time constants scaled),
// ideal WCS and planned (tolerances) for one reversal test or one program.
#include "rotsync/run/tradeoff.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands/commands.hpp"
#include "commands/dask_worker.hpp"
#include "commands/measure_common.hpp"
#include "commands/program_options.hpp"
#include "commands/run_options.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/parse.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/tradeoff_report.hpp"
#include "rotsync/report/wire_json.hpp"

namespace rotsync::cli {
namespace {

struct TradeoffOptions {
  std::string program;
  std::string dialect = "auto";
  ReversalTestOptions test;
  std::vector<double> fir_scales = {0.125, 0.25, 0.5, 1, 2};
  // Strings: '' is an empty list (no planned runs), which a CLI11 list cannot say.
  std::string tolerances = "0,0.001,0.01,0.1";     ///< mm
  std::string rotary_tolerances = "0,0.01,0.1,1";  ///< deg, paired with `tolerances`
  bool no_wcs = false;
  bool no_plots = false;
  std::string out = "out";
  SmoothingOptions smoothing;
  MachineOptions machine;
  RunOptions run;
  std::string scheduler;           ///< --scheduler: a Dask scheduler's address
  std::optional<std::size_t> job;  ///< --job K (hidden): run job K only, print it as JSON
};

int run(const TradeoffOptions& o) {
  auto machine = o.machine.resolve();
  if (!machine) return report_error(machine.error());
  auto base = o.smoothing.sim_config(*machine);
  if (!base) return report_error(base.error());
  run::TradeoffRequest q;
  q.machine = *machine;
  q.base = *base;
  // Ranges are run::validate's (named by field in its errors).
  q.spec.filter_scales = o.fir_scales;
  q.spec.wcs = !o.no_wcs;
  auto tols = o.tolerances.empty() ? Result<std::vector<double>>{std::vector<double>{}}
                                   : parse_numbers(o.tolerances);
  if (!tols) return report_error(with_option("--tolerances", tols.error()));
  q.spec.tolerances_mm = *tols;
  auto rtols = o.rotary_tolerances.empty() ? Result<std::vector<double>>{std::vector<double>{}}
                                           : parse_numbers(o.rotary_tolerances);
  if (!rtols) return report_error(with_option("--rotary-tolerances", rtols.error()));
  q.spec.rotary_tolerances_rad.clear();
  for (double d : *rtols) {
    q.spec.rotary_tolerances_rad.push_back(
        deg_to_rad_stated(d, interp::k_max_rotary_tolerance_rad));
  }
  auto threads = o.run.threads();
  if (!threads) return report_error(threads.error());
  q.spec.threads = *threads;
  if (auto v = run::validate(q.spec); !v) return report_error(v.error());
  if (!o.program.empty()) {
    auto dialect = parse_read_dialect(o.dialect);
    if (!dialect) return report_error(dialect.error());
    q.program = o.program;
    q.dialect = *dialect;
  } else {
    const auto* feeds = &o.test.feeds();
    if (feeds->size() != 1) {
      return report_error(
          Error{ErrorCode::InvalidArgument,
                fmt::format("--feed: the trade-off is for one feed (got {})", feeds->size())});
    }
    std::vector<std::string> warnings;
    auto t = o.test.config(feeds->front(), *machine, o.job ? nullptr : &warnings);
    if (!t) return report_error(t.error());
    for (const auto& w : warnings) std::fprintf(stderr, "rotsync: warning: %s\n", w.c_str());
    q.test = *t;
  }
  if (o.job) {  // a worker of --scheduler: one job, as JSON on stdout
    auto p = run::tradeoff_job(q, *o.job);
    if (!p) return report_error(p.error());
    std::printf("%s\n", report::wire_json(*p).dump().c_str());
    return k_exit_ok;
  }
  q.out = o.out;
  q.out_name = "--out";
  q.plots = !o.no_plots;
  if (!o.scheduler.empty()) {
    q.scheduler = o.scheduler;
    q.worker_command = dask_worker_command();
  }
  const auto progress =
      o.run.progress("tradeoff", std::vector<double>(run::tradeoff_runs(q.spec), 1.0));
  auto done = run::tradeoff(q, &progress->meter());
  if (!done) return report_error(done.error());
  const report::TradeoffReport& rep = done->report;
  const auto& rev = rep.test;
  if (rev) {
    std::printf("reversal test of %c at F%g on %s%s\n", rev->axis, rev->feed_mm_min,
                machine->name.c_str(), o.program.empty() ? "" : (" (" + o.program + ")").c_str());
  } else {
    std::printf("%s on %s\n", o.program.c_str(), machine->name.c_str());
  }
  std::fputs(report::tradeoff_table(rep).c_str(), stdout);
  std::printf(
      "settled s: until every commanded axis is at rest at the end; load/lim: the largest axis "
      "velocity, acceleration or jerk over its limit; * = Pareto front of the feasible runs\n");
  const std::filesystem::path target(o.out);
  // No figure without --no-plots: PLplot not built in, or its libraries missing at run time.
  const std::string why = done->figure || o.no_plots ? "" : report::plots_unavailable_reason();
  const std::string figure = done->figure  ? ", " + (target / "tradeoff.png").string() + " (.svg)"
                             : why.empty() ? std::string()
                                           : " (no figure: " + why + ")";
  std::printf("wrote %s, %s%s\n", (target / "tradeoff.json").c_str(),
              (target / "tradeoff.csv").c_str(), figure.c_str());
  return k_exit_ok;
}

void declare(CLI::App& sub, TradeoffOptions& o) {
  sub.description(
      "Motion time against max contour error for one feed: MCS over a range of filter time "
      "constants, ideal WCS, planned over a range of tolerances; the Pareto front");
  sub.add_option("PROGRAM", o.program,
                 "NC program to run instead of the reversal test (its programmed feeds)")
      ->type_name("FILE");
  add_text(sub, "--dialect", o.dialect,
           "PROGRAM's dialect: auto, fanuc, siemens, heidenhain, linuxcnc", "NAME");
  o.test.add_to(sub, "Tool-tip feed in the WCS, mm/min (one value)");
  o.smoothing.add_to(sub);
  // The planned runs take their tolerances from the lists below.
  sub.remove_option(sub.get_option("--tolerance"));
  sub.remove_option(sub.get_option("--rotary-tolerance"));
  o.machine.add_to(sub);
  as_list(sub.add_option("--fir-scales", o.fir_scales,
                         "MCS runs: factors on every time constant of the chain (--fir/--accdec), "
                         "comma-separated, each in [0.01, 100]"))
      ->type_name("LIST")
      ->check(finite_number())
      ->default_str(join_numbers(o.fir_scales));
  add_text(sub, "--tolerances", o.tolerances,
           "Planned runs: tip tolerances, mm, comma-separated, each in [0, 10]; run i takes the "
           "i-th of these and of --rotary-tolerances (one value pairs with all); '' with "
           "--rotary-tolerances '': no planned runs",
           "LIST");
  add_text(sub, "--rotary-tolerances", o.rotary_tolerances,
           "Planned runs: rotary (orientation) tolerances, deg, comma-separated, each in "
           "[0, 11.46]",
           "LIST");
  sub.add_flag("--no-wcs", o.no_wcs, "Leave out the ideal WCS run");
  sub.add_flag("--no-plots", o.no_plots, "Skip the figure");
  add_output_dir(sub, o.out);
  o.run.add_to(sub, false, true);
  add_scheduler_options(sub, o.scheduler, o.job, "points", "point");
}

}  // namespace

void add_tradeoff_command(CLI::App& app, Action& action) {
  add_command(app, action, "tradeoff", run, declare);
}

}  // namespace rotsync::cli
