// rotsync simulate: any NC program through the virtual control.
#include "rotsync/run/program.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "commands/commands.hpp"
#include "commands/simulate_linuxcnc.hpp"
#include "commands/run_options.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/testpiece/markers.hpp"
#include "rotsync/report/reversal_report.hpp"
#include "rotsync/report/singularity_report.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/run/parallel.hpp"
#include "rotsync/version.hpp"

namespace rotsync::cli {
namespace {

struct SimulateOptions {
  std::string program;
  std::string dialect = "auto";
  std::string scheme = "both";
  std::string out = "out";
  std::string rapid_rate = "24000";
  std::string chord_tol = "0.001";
  std::string reversal_axis;
  bool lenient = false;
  std::size_t max_errors = 20;  ///< located errors of the program reported before stopping
  SmoothingOptions smoothing;
  MachineOptions machine;
  IkChoiceOptions ik_choice;  ///< how tool vectors (G43.5 I J K, A3=, TX) are solved
  std::string control;        ///< "" (rotsync's smoothing models) or "linuxcnc"
  std::string ini;            ///< --ini: the LinuxCNC configuration of --control linuxcnc
  bool machine_given = false;
  RunOptions run;
};

/// --control linuxcnc --ini FILE [--machine M]: LinuxCNC 2.9's motion.
int run_control(const SimulateOptions& o) {
  if (o.control != "linuxcnc") {
    return report_error(Error{ErrorCode::InvalidArgument,
                              fmt::format("--control must be linuxcnc (got '{}')", o.control)});
  }
  if (o.ini.empty()) {
    return report_error(
        Error{ErrorCode::InvalidArgument, "--control linuxcnc needs --ini FILE.ini"});
  }
  LinuxcncSimulateArgs a{o.program, o.ini, o.out, std::nullopt};
  if (o.machine_given) {
    auto m = o.machine.resolve();
    if (!m) return report_error(m.error());
    a.machine = *m;
  }
  return run_simulate_linuxcnc(a);
}

int run(const SimulateOptions& o) {
  if (!o.control.empty() || !o.ini.empty()) return run_control(o);
  auto dialect = nc::parse_dialect(o.dialect);
  if (!dialect) {
    return report_error(Error{ErrorCode::InvalidArgument,
                              fmt::format("--dialect must be auto, fanuc, siemens, heidenhain or "
                                          "linuxcnc (got '{}')",
                                          o.dialect)});
  }
  auto schemes = parse_schemes(o.scheme);
  if (!schemes) return report_error(schemes.error());
  auto filter = o.smoothing.filter();
  if (!filter) return report_error(filter.error());
  auto machine_r = o.machine.resolve();
  if (!machine_r) return report_error(machine_r.error());
  const kinematics::Machine& machine = *machine_r;
  auto base_sim = o.smoothing.sim_config(machine);
  if (!base_sim) return report_error(base_sim.error());
  auto ik = o.ik_choice.ik();
  if (!ik) return report_error(ik.error());
  base_sim->ik = *ik;
  // Ranges are the reader's (nc::ReadOptions), named in its errors by field.
  auto rapid = parse_number("--rapid-rate", o.rapid_rate, "a speed in mm/min");
  if (!rapid) return report_error(rapid.error());
  auto tol = parse_number("--chord-tol", o.chord_tol, "a tolerance in mm");
  if (!tol) return report_error(tol.error());
  std::optional<char> rev_axis;
  if (!o.reversal_axis.empty()) {
    if (o.reversal_axis.size() != 1 ||
        std::string("ABC").find(o.reversal_axis[0]) == std::string::npos) {
      return report_error(
          Error{ErrorCode::InvalidArgument,
                fmt::format("--reversal-axis must be C, A or B (got '{}')", o.reversal_axis)});
    }
    rev_axis = o.reversal_axis[0];
  }
  nc::ReadOptions ro;
  ro.dialect = *dialect;
  ro.machine = machine;
  ro.lenient = o.lenient;
  ro.max_errors = o.max_errors;
  ro.rapid_rate_mm_min = *rapid;
  ro.chord_tol_mm = *tol;
  ro.ik = *ik;
  auto prog = nc::read_program_file(o.program, ro);
  if (!prog) return report_error(prog.error());
  // The shared chain as it runs: const-acc stages resolved at the program's highest feed.
  auto run_filter = smoothing::resolve_feed(*filter, max_feed_mm_s(prog->path));
  if (!run_filter) return report_error(run_filter.error());
  std::optional<testpiece::ReversalConfig> rev =
      testpiece::find_reversal_marker(prog->header_comments);
  if (rev_axis) {
    auto r = run::infer_reversal(prog->path, *rev_axis, machine);
    if (!r) return report_error(with_option("--reversal-axis", r.error()));
    rev = *r;
  }
  const std::filesystem::path target(o.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed

  const std::string stem = std::filesystem::path(o.program).stem().string();
  nlohmann::json warnings = nlohmann::json::array();
  for (const auto& w : prog->warnings) warnings.push_back(w.to_string());
  nlohmann::json modes = nlohmann::json::array();  // look-ahead / smoothing modes set
  for (const auto& m : prog->modes) modes.push_back({{"line", m.where.line}, {"code", m.message}});
  nlohmann::json arr = nlohmann::json::array();
  report::SingularityReport sing;  // a near-singularity program: its runs, table as `singularity`
  const auto marked_singularity = testpiece::find_singularity_marker(prog->header_comments);
  if (!rev && marked_singularity) {
    sing.test = *marked_singularity;
    sing.filter = *filter;
    sing.machine = machine;
    sing.ik = base_sim->ik;
  }
  std::string table = fmt::format("{:>6} {:>12} {:>10} {:>10} {:>10} {:>10} {:>8}\n", "scheme",
                                  "max|e| mm", "at t s", "before mm", "after mm", "step mm",
                                  "at line");
  auto series_opts = o.run.series_options();
  if (!series_opts) return report_error(series_opts.error());
  auto threads = o.run.threads();
  if (!threads) return report_error(threads.error());
  // The schemes in parallel, each into its own slot; then the summary in scheme order.
  struct Job {
    std::optional<Result<run::ProgramSimResult>> result;
    std::optional<report::SeriesWriter> series;
  };
  std::vector<Job> jobs(schemes->size());
  const auto progress = o.run.progress("simulate", std::vector<double>(jobs.size(), 1.0));
  run::parallel_for(jobs.size(), *threads, [&](std::size_t i) {
    const smoothing::Scheme sch = (*schemes)[i];
    auto w = report::SeriesWriter::open(dir, fmt::format("simulate_{}_{}", stem, to_string(sch)),
                                        machine, base_sim->servo.has_value(), *series_opts);
    if (!w) {
      jobs[i].result = Unexpected{w.error()};
      return;
    }
    SimConfig sim = *base_sim;  // --fir/--accdec, per-axis chains, servo
    sim.scheme = sch;
    sim.progress = progress->meter().for_run(i);
    jobs[i].result = run::simulate_program(
        *prog, machine, sim, [&](const Sample& s) { w->add(s); }, rev);
    jobs[i].series = std::move(*w);
    progress->meter().run_done(i);
  });
  progress->meter().finish();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const smoothing::Scheme sch = (*schemes)[i];
    const auto& r = *jobs[i].result;
    if (!r) return report_error(r.error());
    const std::string csv = jobs[i].series->file_name();
    nlohmann::json j;
    if (r->reversal) {
      report::ReversalRun run;
      run.test = *rev;
      run.scheme = sch;
      run.filter = *run_filter;
      run.machine = machine.name;
      run.summary = *r->reversal;
      run.series_file = csv;
      j = nlohmann::json::parse(report::reversal_summary_json({run}))[0];
      j["reversal_test"] = true;
    } else if (r->singularity) {
      sing.runs.push_back({sch, *r->singularity, csv});
      report::SingularityReport one = sing;  // this run only
      one.runs = {sing.runs.back()};
      const auto full = nlohmann::json::parse(report::singularity_summary_json(one));
      j = full["runs"][0];
      j["reversal_test"] = false;
      j["singularity_test"] = full["test"];
      j["cycle_s"] = full["cycle_s"];
      j["fir_s"] = full["fir_s"];
      j["machine"] = machine.name;
      j["rotsync_version"] = std::string(k_version);
    } else {
      j["scheme"] = std::string(to_string(sch));
      j["max_abs_contour_error_mm"] = r->stats.max_abs_error_mm;
      j["max_abs_contour_error_time_s"] = r->stats.max_abs_error_t_s;
      j["reversal_test"] = false;
      j["cycle_s"] = filter->cycle_s;
      j["fir_s"] = smoothing::effective_time_constants(*run_filter);
      j["machine"] = machine.name;
      if (const auto key = report::series_key(csv); !key.empty()) j[std::string(key)] = csv;
      j["rotsync_version"] = std::string(k_version);
    }
    if (r->stats.plan && !j.contains("planned")) {  // tolerances used, deviations
      j["planned"] = nlohmann::json::parse(report::plan_stats_json(*r->stats.plan));
    }
    j["max_abs_contour_error_s_mm"] = r->stats.max_abs_error_s_mm;
    // Where in the program: the line (and N number) of the block nearest to the tool there.
    j["max_abs_contour_error_line"] = r->stats.max_abs_error_line;
    j["max_abs_contour_error_block_number"] =
        r->stats.max_abs_error_block >= 0 ? nlohmann::json(r->stats.max_abs_error_block)
                                          : nlohmann::json(nullptr);
    if (r->stats.max_abs_error_act_mm) {  // with --servo: the actual (servo) positions too
      j["max_abs_contour_error_actual_mm"] = *r->stats.max_abs_error_act_mm;
      j["max_abs_contour_error_actual_time_s"] = r->stats.max_abs_error_act_t_s.value_or(0.0);
    }
    j["contour_error"] = r->reversal       ? "signed, along the test's error direction (Eq. 16)"
                         : r->singularity ? "distance of the tool (ball centre) to the programmed "
                                            "path; surface error: its component along the "
                                            "surface normal"
                                          : "distance of the tool tip to the programmed path";
    j["program"] = o.program;
    j["dialect"] = std::string(nc::to_string(prog->dialect));
    j["lines"] = prog->lines;
    j["motion_blocks"] = prog->motion_blocks;
    j["path_points"] = prog->path.size();
    j["path_length_mm"] = prog->path.length_mm();
    j["motion_time_s"] = r->stats.motion_time_s;
    j["cycles"] = r->stats.cycles;
    j["rapid_cycles_excluded"] = r->rapid_cycles;
    j["rapid_rate_mm_per_min"] = *rapid;
    j["warnings"] = warnings;
    j["program_modes"] = modes;
    arr.push_back(std::move(j));
    auto opt = [](const std::optional<double>& v) {
      return v ? fmt::format("{:+.6f}", *v) : std::string("-");
    };
    const std::string at_line =
        r->stats.max_abs_error_block >= 0
            ? fmt::format("{} N{}", r->stats.max_abs_error_line, r->stats.max_abs_error_block)
            : fmt::format("{}", r->stats.max_abs_error_line);
    table += fmt::format("{:>6} {:>12.6f} {:>10.3f} {:>10} {:>10} {:>10} {:>8}\n", to_string(sch),
                         r->stats.max_abs_error_mm, r->stats.max_abs_error_t_s,
                         r->reversal ? opt(r->reversal->plateau_before_mm) : "-",
                         r->reversal ? opt(r->reversal->plateau_after_mm) : "-",
                         r->reversal ? opt(r->reversal->step_mm) : "-", at_line);
  }
  std::size_t n_series = 0;
  for (Job& job : jobs) {
    if (auto c = job.series->commit(); !c) return report_error(c.error());
    n_series += job.series->file_name().empty() ? 0 : 1;
  }
  if (auto c = report::write_file_atomic(dir / "summary.json", arr.dump(2) + "\n"); !c) {
    return report_error(c.error());
  }
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  for (const auto& w : prog->warnings) std::fprintf(stderr, "%s\n", w.to_string().c_str());
  std::printf("%s: %s, %zu lines, %zu motion blocks, %.3f mm%s\n", o.program.c_str(),
              std::string(nc::to_string(prog->dialect)).c_str(), prog->lines, prog->motion_blocks,
              prog->path.length_mm(),
              rev ? fmt::format(", reversal test of {}", rev->axis).c_str() : "");
  std::fputs(table.c_str(), stdout);
  if (!sing.runs.empty()) {
    std::printf("near-singularity test (from the program's header):\n");
    std::fputs(report::singularity_table(sing).c_str(), stdout);
  }
  std::printf("wrote %s and %zu time series to %s\n", (target / "summary.json").c_str(), n_series,
              target.c_str());
  return k_exit_ok;
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& action) {
  auto opts = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Simulate an NC program (Fanuc, Siemens, Heidenhain, LinuxCNC, ISO G-code)");
  sub->add_option("program", opts->program, "NC program file")
      ->type_name("FILE")->required();
  sub->add_option("--dialect", opts->dialect, "auto, fanuc, siemens, heidenhain or linuxcnc")
      ->type_name("NAME")
      ->capture_default_str();
  opts->machine.add_to(*sub);
  opts->smoothing.add_to(*sub);
  opts->ik_choice.add_to(*sub);
  sub->add_option("--scheme", opts->scheme, "Smoothing scheme: mcs, wcs, planned, both (mcs, wcs) or all")
      ->type_name("SCHEME")
      ->capture_default_str();
  sub->add_option("--out", opts->out, "Output directory")
      ->type_name("DIR")->capture_default_str();
  opts->run.add_to(*sub);
  sub->add_flag("--lenient", opts->lenient,
                "Unknown codes that cannot change the path become warnings (listed in the summary); codes that move an axis stay errors");
  sub->add_option("--max-errors", opts->max_errors,
                  "Errors of the program reported before reading stops, in [1, 1000] (every "
                  "located error is reported, in order)")
      ->type_name("N")
      ->capture_default_str();
  sub->add_option("--rapid-rate", opts->rapid_rate, "Rapid (G0) speed, mm/min, in [1, 1e6]")
      ->type_name("MM/MIN")
      ->capture_default_str();
  sub->add_option("--chord-tol", opts->chord_tol,
                  "Chord tolerance for arcs and machine-axis moves, mm, in [1e-6, 1]")
      ->type_name("MM")
      ->capture_default_str();
  sub->add_option("--reversal-axis", opts->reversal_axis,
                  "Analyse the program as a reversal test of this axis (C, A, B); default: "
                  "from its ROTSYNC REVERSAL header comment")
      ->type_name("AXIS");
  sub->add_option("--control", opts->control,
                  "Reproduce a real control's motion instead: linuxcnc (LinuxCNC 2.9, with --ini)")
      ->type_name("NAME");
  sub->add_option("--ini", opts->ini,
                  "LinuxCNC INI file of --control linuxcnc (limits, servo period, kinematics, "
                  "tool table); with --machine, the machine file gives the kinematics")
      ->type_name("FILE");
  sub->callback([opts, sub, &action] {
    opts->machine_given = sub->get_option("--machine")->count() > 0;
    action = [opts] { return run(*opts); };
  });
}

}  // namespace rotsync::cli
