// rotsync generate reversal|singularity: a test as an NC program for a real control.
#include "rotsync/run/generate.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <optional>

#include "commands/commands.hpp"
#include "commands/measure_common.hpp"
#include "commands/singularity_options.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/nc/writer.hpp"
#include "rotsync/report/atomic_file.hpp"

namespace rotsync::cli {
namespace {

/// The options of every `generate` subcommand: the control and what surrounds the motion.
struct NcOutputOptions {
  std::string dialect;
  std::string out;
  std::string work_offset;
  std::optional<int> tool;
  std::optional<double> spindle;  ///< rpm
  int decimals = 6;
  bool no_line_numbers = false;

  void add_to(CLI::App& sub) {
    sub.add_option("--dialect", dialect, "Control: fanuc, siemens, heidenhain, linuxcnc")
        ->type_name("NAME")
        ->required();
    sub.add_option("-o,--output", out, "Output file (default: standard output)")->type_name("FILE");
    sub.add_option("--work-offset", work_offset,
                   "Work offset start-up line, e.g. G54 (Heidenhain: a preset number)")
        ->type_name("CODE");
    add_whole(sub, "--tool", tool, "Tool number, 0 .. 9999: tool change and length offset", "N");
    // The writer takes any spindle speed: the range is the CLI's.
    sub.add_option("--spindle", spindle, "Spindle speed, rpm, in [0, 1e6] (S word with M3)")
        ->type_name("RPM")
        ->check(number_in(0.0, 1e6, "rpm"));
    add_whole(sub, "--decimals", decimals, "Decimals of mm and deg values, 3..9", "N");
    sub.add_flag("--no-line-numbers", no_line_numbers, "No N words (ISO dialects)");
  }

  [[nodiscard]] Result<nc::Dialect> parsed_dialect() const {
    auto d = nc::parse_dialect(dialect);
    if (!d || *d == nc::Dialect::Auto) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("--dialect must be fanuc, siemens, heidenhain or linuxcnc (got '{}')",
                              dialect));
    }
    return *d;
  }

  /// Work offset, tool, spindle, decimals and line numbers into `w`.
  [[nodiscard]] Result<void> fill(nc::WriteOptions& w) const {
    if (!work_offset.empty()) w.work_offset = work_offset;
    w.tool = tool;
    w.spindle_rpm = spindle;
    w.decimals = decimals;
    w.line_numbers = !no_line_numbers;
    return {};
  }

  /// Write the program (atomically) or print it; the exit status.
  [[nodiscard]] int emit(const Result<run::GeneratedProgram>& p, nc::Dialect d) const {
    if (!p) return report_error(p.error());
    if (out.empty() || out == "-") {
      std::fputs(p->text.c_str(), stdout);
      return k_exit_ok;
    }
    if (auto c = report::write_file_atomic(out, p->text); !c) return report_error(c.error());
    std::fprintf(stderr, "wrote %s (%s, %zu motion blocks)\n", out.c_str(),
                 std::string(nc::to_string(d)).c_str(), p->motion_blocks);
    return k_exit_ok;
  }
};

// --- generate reversal -----------------------------------------------------------------

struct ReversalGenerateOptions {
  ReversalTestOptions test;
  NcOutputOptions nc;
  MachineOptions machine;
};

int run_reversal(const ReversalGenerateOptions& o) {
  auto dialect = o.nc.parsed_dialect();
  if (!dialect) return report_error(dialect.error());
  if (o.test.feed.size() != 1) {
    return report_error(Error{ErrorCode::InvalidArgument,
                              fmt::format("--feed: give one feed (got {})", o.test.feed.size())});
  }
  auto machine = o.machine.resolve();
  if (!machine) return report_error(machine.error());
  auto t = o.test.config(o.test.feed.front(), *machine);
  if (!t) return report_error(t.error());
  nc::WriteOptions w;
  w.machine = *machine;
  if (auto f = o.nc.fill(w); !f) return report_error(f.error());
  return o.nc.emit(run::generate_reversal(*t, *dialect, w), *dialect);
}

// --- generate singularity --------------------------------------------------------------

struct SingularityGenerateOptions {
  SingularityTestOptions test;
  NcOutputOptions nc;
  MachineOptions machine;
  std::string form = "vector";
  double cycle = 0.001;  ///< s
  int vector_decimals = 7;
};

int run_singularity(const SingularityGenerateOptions& o) {
  auto dialect = o.nc.parsed_dialect();
  if (!dialect) return report_error(dialect.error());
  run::SingularityProgramRequest q;
  q.tool_vector = o.form == "vector";
  auto t = o.test.config();
  if (!t) return report_error(t.error());
  q.test = *t;
  auto ik = o.test.ik();
  if (!ik) return report_error(ik.error());
  q.ik = *ik;
  q.cycle_s = o.cycle;
  q.dialect = *dialect;
  auto machine = o.machine.resolve();
  if (!machine) return report_error(machine.error());
  q.write.machine = *machine;
  q.write.vector_decimals = o.vector_decimals;
  if (auto f = o.nc.fill(q.write); !f) return report_error(f.error());
  auto p = run::generate_singularity(q);
  if (!p && p.error().field == "machine") {  // "NAME: the test's tool orientation is not ..."
    Error e = p.error();
    e.field.clear();
    e.message = "--machine " + e.message;
    return report_error(e);
  }
  return o.nc.emit(p, *dialect);
}

void declare_reversal(CLI::App& sub, ReversalGenerateOptions& o) {
  sub.description("The reversal test (paper §2) as an NC program with tool center point control");
  o.test.add_to(sub, "Tool-tip feed, mm/min (one feed)");
  o.nc.add_to(sub);
  o.machine.add_to(sub);
}

void declare_singularity(CLI::App& sub, SingularityGenerateOptions& o) {
  sub.description(
      "The near-singularity test (paper §5) as an NC program: tool vectors (the control's "
      "IK) or rotary angles");
  o.test.add_to(sub);
  add_choice(sub, "--form", o.form,
             "vector: tool orientation as a WCS unit vector (G43.5 I J K, A3= B3= C3=, LN TX TY "
             "TZ); angles: rotary axes from rotsync's IK",
             "NAME", {"vector", "angles"});
  add_whole(sub, "--vector-decimals", o.vector_decimals, "Decimals of tool-vector components, 3..9",
            "N");
  add_number(sub, "--cycle", o.cycle,
             "Interpolation cycle that sizes automatic transition blocks, s, in [1e-6, 0.1] (as "
             "'rotsync singularity --cycle')",
             "S");
  o.nc.add_to(sub);
  o.machine.add_to(sub);
}

}  // namespace

void add_generate_command(CLI::App& app, Action& action) {
  CLI::App* gen = app.add_subcommand("generate", "Write a test as an NC program for a control");
  gen->require_subcommand(1);
  add_command(*gen, action, "reversal", run_reversal, declare_reversal);
  add_command(*gen, action, "singularity", run_singularity, declare_singularity);
}

}  // namespace rotsync::cli
