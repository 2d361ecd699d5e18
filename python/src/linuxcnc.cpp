// nc/linuxcnc_ini.hpp, nc/linuxcnc_program.hpp, run/linuxcnc.hpp: LinuxCNC 2.9 as a control
// model (`rotsync simulate PROGRAM --control linuxcnc --ini FILE.ini`): the INI read, the
// program read from home, the model run cycle by cycle, the series as numpy arrays.
#include "rotsync/run/linuxcnc.hpp"

#include <fmt/format.h>

#include <cstdint>

#include "common.hpp"
#include "long_call.hpp"
#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/nc/linuxcnc_program.hpp"
#include "sim_series.hpp"

namespace rotsync::python {

using namespace rotsync::nc;

namespace {

/// What simulate_linuxcnc() returns in Python: the run and its series.
struct PyLinuxcncResult {
  run::LinuxcncProgramRun result;
  py::dict series;
};

constexpr const char* k_linuxcnc_series_doc =
    "t (N,) s; joint (N, 5) joint commands X Y Z B C after the cubic stage, mm / deg; coarse "
    "(N, 5) inverse kinematics of the planned point; world (N, 6) planned world X Y Z A B C; "
    "vel (N,) planner speed, mm/s; line (N,) program line (0 idle) -- the columns of "
    "`rotsync simulate --control linuxcnc`'s CSV";

/// The per-cycle series, filled in C++ and handed to numpy without copies.
struct LinuxcncSeries {
  std::vector<double> t, joint, coarse, world, vel;
  std::vector<int> line;

  void add(const sim::LinuxcncSample& s) {
    t.push_back(s.t_s);
    joint.insert(joint.end(), s.joint.begin(), s.joint.end());
    coarse.insert(coarse.end(), s.coarse.begin(), s.coarse.end());
    world.insert(world.end(), s.world.begin(), s.world.end());
    vel.push_back(s.vel);
    line.push_back(s.line);
  }

  py::dict to_dict() && {
    const auto n = static_cast<py::ssize_t>(t.size());
    py::array_t<int> lines(n);
    for (py::ssize_t i = 0; i < n; ++i) lines.mutable_at(i) = line[static_cast<std::size_t>(i)];
    py::dict d;
    d["t"] = to_numpy(std::move(t), {n});
    d["joint"] = to_numpy(std::move(joint), {n, 5});
    d["coarse"] = to_numpy(std::move(coarse), {n, 5});
    d["world"] = to_numpy(std::move(world), {n, 6});
    d["vel"] = to_numpy(std::move(vel), {n});
    d["line"] = lines;
    return d;
  }
};

}  // namespace

void init_linuxcnc(py::module_& m, py::module_& sub) {
  py::enum_<LinuxcncKins>(m, "LinuxcncKins", "The kinematics module of a LinuxCNC configuration.")
      .value("XyzbcTrt", LinuxcncKins::XyzbcTrt, "xyzbc-trt-kins, tool centre point control on")
      .value("Identity", LinuxcncKins::Identity,
             "trivkins, or xyzbc-trt-kins with sparm=identityfirst: joints = world");

  readonly(py::class_<LinuxcncAxis>(m, "LinuxcncAxis",
                                    "One world axis of a LinuxCNC configuration ([AXIS_x])."),
           "present", &LinuxcncAxis::present, "the letter is in [TRAJ]COORDINATES", "max_velocity",
           &LinuxcncAxis::max_velocity, "MAX_VELOCITY, mm/s or deg/s", "max_acceleration",
           &LinuxcncAxis::max_acceleration, "MAX_ACCELERATION, mm/s^2 or deg/s^2")
      .def("__repr__", [](const LinuxcncAxis& a) {
        return fmt::format("LinuxcncAxis(present={}, max_velocity={}, max_acceleration={})",
                           a.present ? "True" : "False", a.max_velocity, a.max_acceleration);
      });

  readonly(py::class_<LinuxcncConfig>(
               m, "LinuxcncConfig",
               "A LinuxCNC 2.9 configuration read from its INI file (and the tool "
               "table it names), in LinuxCNC's units (mm, deg, per second). Made by "
               "parse_linuxcnc_ini / read_linuxcnc_ini."),
           "file", &LinuxcncConfig::file, "the INI, as given (for messages)", "servo_period_s",
           &LinuxcncConfig::servo_period_s, "[EMCMOT]SERVO_PERIOD, s", "max_linear_velocity",
           &LinuxcncConfig::max_linear_velocity, "[TRAJ]MAX_LINEAR_VELOCITY, mm/s",
           "arc_blend_enable", &LinuxcncConfig::arc_blend_enable, "[TRAJ]ARC_BLEND_ENABLE", "axis",
           &LinuxcncConfig::axis, "6 LinuxcncAxis: X Y Z A B C", "joint_home",
           &LinuxcncConfig::joint_home, "[JOINT_n]HOME of X Y Z B C, mm / deg", "joint_min",
           &LinuxcncConfig::joint_min, "[JOINT_n]MIN_LIMIT, mm / deg", "joint_max",
           &LinuxcncConfig::joint_max, "[JOINT_n]MAX_LIMIT, mm / deg", "kins",
           &LinuxcncConfig::kins, "LinuxcncKins of [KINS]KINEMATICS", "switchable",
           &LinuxcncConfig::switchable,
           "xyzbc-trt-kins (switchkins): M428 sets type 1, M429 type 0 (the startup "
           "kinematics `kins`)",
           "rot_point", &LinuxcncConfig::rot_point, "[KINS] X/Y/Z_ROT_POINT, mm", "x_offset",
           &LinuxcncConfig::x_offset, "[KINS]X_OFFSET, mm", "z_offset", &LinuxcncConfig::z_offset,
           "[KINS]Z_OFFSET, mm", "tool_length", &LinuxcncConfig::tool_length,
           "dict tool number -> Z length (mm) of the tool table")
      .def("__repr__", [](const LinuxcncConfig& c) {
        return fmt::format("LinuxcncConfig(file='{}', servo_period_s={}, kins={}, tools={})",
                           c.file, c.servo_period_s,
                           c.kins == LinuxcncKins::Identity ? "Identity" : "XyzbcTrt",
                           c.tool_length.size());
      });
  m.def(
      "parse_linuxcnc_ini",
      [](const std::string& text, const std::string& file_name, const std::string& dir) {
        return unwrap(parse_linuxcnc_ini(text, file_name, dir));
      },
      py::arg("text"), py::arg("file_name") = "<string>", py::arg("dir") = ".",
      "Read a LinuxCNC INI from text (file_name names it in messages; [EMCIO]TOOL_TABLE is looked "
      "up "
      "in dir). Raises rotsync.Error: Parse naming file and line, InvalidArgument naming "
      "[SECTION]KEY and its allowed range, Unsupported for what the model does not reproduce.");
  m.def(
      "read_linuxcnc_ini", [](const std::string& file) { return unwrap(read_linuxcnc_ini(file)); },
      py::arg("file"),
      "Read a LinuxCNC INI file and its tool table (as `rotsync simulate --ini FILE`); Io error "
      "naming the file if unreadable.");
  m.def(
      "linuxcnc_machine",
      [](const LinuxcncConfig& cfg, double tool_length_mm) {
        require_finite(tool_length_mm, "tool_length_mm");
        return linuxcnc_machine(cfg, tool_length_mm);
      },
      py::arg("cfg"), py::arg("tool_length_mm") = 0.0,
      "The rotsync Machine of an xyzbc-trt-kins configuration: B about +Y through r + d, C about "
      "+Z "
      "through r (r = rotation point, d = (x-offset, 0, z-offset)), travel and limits of the INI.");

  py::enum_<LinuxcncTerm>(m, "LinuxcncTerm", "LinuxCNC's termination condition of a move.")
      .value("Stop", LinuxcncTerm::Stop, "G61: exact stop")
      .value("Exact", LinuxcncTerm::Exact, "G61.1: exact path")
      .value("Blend", LinuxcncTerm::Blend, "G64 [P]: blend");
  readonly(py::class_<LinuxcncMove>(m, "LinuxcncMove",
                                    "One straight move as LinuxCNC's planner receives it."),
           "line", &LinuxcncMove::line, "1-based program line", "rapid", &LinuxcncMove::rapid,
           "end", &LinuxcncMove::end, "world X Y Z A B C, mm / deg (tool length offset in Z)",
           "feed", &LinuxcncMove::feed, "F / 60: mm/s, or deg/s for a rotary-only move", "term",
           &LinuxcncMove::term, "tolerance_mm", &LinuxcncMove::tolerance_mm, "G64 P (0 = none)",
           "tool_offset_mm", &LinuxcncMove::tool_offset_mm, "G43 tool length offset in force");
  readonly(py::class_<LinuxcncProgram>(
               m, "LinuxcncProgram",
               "A program read as LinuxCNC's interpreter hands it to the planner. Made "
               "by read_linuxcnc_program / read_linuxcnc_program_file."),
           "file", &LinuxcncProgram::file, "moves", &LinuxcncProgram::moves, "list of LinuxcncMove",
           "start", &LinuxcncProgram::start, "world position at home, mm / deg", "tcp",
           &LinuxcncProgram::tcp, "tool centre point kinematics (M429 / not M428)", "lines",
           &LinuxcncProgram::lines, "text lines", "warnings", &LinuxcncProgram::warnings,
           "list of Diagnostic")
      .def("__repr__", [](const LinuxcncProgram& p) {
        return fmt::format("LinuxcncProgram(file='{}', lines={}, moves={}, tcp={})", p.file,
                           p.lines, p.moves.size(), p.tcp ? "True" : "False");
      });
  m.def(
      "read_linuxcnc_program",
      [](const std::string& text, const LinuxcncConfig& cfg, const std::string& file_name,
         const std::optional<kinematics::Machine>& machine) {
        return unwrap(run::read_linuxcnc_program_at_home(text, file_name, cfg, machine));
      },
      py::arg("text"), py::arg("cfg"), py::arg("file_name") = "<string>",
      py::arg("machine") = py::none(),
      "Read a LinuxCNC program from text for a configuration, starting at the home position of its "
      "joints (machine, if given, gives the kinematics, as the CLI's --machine with --ini). Raises "
      "rotsync.Error naming file:line:col for what the model does not reproduce.");
  m.def(
      "read_linuxcnc_program_file",
      [](const std::string& file, const LinuxcncConfig& cfg,
         const std::optional<kinematics::Machine>& machine) {
        return unwrap(run::read_linuxcnc_program_file_at_home(file, cfg, machine));
      },
      py::arg("file"), py::arg("cfg"), py::arg("machine") = py::none(),
      "Read a LinuxCNC program file (as `rotsync simulate PROGRAM --control linuxcnc`); Io error "
      "naming the file if unreadable.");

  py::class_<PyLinuxcncResult> result(
      m, "LinuxcncResult",
      (std::string("Result of simulate_linuxcnc(): segments, cycles, motion_time_s, "
                   "peak_path_speed_mm_s, kinematics, warnings (the numbers of the CLI's "
                   "summary.json) and the series by attribute or key: ") +
       k_linuxcnc_series_doc)
          .c_str());
  result
      .def_property_readonly(
          "segments", [](const PyLinuxcncResult& r) { return r.result.run.segments; },
          "segments planned (zero-length moves dropped as LinuxCNC does)")
      .def_property_readonly(
          "cycles", [](const PyLinuxcncResult& r) { return r.result.run.cycles; },
          "servo cycles produced (cycle 0 at rest included)")
      .def_property_readonly(
          "motion_time_s", [](const PyLinuxcncResult& r) { return r.result.run.motion_time_s; },
          "first to last cycle in which a joint command changes, s")
      .def_property_readonly(
          "peak_path_speed_mm_s",
          [](const PyLinuxcncResult& r) { return r.result.peak_path_speed; },
          "largest planner speed, mm/s (deg/s for rotary-only moves)")
      .def_property_readonly(
          "kinematics", [](const PyLinuxcncResult& r) { return r.result.kinematics; },
          "which kinematics ran, in words")
      .def_property_readonly(
          "warnings", [](const PyLinuxcncResult& r) { return r.result.run.warnings; },
          "list of Diagnostic: what the model does not reproduce, by line")
      .def("__repr__", [](const PyLinuxcncResult& r) {
        return fmt::format(
            "LinuxcncResult(segments={}, cycles={}, motion_time_s={}, "
            "peak_path_speed_mm_s={})",
            r.result.run.segments, r.result.run.cycles, r.result.run.motion_time_s,
            r.result.peak_path_speed);
      });
  add_series_access(result, "LinuxcncResult");
  m.def(
      "simulate_linuxcnc",
      [](const LinuxcncProgram& program, const LinuxcncConfig& cfg,
         const std::optional<kinematics::Machine>& machine, std::int64_t settle_cycles,
         bool record) {
        if (settle_cycles < 0 ||
            settle_cycles > static_cast<std::int64_t>(run::k_max_linuxcnc_settle_cycles)) {
          throw_invalid(fmt::format("settle_cycles must be in [0, {}] (got {})",
                                    run::k_max_linuxcnc_settle_cycles, settle_cycles));
        }
        LinuxcncSeries s;
        const std::optional<kinematics::Machine> mc = machine;  // a copy: used without the GIL
        Result<run::LinuxcncProgramRun> r = [&] {
          py::gil_scoped_release nogil;
          SignalCheck check(256);
          return run::simulate_linuxcnc_program(
              program, cfg, mc,
              [&](const sim::LinuxcncSample& x) {
                if (record) s.add(x);
                check();
              },
              static_cast<std::size_t>(settle_cycles));
        }();
        PyLinuxcncResult out{unwrap(std::move(r)), py::dict()};
        if (record) out.series = std::move(s).to_dict();
        return out;
      },
      py::arg("program"), py::arg("cfg"), py::arg("machine") = py::none(),
      py::arg("settle_cycles") = 10, py::arg("record") = true,
      (std::string("Run LinuxCNC 2.9's motion model over a program (as `rotsync simulate PROGRAM "
                   "--control linuxcnc --ini FILE`): its trajectory planner in world coordinates, "
                   "inverse kinematics (machine, if given, else the INI's xyzbc-trt-kins or "
                   "identity), then the per-joint cubic stage, from cycle 0 at home to "
                   "settle_cycles at rest. Returns a LinuxcncResult; with record, the series: ") +
       k_linuxcnc_series_doc)
          .c_str());

  mirror(m, sub,
         {"LinuxcncKins", "LinuxcncAxis", "LinuxcncConfig", "parse_linuxcnc_ini",
          "read_linuxcnc_ini", "linuxcnc_machine", "LinuxcncTerm", "LinuxcncMove",
          "LinuxcncProgram", "read_linuxcnc_program", "read_linuxcnc_program_file",
          "LinuxcncResult", "simulate_linuxcnc"});
}

}  // namespace rotsync::python
