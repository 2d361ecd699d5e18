// rotsync simulate: any NC program through the virtual control.
#include "rotsync/run/simulate.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands/commands.hpp"
#include "commands/program_options.hpp"
#include "commands/run_options.hpp"
#include "commands/simulate_linuxcnc.hpp"
#include "rotsync/report/simulate_report.hpp"
#include "rotsync/report/singularity_report.hpp"

namespace rotsync::cli {
namespace {

struct SimulateOptions {
  ProgramReadOptions read;
  std::string reversal_axis;
  std::size_t max_errors = 20;  ///< located errors of the program reported before stopping
  std::size_t worst = 5;        ///< blocks listed by contour error
  SimulatingOptions sim;
  IkChoiceOptions ik_choice;  ///< how tool vectors (G43.5 I J K, A3=, TX) are solved
  std::string control;        ///< "" (rotsync's smoothing models) or "linuxcnc"
  std::string ini;            ///< --ini: the LinuxCNC configuration of --control linuxcnc
  /// Whether --machine, --tolerance, --rotary-tolerance were given (else the program's own).
  const CLI::Option* machine_opt = nullptr;
  const CLI::Option* tolerance_opt = nullptr;
  const CLI::Option* rotary_tolerance_opt = nullptr;
};

/// --control linuxcnc --ini FILE [--machine M]: LinuxCNC 2.9's motion.
int run_control(const SimulateOptions& o) {
  if (o.control.empty()) {
    return report_error(
        Error{ErrorCode::InvalidArgument, "--ini: give --control linuxcnc with it"});
  }
  if (o.ini.empty()) {
    return report_error(
        Error{ErrorCode::InvalidArgument, "--control linuxcnc needs --ini FILE.ini"});
  }
  LinuxcncSimulateArgs a{o.read.program, o.ini,     o.sim.out,
                         std::nullopt,   o.sim.run, o.sim.smoothing.max_cycles};
  if (o.machine_opt->count() > 0) {
    auto m = o.sim.machine.resolve();
    if (!m) return report_error(m.error());
    a.machine = *m;
  }
  return run_simulate_linuxcnc(a);
}

/// The request the options describe (the settings' ranges are the library's).
Result<run::SimulateRequest> request(const SimulateOptions& o) {
  run::SimulateRequest q;
  q.program = o.read.program;
  auto dialect = parse_read_dialect(o.read.dialect);
  if (!dialect) return Unexpected{dialect.error()};
  auto schemes = parse_schemes(o.sim.scheme);
  if (!schemes) return Unexpected{schemes.error()};
  q.schemes = *schemes;
  auto filter = o.sim.smoothing.filter();
  if (!filter) return Unexpected{filter.error()};
  auto machine = o.sim.machine.resolve();
  if (!machine) return Unexpected{machine.error()};
  auto sim = o.sim.smoothing.sim_config(*machine);
  if (!sim) return Unexpected{sim.error()};
  q.sim = *sim;
  auto ik = o.ik_choice.ik();
  if (!ik) return Unexpected{ik.error()};
  q.read = o.read.read_options(*dialect, *machine, *ik);
  q.read.max_errors = o.max_errors;
  if (!o.reversal_axis.empty()) q.reversal_axis = o.reversal_axis[0];  // C, A or B (CLI11)
  q.worst_blocks = o.worst;
  q.tolerance_given = o.tolerance_opt->count() > 0;
  q.rotary_tolerance_given = o.rotary_tolerance_opt->count() > 0;
  q.out = o.sim.out;
  q.out_name = "--out";
  return q;
}

void print(const SimulateOptions& o, const report::SimulateReport& rep) {
  for (const auto& w : rep.warnings) std::fprintf(stderr, "%s\n", w.c_str());
  std::printf("%s: %s, %zu lines, %zu motion blocks, %.3f mm%s\n", rep.program.c_str(),
              rep.dialect.c_str(), rep.lines, rep.motion_blocks, rep.path_length_mm,
              rep.reversal_test
                  ? fmt::format(", reversal test of {}", rep.reversal_test->axis).c_str()
                  : "");
  std::fputs(report::simulate_table(rep).c_str(), stdout);
  if (const auto sing = report::simulate_singularity(rep); !sing.runs.empty()) {
    std::printf("near-singularity test (from the program's header):\n");
    std::fputs(report::singularity_table(sing).c_str(), stdout);
  }
  std::size_t n_series = 0;
  for (const auto& r : rep.runs) n_series += r.series_file.empty() ? 0 : 1;
  const std::filesystem::path target(o.sim.out);
  std::printf("wrote %s and %zu time series to %s\n", (target / "summary.json").c_str(), n_series,
              target.c_str());
}

int run(const SimulateOptions& o) {
  if (!o.control.empty() || !o.ini.empty()) return run_control(o);
  auto q = request(o);
  if (!q) return report_error(q.error());
  auto rep = o.sim.run.call("simulate", *q, [](const auto& r) { return run::simulate(r); });
  if (!rep) return report_error(rep.error());
  print(o, *rep);
  return k_exit_ok;
}

void declare(CLI::App& sub, SimulateOptions& o) {
  sub.description("Simulate an NC program (Fanuc, Siemens, Heidenhain, LinuxCNC, ISO G-code)");
  o.read.add_program_to(sub);
  o.sim.machine.add_to(sub);
  o.sim.smoothing.add_to(sub);
  o.ik_choice.add_to(sub);
  o.sim.add_outputs_to(sub);
  sub.add_flag("--lenient", o.read.lenient,
               "Unknown codes that cannot change the path become warnings (listed in the "
               "summary); codes that move an axis stay errors");
  add_whole(sub, "--max-errors", o.max_errors,
            "Errors of the program reported before reading stops, in [1, 1000] (every located "
            "error is reported, in order)",
            "N");
  add_whole(sub, "--worst", o.worst, "Blocks listed by contour error (largest first), in [0, 1000]",
            "N");
  o.read.add_geometry_to(sub);
  sub.add_option("--reversal-axis", o.reversal_axis,
                 "Analyse the program as a reversal test of this axis (C, A, B); default: "
                 "from its ROTSYNC REVERSAL header comment")
      ->type_name("AXIS")
      ->check(CLI::IsMember({"C", "A", "B"}));
  sub.add_option("--control", o.control,
                 "Reproduce a real control's motion instead: linuxcnc (LinuxCNC 2.9, with --ini)")
      ->type_name("NAME")
      ->check(CLI::IsMember({"linuxcnc"}));
  sub.add_option("--ini", o.ini,
                 "LinuxCNC INI file of --control linuxcnc (limits, servo period, kinematics, "
                 "tool table); with --machine, the machine file gives the kinematics")
      ->type_name("FILE");
  o.machine_opt = sub.get_option("--machine");
  o.tolerance_opt = sub.get_option("--tolerance");
  o.rotary_tolerance_opt = sub.get_option("--rotary-tolerance");
}

}  // namespace

void add_simulate_command(CLI::App& app, Action& action) {
  add_command(app, action, "simulate", run, declare);
}

}  // namespace rotsync::cli
