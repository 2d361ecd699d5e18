// rotsync sweep: the reversal test over feed x filter settings x scheme (x machine), on all
// cores; a CSV table and heat maps of the max contour error and the step.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands/commands.hpp"
#include "commands/measure_common.hpp"
#include "commands/run_options.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/run/sweep.hpp"
#include "rotsync/version.hpp"

namespace rotsync::cli {
namespace {

struct SweepOptions {
  ReversalTestOptions rev;
  std::string firs = "0.1,0.064;0.05,0.032;0.02,0.008";
  std::string cycle = "0.001";
  std::string scheme = "both";
  std::string machines = "paper-bc";
  std::string threads;  ///< --threads: the deprecated name of --jobs (0 = every core)
  RunOptions run;       ///< --jobs, --quiet, --progress
  std::string out = "sweep";
  bool no_plots = false;
  /// The shared controller options: --accdec (filter settings to sweep instead of --firs,
  /// separated by ';'), --axis-accdec, --servo, --axis-servo, --max-cycles.
  SmoothingOptions ctl;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t k = s.find(sep, start);
    out.push_back(s.substr(start, k == std::string::npos ? std::string::npos : k - start));
    if (k == std::string::npos) break;
    start = k + 1;
  }
  return out;
}

std::string opt_csv(const std::optional<double>& v) { return v ? fmt::format("{:.9g}", *v) : ""; }

int run(const SweepOptions& o) {
  auto feeds = o.rev.feeds();
  if (!feeds) return report_error(feeds.error());
  const bool by_accdec = !o.ctl.accdec.empty();
  std::vector<std::string> fir_text = split(by_accdec ? o.ctl.accdec : o.firs, ';');
  auto options_for = [&](const std::string& f) {
    SmoothingOptions so = o.ctl;
    so.fir_opt = nullptr;
    so.accdec = by_accdec ? f : std::string();
    so.fir = by_accdec ? so.fir : f;
    so.cycle = o.cycle;
    return so;
  };
  std::vector<smoothing::FilterConfig> filters;
  for (const auto& f : fir_text) {
    auto cfg = options_for(f).filter();
    if (!cfg) return report_error(cfg.error());
    filters.push_back(*cfg);
  }
  auto schemes = parse_schemes(o.scheme);
  if (!schemes) return report_error(schemes.error());
  std::vector<kinematics::Machine> machines;
  for (const auto& name : split(o.machines, ',')) {
    MachineOptions mo;
    mo.machine = name;
    auto m = resolve_machine(mo);
    if (!m) return report_error(m.error());
    machines.push_back(*m);
  }
  // Every machine x filter setting: the whole controller model (chains, servos, limits).
  std::vector<std::vector<SimConfig>> sims(machines.size());
  for (std::size_t mi = 0; mi < machines.size(); ++mi) {
    for (const auto& f : fir_text) {
      auto sc = options_for(f).sim_config(machines[mi]);
      if (!sc) return report_error(sc.error());
      sims[mi].push_back(*sc);
    }
  }
  std::vector<std::vector<testpiece::ReversalConfig>> tests(machines.size());
  for (std::size_t mi = 0; mi < machines.size(); ++mi) {
    for (double f : *feeds) {
      auto t = o.rev.config(f, machines[mi]);
      if (!t) return report_error(t.error());
      tests[mi].push_back(*t);
    }
  }
  unsigned n_jobs = 0;
  if (!o.threads.empty()) {  // deprecated: --jobs
    auto th = parse_number("--threads", o.threads, "0 (all cores) or a count in [1, 256]");
    if (!th) return report_error(th.error());
    if (*th != std::floor(*th) || *th < 0 || *th > 256) {
      return report_error(Error{ErrorCode::InvalidArgument,
                                fmt::format("--threads must be 0 (all cores) or an integer in [1, 256] (got {})", o.threads)});
    }
    std::fprintf(stderr, "rotsync: warning: --threads is deprecated; use --jobs\n");
    n_jobs = *th == 0 ? run::default_jobs() : static_cast<unsigned>(*th);
  } else {
    auto j = o.run.threads();
    if (!j) return report_error(j.error());
    n_jobs = *j;
  }
  const std::filesystem::path target(o.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed

  run::SweepSpec spec;
  spec.machines = machines;
  spec.filters = filters;
  spec.tests = tests;
  spec.schemes = *schemes;
  spec.threads = n_jobs;
  spec.sims = sims;
  const auto progress = o.run.progress("sweep", run::sweep_weights(spec));
  auto swept = run::run_sweep(spec, &progress->meter());
  progress->meter().finish();
  if (!swept) return report_error(swept.error());
  const std::vector<run::SweepRun>& jobs = *swept;
  const unsigned n_threads = run::thread_count(jobs.size(), spec.threads);

  std::string csv = "machine,fir_s,scheme,feed_mm_per_min,omega_deg_per_min,max_abs_contour_error_mm,"
                    "plateau_before_mm,plateau_after_mm,step_mm,predicted_step_mm\n";
  nlohmann::json js = nlohmann::json::array();
  for (const run::SweepRun& j : jobs) {
    const auto& s = j.summary;
    const std::string fir = fir_text[j.filter];
    const auto sch = std::string(to_string((*schemes)[j.scheme]));
    const double feed = (*feeds)[j.feed];
    csv += fmt::format("{},\"{}\",{},{:g},{:.6f},{:.9g},{},{},{},{}\n", machines[j.machine].name, fir, sch,
                       feed, rad_per_s_to_deg_per_min(s.omega_rad_s), s.max_abs_error_mm,
                       opt_csv(s.plateau_before_mm), opt_csv(s.plateau_after_mm), opt_csv(s.step_mm),
                       s.predicted ? fmt::format("{:.9g}", s.predicted->step_mm) : "");
    auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
    js.push_back({{"machine", machines[j.machine].name}, {"fir_s", fir}, {"cycle_s", o.cycle},
                  {"scheme", sch}, {"feed_mm_per_min", feed},
                  {"max_abs_contour_error_mm", s.max_abs_error_mm},
                  {"plateau_before_mm", opt(s.plateau_before_mm)},
                  {"plateau_after_mm", opt(s.plateau_after_mm)}, {"step_mm", opt(s.step_mm)},
                  {"predicted", {{"step_mm", s.predicted ? nlohmann::json(s.predicted->step_mm) : nlohmann::json(nullptr)}}},
                  {"axis", std::string(1, tests[j.machine][j.feed].axis)},
                  {"x0_mm", tests[j.machine][j.feed].offset_mm},
                  {"length_mm", tests[j.machine][j.feed].length_mm},
                  {"peak_deg", tests[j.machine][j.feed].peak_deg},
                  {"rotsync_version", std::string(k_version)}});
  }
  if (auto c = report::write_file_atomic(dir / "sweep.csv", csv); !c) return report_error(c.error());
  if (auto c = report::write_file_atomic(dir / "summary.json", js.dump(2) + "\n"); !c) return report_error(c.error());

  std::size_t maps = 0;
  if (!o.no_plots && report::plots_available()) {
    for (std::size_t mi = 0; mi < machines.size(); ++mi) {
      for (std::size_t s = 0; s < schemes->size(); ++s) {
        for (int what = 0; what < 2; ++what) {
          report::HeatMap h;
          const auto sch = std::string(to_string((*schemes)[s]));
          h.title = fmt::format("{} ({}, {})", what == 0 ? "max |contour error|" : "step at the reversal",
                                sch, machines[mi].name);
          h.x_label = "feed F (mm/min)";
          h.y_label = "FIR time constants (s)";
          h.z_label = what == 0 ? "max |e| (um)" : "step (um)";
          for (double f : *feeds) h.x_ticks.push_back(fmt::format("{:g}", f));
          h.y_ticks = fir_text;
          h.z.assign(filters.size(), std::vector<double>(feeds->size(), std::nan("")));
          for (const run::SweepRun& j : jobs) {
            if (j.machine != mi || j.scheme != s) continue;
            const auto& r = j.summary;
            h.z[j.filter][j.feed] = what == 0 ? r.max_abs_error_mm * 1e3
                                    : r.step_mm ? *r.step_mm * 1e3 : std::nan("");
          }
          const auto base = dir / fmt::format("heatmap_{}_{}_{}", what == 0 ? "max_error" : "step", sch, machines[mi].name);
          if (auto w = report::write_heatmap(h, base); !w) return report_error(w.error());
          ++maps;
        }
      }
    }
  }
  if (!o.no_plots && !report::plots_available()) std::printf("built without PLplot: no heat maps\n");
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  std::printf("%zu runs on %u threads; wrote %s, %s and %zu heat maps (PNG + SVG)\n", jobs.size(),
              n_threads, (target / "sweep.csv").c_str(), (target / "summary.json").c_str(), maps);
  return k_exit_ok;
}

}  // namespace

void add_sweep_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep", "Reversal test over feed x filter settings x scheme (x machine) on all cores: CSV and heat maps");
  o->rev.add_to(*sub, "Feeds, mm/min, comma-separated");
  o->rev.feed = "1500,3060,5000,7120,9180";
  sub->add_option("--firs", o->firs, "Filter settings separated by ';', each FIR time constants in s, comma-separated")
      ->type_name("LISTS")
      ->capture_default_str();
  sub->add_option("--cycle", o->cycle, "Interpolation cycle, s, in [1e-6, 0.1]")
      ->type_name("S")
      ->capture_default_str();
  o->ctl.add_controller_to(*sub);
  sub->add_option("--scheme", o->scheme, "mcs, wcs, planned, both (mcs, wcs) or all")
      ->type_name("SCHEME")
      ->capture_default_str();
  sub->add_option("--machine", o->machines, "Machines, comma-separated")
      ->type_name("LIST")->capture_default_str();
  sub->add_option("--out", o->out, "Output directory")
      ->type_name("DIR")->capture_default_str();
  o->run.add_to(*sub, false, true);
  sub->add_option("--threads", o->threads, "Deprecated name of --jobs (0 = every core)")
      ->type_name("N")
      ->excludes(sub->get_option("--jobs"));
  sub->add_flag("--no-plots", o->no_plots, "Skip the heat maps");
  sub->callback([o, &action] { action = [o] { return run(*o); }; });
}

}  // namespace rotsync::cli
