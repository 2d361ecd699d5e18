// rotsync generate reversal|singularity: a test as an NC program for a real control.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "commands/commands.hpp"
#include "commands/measure_common.hpp"
#include "commands/singularity_options.hpp"
#include "rotsync/testpiece/markers.hpp"
#include "rotsync/kinematics/path_ik.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/nc/writer.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/testpiece/reversal.hpp"
#include "rotsync/testpiece/singularity.hpp"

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
    sub.add_option("-o,--output", out, "Output file (default: standard output)")
        ->type_name("FILE");
    sub.add_option("--work-offset", work_offset,
                   "Work offset start-up line, e.g. G54 (Heidenhain: a preset number)")
        ->type_name("CODE");
    sub.add_option("--tool", tool, "Tool number, 0 .. 9999: tool change and length offset")
        ->type_name("N")
        ->transform(whole_number());
    // The writer takes any spindle speed: the range is the CLI's.
    sub.add_option("--spindle", spindle, "Spindle speed, rpm, in [0, 1e6] (S word with M3)")
        ->type_name("RPM")
        ->check(number_in(0.0, 1e6, "rpm"));
    sub.add_option("--decimals", decimals, "Decimals of mm and deg values, 3..9")
        ->type_name("N")
        ->transform(whole_number())
        ->capture_default_str();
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
  [[nodiscard]] int emit(const Path& path, nc::Dialect d, const nc::WriteOptions& w) const {
    auto text = nc::write_program(path, d, w);
    if (!text) return report_error(text.error());
    if (out.empty() || out == "-") {
      std::fputs(text->c_str(), stdout);
      return k_exit_ok;
    }
    if (auto c = report::write_file_atomic(out, *text); !c) return report_error(c.error());
    std::fprintf(stderr, "wrote %s (%s, %zu motion blocks)\n", out.c_str(),
                 std::string(nc::to_string(d)).c_str(), path.size());
    return k_exit_ok;
  }
};

// --- generate reversal -----------------------------------------------------------------

struct ReversalGenerateOptions {
  ReversalTestOptions test;
  NcOutputOptions nc;
  MachineOptions machine;
};

/// Header comment lines stating the test, its parameters and the tool.
std::vector<std::string> reversal_header(const testpiece::ReversalConfig& t,
                                         const kinematics::Machine& m, nc::Dialect d) {
  const auto g = *testpiece::reversal_geometry(t.axis);
  const char n = g.error_dir.x() != 0 ? 'X' : g.error_dir.y() != 0 ? 'Y' : 'Z';
  const char f = g.feed_dir.x() != 0 ? 'X' : g.feed_dir.y() != 0 ? 'Y' : 'Z';
  const int ri = m.rotary_index(t.axis);
  const char other = m.rotary[static_cast<std::size_t>(1 - ri)].name;
  const double s = nc::rotary_word_sign(d, m, ri);
  std::vector<std::string> h;
  h.push_back(
      fmt::format("REVERSAL TEST OF ROTARY AXIS {} (LI, IBARAKI, WANG): DYNAMIC "
                  "SYNCHRONISATION ERROR OF ROTARY AND LINEAR AXES",
                  t.axis));
  h.push_back(fmt::format(
      "PATH: STRAIGHT LINE {}{:g} (X0 FROM THE {} AXIS), {}{:g} TO {}{:g} "
      "({:g} MM), OTHER COORDINATE 0",
      n, t.offset_mm, t.axis, f, t.y_start(), f, t.y_start() + t.length_mm, t.length_mm));
  h.push_back(
      fmt::format("ROTARY: {} 0 -> {:g} -> 0 DEG (AS WRITTEN HERE), REVERSING AT THE "
                  "MIDDLE; {} HELD AT 0",
                  t.axis, s * t.peak_deg, other));
  h.push_back(
      fmt::format("FEED {:g} MM/MIN AT THE TOOL TIP, {} AT {:.2f} DEG/MIN; {} BLOCK(S) "
                  "PER HALF",
                  t.feed_mm_min, t.axis, rad_per_s_to_deg_per_min(testpiece::reversal_omega(t)),
                  t.blocks_per_half));
  h.push_back(
      fmt::format("MEASURE: CONTOUR ERROR ALONG {} OF THE WORKPIECE; COMPARE WITH "
                  "'ROTSYNC SIMULATE' OF THIS FILE",
                  n));
  h.push_back(testpiece::reversal_marker(t));
  return h;
}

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
  auto path = testpiece::reversal_path(*t, *machine);
  if (!path) return report_error(path.error());

  nc::WriteOptions w;
  w.machine = *machine;
  w.program_name = fmt::format("REV{}", t->axis);
  w.comments = reversal_header(*t, *machine, *dialect);
  if (auto f = o.nc.fill(w); !f) return report_error(f.error());
  return o.nc.emit(*path, *dialect, w);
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

std::vector<std::string> singularity_header(const testpiece::SingularityConfig& t, int blocks,
                                            bool vector, const kinematics::IkOptions& ik) {
  std::vector<std::string> h;
  h.push_back(
      "NEAR-SINGULARITY TEST (LI, IBARAKI, WANG, SEC. 5): PLANE Z = Y (45 DEG FROM THE XZ "
      "PLANE), BALL END MILL FED ALONG +X");
  h.push_back(fmt::format(
      "PATH: BALL CENTRE X{:g} TO X{:g} AT Y{:g} Z{:.4f} (BALL RADIUS {:g} MM, TOOL LENGTH TO "
      "THE BALL CENTRE)",
      -0.5 * t.length_mm, 0.5 * t.length_mm, t.y_mm, t.y_mm + t.ball_radius_mm * std::sqrt(2.0),
      t.ball_radius_mm));
  h.push_back(fmt::format(
      "TOOL TILTED {:g} DEG ABOUT Y FOR X < 0 AND ABOUT X FOR X > 0; THE TILT AXIS TURNS "
      "OVER X{:g}..X{:g} IN {} BLOCKS",
      t.tilt_deg, -0.5 * t.transition_mm, 0.5 * t.transition_mm, blocks));
  h.push_back(fmt::format("FEED {:g} MM/MIN AT THE BALL CENTRE", t.feed_mm_min));
  h.push_back(vector ? std::string("ORIENTATION AS A TOOL VECTOR: THE CONTROL'S OWN INVERSE "
                                   "KINEMATICS CHOOSES THE ROTARY AXES (THE PRIMARY AXIS "
                                   "SWINGS ABOUT 90 DEG NEAR X0)")
                     : fmt::format("ORIENTATION AS ROTARY ANGLES FROM ROTSYNC'S INVERSE "
                                   "KINEMATICS (BRANCH {}, POLE TOLERANCE {:g} DEG)",
                                   kinematics::to_string(ik.branch), rad_to_deg(ik.pole_tol_rad)));
  h.push_back(
      "MEASURE: CONTOUR ERROR NORMAL TO THE PLANE NEAR X0; COMPARE WITH 'ROTSYNC SIMULATE' "
      "OF THIS FILE");
  testpiece::SingularityConfig marked = t;
  marked.transition_blocks = blocks;
  h.push_back(testpiece::singularity_marker(marked));
  return h;
}

int run_singularity(const SingularityGenerateOptions& o) {
  auto dialect = o.nc.parsed_dialect();
  if (!dialect) return report_error(dialect.error());
  const bool vector = o.form == "vector";
  auto t = o.test.config();
  if (!t) return report_error(t.error());
  auto ik = o.test.ik();
  if (!ik) return report_error(ik.error());
  const double* cycle = &o.cycle;
  if (auto p = testpiece::check_pole_tolerance(*t, ik->pole_tol_rad); !p) {
    return report_error(p.error());
  }
  auto machine = o.machine.resolve();
  if (!machine) return report_error(machine.error());
  auto path = testpiece::singularity_path(*t, *cycle);
  if (!path) return report_error(path.error());
  // Both forms: the machine must reach every orientation (the angles form writes them).
  auto solved = kinematics::with_rotary_angles(*path, *machine, *ik);
  if (!solved) {
    return report_error(Error{ErrorCode::InvalidArgument,
                              fmt::format("--machine {}: the test's tool orientation is not "
                                          "reachable: {}",
                                          machine->name, solved.error().message)});
  }
  const int blocks = testpiece::singularity_transition_blocks(*t, *cycle);

  nc::WriteOptions w;
  w.machine = *machine;
  w.program_name = "SINGULAR";
  w.program_number = 1001;
  w.comments = singularity_header(*t, blocks, vector, *ik);
  w.tool_vector = vector;
  w.vector_decimals = o.vector_decimals;
  if (auto f = o.nc.fill(w); !f) return report_error(f.error());
  return o.nc.emit(vector ? *path : *solved, *dialect, w);
}

}  // namespace

void add_generate_command(CLI::App& app, Action& action) {
  CLI::App* gen = app.add_subcommand("generate", "Write a test as an NC program for a control");
  gen->require_subcommand(1);

  auto rev = std::make_shared<ReversalGenerateOptions>();
  CLI::App* sub = gen->add_subcommand(
      "reversal", "The reversal test (paper §2) as an NC program with tool center point control");
  rev->test.add_to(*sub, "Tool-tip feed, mm/min (one feed)");
  rev->nc.add_to(*sub);
  rev->machine.add_to(*sub);
  sub->callback([rev, &action] { action = [rev] { return run_reversal(*rev); }; });

  auto sing = std::make_shared<SingularityGenerateOptions>();
  CLI::App* s = gen->add_subcommand(
      "singularity",
      "The near-singularity test (paper §5) as an NC program: tool vectors (the control's IK) "
      "or rotary angles");
  sing->test.add_to(*s);
  s->add_option("--form", sing->form,
                "vector: tool orientation as a WCS unit vector (G43.5 I J K, A3= B3= C3=, LN TX "
                "TY TZ); angles: rotary axes from rotsync's IK")
      ->type_name("NAME")
      ->check(CLI::IsMember({"vector", "angles"}))
      ->capture_default_str();
  s->add_option("--cycle", sing->cycle,
                "Interpolation cycle that sizes automatic transition blocks, s, in [1e-6, 0.1] (as "
                "'rotsync singularity --cycle')")
      ->type_name("S")
      ->check(finite_number())
      ->capture_default_str();
  s->add_option("--vector-decimals", sing->vector_decimals,
                "Decimals of tool-vector components, 3..9")
      ->type_name("N")
      ->transform(whole_number())
      ->capture_default_str();
  sing->nc.add_to(*s);
  sing->machine.add_to(*s);
  s->callback([sing, &action] { action = [sing] { return run_singularity(*sing); }; });
}

}  // namespace rotsync::cli
