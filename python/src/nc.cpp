// nc/dialect.hpp, nc/reader.hpp, nc/writer.hpp, run/program.hpp: NC programs in and out, and
// their simulation (series as numpy arrays, as simulate()).
#include <fmt/format.h>

#include "common.hpp"
#include "long_call.hpp"
#include "rotsync/nc/dialect.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/nc/writer.hpp"
#include "rotsync/run/program.hpp"
#include "rotsync/testpiece/markers.hpp"
#include "sim_series.hpp"

namespace rotsync::python {

using namespace rotsync::nc;

namespace {

/// What simulate_program() returns in Python: the C++ result and the series.
struct PyProgramSimResult {
  run::ProgramSimResult result;
  py::dict series;
};

Dialect dialect_arg(const py::handle& h) {
  if (py::isinstance<py::str>(h)) {
    const auto s = h.cast<std::string>();
    if (auto d = parse_dialect(s)) return *d;
    throw_invalid(
        fmt::format("dialect must be auto, fanuc, siemens, heidenhain or linuxcnc (got '{}')", s));
  }
  return h.cast<Dialect>();
}

}  // namespace

void init_nc(py::module_& m, py::module_& sub) {
  py::enum_<Dialect>(m, "Dialect", "An NC dialect; Auto (reading only) detects it from the text.")
      .value("Auto", Dialect::Auto)
      .value("Fanuc", Dialect::Fanuc, "Fanuc 30i/31i-B5, G43.4/G43.5")
      .value("Siemens", Dialect::Siemens, "Siemens 840D sl, TRAORI")
      .value("Heidenhain", Dialect::Heidenhain, "Heidenhain TNC 640 Klartext, FUNCTION TCPM")
      .value("Linuxcnc", Dialect::Linuxcnc, "LinuxCNC 2.9, xyzbc-trt-kins");
  def_names<Dialect>(m, "dialect", "'auto', 'fanuc', 'siemens', 'heidenhain' or 'linuxcnc'",
                     "parse_dialect", &parse_dialect, "Dialect from its name, or None");
  m.def(
      "detect_dialect",
      [](const std::string& text, const std::optional<std::string>& file_name) {
        return file_name ? detect_dialect(text, *file_name) : detect_dialect(text);
      },
      py::arg("text"), py::arg("file_name") = py::none(),
      "Dialect of a program's text: a ROTSYNC DIALECT=... header comment, else the file name's "
      "extension (.ngc, .h, .mpf/.spf) if given, else the first telling construct, else Fanuc.");
  m.def("rotary_word_sign", &rotary_word_sign, py::arg("dialect"), py::arg("machine"),
        py::arg("index"),
        "Sign of machine rotary angle `index` (0 = R1, 1 = R2) as written in `dialect` (-1/+1 for "
        "linuxcnc).");

  readwrite(
      py::class_<ReadOptions>(m, "ReadOptions",
                              "How to read a program (the options of `rotsync simulate`).")
          .def(py::init([](const py::handle& dialect, kinematics::Machine machine, bool lenient,
                           double rapid, double chord, bool block_delete, kinematics::IkOptions ik,
                           std::size_t max_errors) {
                 return ReadOptions{dialect_arg(dialect),
                                    std::move(machine),
                                    lenient,
                                    rapid,
                                    chord,
                                    block_delete,
                                    ik,
                                    max_errors};
               }),
               py::arg("dialect") = Dialect::Auto,
               py::arg_v("machine", kinematics::paper_machine(), "paper_machine()"),
               py::arg("lenient") = false, py::arg("rapid_rate_mm_min") = 24000.0,
               py::arg("chord_tol_mm") = 0.001, py::arg("block_delete") = true,
               py::arg_v("ik", kinematics::IkOptions{}, "IkOptions()"), py::arg("max_errors") = 20)
          .def_readwrite(
              "ik", &ReadOptions::ik,
              "IkOptions for tool vectors (G43.5 I J K, A3= B3= C3=, TX TY TZ): branch, pole "
              "tolerance (CLI --branch, --pole-tol)")
          .def_property(
              "dialect", [](const ReadOptions& o) { return o.dialect; },
              [](ReadOptions& o, const py::handle& d) { o.dialect = dialect_arg(d); },
              "Dialect or its name"),
      "machine", &ReadOptions::machine, "Machine (a copy: assign to change)", "lenient",
      &ReadOptions::lenient, "unknown codes become warnings", "rapid_rate_mm_min",
      &ReadOptions::rapid_rate_mm_min, "G0 speed, mm/min", "chord_tol_mm",
      &ReadOptions::chord_tol_mm, "linearisation of arcs and TCP-off moves, mm", "block_delete",
      &ReadOptions::block_delete, "skip blocks starting with '/'", "max_errors",
      &ReadOptions::max_errors,
      "located errors reported before reading stops, 1..1000 (in rotsync.Error.errors)");

  py::class_<Diagnostic>(m, "Diagnostic", "A warning about a program.")
      .def_property_readonly("file", [](const Diagnostic& d) { return d.where.file; })
      .def_property_readonly("line", [](const Diagnostic& d) { return d.where.line; })
      .def_property_readonly("column", [](const Diagnostic& d) { return d.where.column; })
      .def_readonly("message", &Diagnostic::message)
      .def("to_string", &Diagnostic::to_string, "'file:line:col: warning: message'")
      .def("__str__", &Diagnostic::to_string);

  readonly(py::class_<Program>(m, "Program", "A program read into a Path."), "path", &Program::path,
           "WCS tool tip with programmed rotary angles on every point", "dialect",
           &Program::dialect, "the dialect read (detected for Auto)", "warnings",
           &Program::warnings, "list of Diagnostic", "modes", &Program::modes,
           "look-ahead and smoothing modes the program sets (Fanuc G5.1/G05.1/G08, Siemens "
           "CYCLE832/COMPCAD/G64x, Heidenhain CYCL DEF 32, LinuxCNC G64 P): list of Diagnostic, "
           "each with its line and the code as written (message); they do not change the path",
           "lines", &Program::lines, "text lines", "motion_blocks", &Program::motion_blocks,
           "blocks with motion", "header_comments", &Program::header_comments,
           "text of the comments before the first motion block")
      .def_property_readonly(
          "reversal",
          [](const Program& p) { return testpiece::find_reversal_marker(p.header_comments); },
          "ReversalConfig from the ROTSYNC REVERSAL header comment, or None")
      .def("__repr__", [](const Program& p) {
        return fmt::format(
            "Program(dialect={}, lines={}, motion_blocks={}, points={}, length_mm={})",
            to_string(p.dialect), p.lines, p.motion_blocks, p.path.size(), p.path.length_mm());
      });
  m.def("read_program",
        unwrapped<const std::string&, const std::string&, const ReadOptions&>(read_program),
        py::arg("text"), py::arg("file_name") = "<string>",
        py::arg_v("opt", ReadOptions{}, "ReadOptions()"),
        "Read a program from text (file_name is used in messages). Raises rotsync.Error: Parse "
        "located at file:line:col naming the word, InvalidArgument for bad options, NoSolution for "
        "tool vectors the machine cannot reach.");
  m.def(
      "read_program_file",
      [](const std::string& file, const ReadOptions& opt) {
        return unwrap(read_program_file(file, opt));
      },
      py::arg("file"), py::arg_v("opt", ReadOptions{}, "ReadOptions()"),
      "Read a program file (as `rotsync simulate PROGRAM`); Io error naming the file if "
      "unreadable.");
  m.def("reversal_marker", &testpiece::reversal_marker, py::arg("cfg"),
        "The ROTSYNC REVERSAL header comment text of a reversal test.");
  m.def(
      "parse_reversal_marker",
      [](const std::string& c) { return testpiece::parse_reversal_marker(c); }, py::arg("comment"),
      "ReversalConfig from a reversal_marker text, or None.");

  readwrite(
      py::class_<WriteOptions>(m, "WriteOptions",
                               "What goes around the motion blocks of a written program.")
          .def(
              py::init([](kinematics::Machine machine, std::string name, int number,
                          std::vector<std::string> comments, std::optional<std::string> work_offset,
                          std::optional<int> tool, std::optional<double> spindle_rpm, int decimals,
                          bool line_numbers, bool tool_vector, int vector_decimals) {
                return WriteOptions{std::move(machine),
                                    std::move(name),
                                    number,
                                    std::move(comments),
                                    std::move(work_offset),
                                    tool,
                                    spindle_rpm,
                                    decimals,
                                    line_numbers,
                                    tool_vector,
                                    vector_decimals};
              }),
              py::arg_v("machine", kinematics::paper_machine(), "paper_machine()"),
              py::arg("program_name") = "ROTSYNC", py::arg("program_number") = 1000,
              py::arg("comments") = std::vector<std::string>{}, py::arg("work_offset") = py::none(),
              py::arg("tool") = py::none(), py::arg("spindle_rpm") = py::none(),
              py::arg("decimals") = 6, py::arg("line_numbers") = true,
              py::arg("tool_vector") = false, py::arg("vector_decimals") = 7),
      "machine", &WriteOptions::machine, "rotary names and signs", "program_name",
      &WriteOptions::program_name, "program_number", &WriteOptions::program_number, "comments",
      &WriteOptions::comments, "header comment lines", "work_offset", &WriteOptions::work_offset,
      "e.g. 'G54', or None", "tool", &WriteOptions::tool, "tool number, or None", "spindle_rpm",
      &WriteOptions::spindle_rpm, "S word with M3, or None", "decimals", &WriteOptions::decimals,
      "decimals of mm and deg values, in [3, 9]", "line_numbers", &WriteOptions::line_numbers,
      "N words", "tool_vector", &WriteOptions::tool_vector,
      "program the tool orientation as a WCS unit vector (Fanuc G43.5 I J K, Siemens "
      "A3= B3= C3=, Heidenhain LN TX TY TZ) instead of rotary angles; not for linuxcnc",
      "vector_decimals", &WriteOptions::vector_decimals,
      "decimals of the vector components, in [3, 9]");
  m.def(
      "write_program",
      [](const Path& path, const py::handle& dialect, const WriteOptions& opt) {
        return unwrap(write_program(path, dialect_arg(dialect), opt));
      },
      py::arg("path"), py::arg("dialect"), py::arg_v("opt", WriteOptions{}, "WriteOptions()"),
      "The program text of a path (tool center point control on) for a Dialect or its name. "
      "Raises rotsync.Error for Auto, decimals out of range, a path without programmed rotary "
      "angles, or rotary names the dialect cannot write.");

  py::class_<PyProgramSimResult> result(
      m, "ProgramSimResult",
      (std::string("Result of simulate_program(): stats (max_abs_error_* over "
                   "feed moves only), rapid_cycles, reversal (ReversalSummary "
                   "or None) and the series by attribute or key: ") +
       k_series_doc)
          .c_str());
  result.def_property_readonly("stats", [](const PyProgramSimResult& r) { return r.result.stats; })
      .def_property_readonly(
          "rapid_cycles", [](const PyProgramSimResult& r) { return r.result.stats.rapid_cycles; },
          "cycles left out of the contour error")
      .def_property_readonly(
          "reversal", [](const PyProgramSimResult& r) { return r.result.reversal; },
          "ReversalSummary for a reversal-test program, else None");
  add_series_access(result, "ProgramSimResult");
  m.def(
      "simulate_program",
      [](const Program& program, const kinematics::Machine& machine, const SimConfig& sim,
         const std::optional<std::function<void(const Sample&)>>& sink,
         const std::optional<testpiece::ReversalConfig>& reversal, bool record) {
        Series s;
        if (record) s.reserve(program.path, sim);
        const SimConfig c = detached(sim);  // copies: used without the GIL
        const kinematics::Machine mc = machine;
        const std::optional<testpiece::ReversalConfig> rev = reversal;
        Result<run::ProgramSimResult> r = run_recorded(s, record, sink, [&](const SampleSink& k) {
          return run::simulate_program(program, mc, c, k, rev);
        });
        PyProgramSimResult out{unwrap(std::move(r)), py::dict()};
        if (record) out.series = std::move(s).to_dict();
        return out;
      },
      py::arg("program"), py::arg("machine"), py::arg_v("sim", SimConfig{}, "SimConfig()"),
      py::arg("sink") = py::none(), py::arg("reversal") = py::none(), py::arg("record") = true,
      "Simulate a program read by read_program (as `rotsync simulate`): the contour error of feed "
      "moves only; with `reversal` (default: the program's own header) signed along the test's "
      "error direction, with the reversal summary; otherwise the distance to the programmed path.");

  mirror(m, sub,
         {"Dialect", "parse_dialect", "detect_dialect", "rotary_word_sign", "ReadOptions",
          "Diagnostic", "Program", "read_program", "read_program_file", "reversal_marker",
          "parse_reversal_marker", "WriteOptions", "write_program", "ProgramSimResult",
          "simulate_program", "to_string"});
}

}  // namespace rotsync::python
