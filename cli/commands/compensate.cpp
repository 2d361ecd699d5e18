// rotsync compensate: rewrite a program so that the control's per-axis smoothing leaves no
// synchronisation error.
#include "rotsync/run/compensate.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include "commands/commands.hpp"
#include "commands/program_options.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/report/atomic_file.hpp"

namespace rotsync::cli {
namespace {

struct CompensateOptions {
  ProgramReadOptions read;
  std::string out = "out";
  std::string target = "wcs";
  double block_ms = 4.0;
  std::optional<double> block_mm;
  int decimals = 4;
  std::string uncertainty;  ///< "3%" or "0.03"
  bool robust = false;
  int iterations = 8;
  double regularisation = 1e-4;
  SmoothingOptions smoothing;
  MachineOptions machine;
  IkChoiceOptions ik_choice;
};

Result<double> parse_uncertainty(const std::string& text) {
  if (text.empty()) return 0.0;
  std::string t = text;
  double scale = 1.0;
  if (!t.empty() && t.back() == '%') t.pop_back(), scale = 0.01;
  auto v = parse_number("--model-uncertainty", t, "[0, 50] % (e.g. 3%, or 0.03)");
  if (!v) return Unexpected{v.error()};
  return *v * scale;
}

int run(const CompensateOptions& o) {
  auto dialect = parse_read_dialect(o.read.dialect);
  if (!dialect) return report_error(dialect.error());
  auto machine = o.machine.resolve();
  if (!machine) return report_error(machine.error());
  auto sim = o.smoothing.sim_config(*machine);
  if (!sim) return report_error(sim.error());
  auto ik = o.ik_choice.ik();
  if (!ik) return report_error(ik.error());
  sim->ik = *ik;
  auto u = parse_uncertainty(o.uncertainty);
  if (!u) return report_error(u.error());
  run::CompensateRequest req;
  req.read = o.read.read_options(*dialect, *machine, *ik);
  auto prog = nc::read_program_file(o.read.program, req.read);
  if (!prog) return report_error(prog.error());
  const std::filesystem::path in(o.read.program);
  req.program = std::move(*prog);
  req.program_name = in.stem().string() + "_compensated" + in.extension().string();
  req.machine = *machine;
  req.sim = *sim;
  req.target = o.target == "planned" ? run::CompensateTarget::Planned : run::CompensateTarget::Wcs;
  req.block_s = o.block_ms * 1e-3;
  req.block_mm = o.block_mm;
  req.rotary_tolerance_rad = deg_to_rad(o.smoothing.rotary_tolerance_deg);
  req.decimals = o.decimals;
  req.model_uncertainty = *u;
  req.robust = o.robust;
  req.max_iterations = o.iterations;
  req.regularisation = o.regularisation;
  auto rep = run::compensate(req);
  if (!rep) {
    // The request's fields by the options that set them.
    static const std::pair<const char*, const char*> k_flags[] = {
        {"block_s", "--block-ms"},
        {"block_mm", "--block-mm"},
        {"decimals", "--decimals"},
        {"model_uncertainty", "--model-uncertainty"},
        {"robust", "--robust"},
        {"max_iterations", "--iterations"},
        {"regularisation", "--regularisation"},
        {"rotary_tolerance_rad", "--rotary-tolerance"}};
    for (const auto& [field, flag] : k_flags) {
      if (rep.error().field != field) continue;
      // The option leads; its field is not rendered again ("----decimals: --decimals ...").
      Error e = with_option(flag, rep.error());
      e.field.clear();
      return report_error(e);
    }
    return report_error(rep.error());
  }

  auto out_dir = report::OutputDir::create(o.out, "--out");
  if (!out_dir) return report_error(out_dir.error());
  run::CompensateOutput what{o.read.program, req.program_name, machine->name,
                             o.smoothing.describe()};
  auto written = run::write_compensate_output(out_dir->path(), what, req, *rep);
  if (!written) return report_error(written.error());
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  std::fputs(run::compensate_table(what, *rep).c_str(), stdout);
  std::printf("wrote %s, summary.json%s to %s\n", req.program_name.c_str(),
              *written ? ", compensate.png" : "", o.out.c_str());
  return k_exit_ok;
}

void declare(CLI::App& sub, CompensateOptions& o) {
  sub.description(
      "Rewrite an NC program so that the control's per-axis smoothing leaves no "
      "synchronisation error");
  o.smoothing.rotary_tolerance_deg = 5.0;  // the blend of a rotary reversal takes degrees
  o.read.add_program_to(sub);
  o.machine.add_to(sub);
  o.smoothing.add_to(sub);
  o.ik_choice.add_to(sub);
  add_choice(sub, "--target", o.target,
             "The motion to produce: wcs (the path smoothed along its length, rotary reversals "
             "blended within --rotary-tolerance) or planned",
             "NAME", {"wcs", "planned"});
  add_number(sub, "--block-ms", o.block_ms, "Block duration of the written cuts, ms", "MS");
  add_number(sub, "--block-mm", o.block_mm,
             "Block length of the written cuts instead, mm, in [0.001, 1000]", "MM");
  add_whole(sub, "--decimals", o.decimals, "Decimals of mm and deg values written, 3..9", "N");
  sub.add_option("--model-uncertainty", o.uncertainty,
                 "Relative uncertainty of the time constants (e.g. 3%): report the worst "
                 "contour error over the perturbed models")
      ->type_name("U");
  sub.add_flag("--robust", o.robust,
               "Solve for all perturbed models at once (with --model-uncertainty)");
  add_whole(sub, "--iterations", o.iterations, "Full-model corrections at most, 0..100", "N");
  add_number(sub, "--regularisation", o.regularisation,
             "Weight of the block points' second differences, relative, in [0, 1]", "W");
  o.read.add_geometry_to(sub);
  sub.add_flag("--lenient", o.read.lenient,
               "Unknown codes that cannot change the path become warnings");
  add_output_dir(sub, o.out);
}

}  // namespace

void add_compensate_command(CLI::App& app, Action& action) {
  add_command(app, action, "compensate", run, declare);
}

}  // namespace rotsync::cli
