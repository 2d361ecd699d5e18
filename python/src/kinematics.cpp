// kinematics/machine.hpp and kinematics/catalog.hpp: machines, FK, IK, rotary solutions.
#include <fmt/format.h>

#include <tuple>
#include <type_traits>

#include "common.hpp"
#include "rotsync/analysis/poles.hpp"
#include "rotsync/io/read_file.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/kinematics/machine_file.hpp"
#include "rotsync/kinematics/path_ik.hpp"
#include "rotsync/run/machine.hpp"

namespace rotsync::python {

using namespace rotsync::kinematics;

namespace {

char axis_char(const std::string& s, const char* what) {
  if (s.size() != 1) throw_invalid(std::string(what) + ": expected one letter (got '" + s + "')");
  return s[0];
}

/// Two elements of a std::array member, as live references into the parent object.
template <class T, std::size_t N>
py::list refs(std::array<T, N>& a, py::handle parent) {
  py::list out;
  for (auto& x : a) out.append(py::cast(&x, py::return_value_policy::reference_internal, parent));
  return out;
}

/// True for a 2-D array-like (rows of axes), false for one set of axes.
bool is_rows(const py::handle& obj) {
  auto a = py::array::ensure(obj);
  return a && a.ndim() == 2;
}

Axes5 row_axes(const py::array_t<double, py::array::c_style | py::array::forcecast>& a,
               py::ssize_t i) {
  Axes5 x;
  for (py::ssize_t j = 0; j < 5; ++j) x[static_cast<std::size_t>(j)] = a.at(i, j);
  for (double v : x.v) {
    if (!std::isfinite(v))
      throw_invalid("axes: every axis value must be finite (row " + std::to_string(i) + ")");
  }
  return x;
}

/// The pickled members of an axis after its name, in order.
constexpr auto k_linear_state =
    std::make_tuple(&LinearAxis::min_mm, &LinearAxis::max_mm, &LinearAxis::max_velocity_mm_s,
                    &LinearAxis::max_accel_mm_s2, &LinearAxis::max_jerk_mm_s3);
constexpr auto k_rotary_state =
    std::make_tuple(&RotaryAxis::mount, &RotaryAxis::direction, &RotaryAxis::centre,
                    &RotaryAxis::min_rad, &RotaryAxis::max_rad, &RotaryAxis::max_velocity_rad_s,
                    &RotaryAxis::max_accel_rad_s2, &RotaryAxis::max_jerk_rad_s3);

/// An axis's pickled state: its name as a str, then `members` (k_linear_state, k_rotary_state).
template <class Axis, class Members>
py::tuple axis_state(const Axis& a, const Members& members) {
  return std::apply([&](auto... m) { return py::make_tuple(std::string(1, a.name), a.*m...); },
                    members);
}

/// An axis from its pickled state (axis_state).
template <class Axis, class Members>
Axis axis_from_state(const py::handle& state, const Members& members) {
  auto t = state.cast<py::tuple>();
  Axis a;
  a.name = axis_char(t[0].cast<std::string>(), "name");
  std::apply(
      [&](auto... m) {
        std::size_t i = 1;
        ((a.*m = t[i++].template cast<std::remove_reference_t<decltype(a.*m)>>()), ...);
      },
      members);
  return a;
}

}  // namespace

void init_kinematics(py::module_& m, py::module_& sub) {
  py::enum_<Mount>(m, "Mount", "Where a rotary axis is mounted.")
      .value("Table", Mount::Table)
      .value("Head", Mount::Head);

  readwrite(
      py::class_<RotaryAxis>(
          m, "RotaryAxis",
          "One rotary axis: a positive angle moves what it carries by the "
          "right-hand rotation about `direction` through `centre` (MCS at home).")
          .def(py::init<>())
          .def_property(
              "name", [](const RotaryAxis& a) { return std::string(1, a.name); },
              [](RotaryAxis& a, const std::string& s) { a.name = axis_char(s, "RotaryAxis.name"); },
              "'A', 'B' or 'C'"),
      "mount", &RotaryAxis::mount, "direction", &RotaryAxis::direction, "unit vector, MCS at home",
      "centre", &RotaryAxis::centre, "point on the axis, mm", "min_rad", &RotaryAxis::min_rad,
      "travel, rad", "max_rad", &RotaryAxis::max_rad, "travel, rad", "max_velocity_rad_s",
      &RotaryAxis::max_velocity_rad_s, "0 = not limited", "max_accel_rad_s2",
      &RotaryAxis::max_accel_rad_s2, "max_jerk_rad_s3", &RotaryAxis::max_jerk_rad_s3);

  readwrite(py::class_<LinearAxis>(m, "LinearAxis", "Limits of one linear axis.")
                .def(py::init<>())
                .def_property(
                    "name", [](const LinearAxis& a) { return std::string(1, a.name); },
                    [](LinearAxis& a, const std::string& s) {
                      a.name = axis_char(s, "LinearAxis.name");
                    }),
            "min_mm", &LinearAxis::min_mm, "max_mm", &LinearAxis::max_mm, "max_velocity_mm_s",
            &LinearAxis::max_velocity_mm_s, "0 = not limited", "max_accel_mm_s2",
            &LinearAxis::max_accel_mm_s2, "max_jerk_mm_s3", &LinearAxis::max_jerk_mm_s3);

  readwrite(
      py::class_<Machine>(m, "Machine",
                          "A five-axis machine: three linear axes X Y Z and two rotary axes R1 R2 "
                          "(chain order), tool length. `linear` and `rotary` are live lists: "
                          "m.rotary[0].max_rad = 1.0 changes the machine.")
          .def(py::init<>()),
      "name", &Machine::name, "description", &Machine::description)
      .def_property(
          "linear", [](py::object self) { return refs(self.cast<Machine&>().linear, self); },
          [](Machine& mc, const std::array<LinearAxis, 3>& v) { mc.linear = v; },
          "[X, Y, Z] LinearAxis")
      .def_property(
          "rotary", [](py::object self) { return refs(self.cast<Machine&>().rotary, self); },
          [](Machine& mc, const std::array<RotaryAxis, 2>& v) { mc.rotary = v; },
          "[R1, R2] RotaryAxis in chain order")
      .def_readwrite("tool_length_mm", &Machine::tool_length_mm,
                     "L: gauge point to tool tip along the tool vector, mm")
      .def(
          "rotary_index",
          [](const Machine& mc, const std::string& a) {
            return mc.rotary_index(axis_char(a, "axis"));
          },
          py::arg("axis"), "index (0 = R1, 1 = R2) of the rotary axis named axis, or -1")
      .def("axis_names", &Machine::axis_names, "axis names in Axes5 order, e.g. X Y Z B C")
      .def(py::pickle(
          [](const Machine& mc) {
            py::list lin, rot;
            for (const LinearAxis& a : mc.linear) lin.append(axis_state(a, k_linear_state));
            for (const RotaryAxis& a : mc.rotary) rot.append(axis_state(a, k_rotary_state));
            return py::make_tuple(mc.name, mc.description, lin, rot, mc.tool_length_mm);
          },
          [](const py::tuple& t) {
            Machine mc;
            mc.name = t[0].cast<std::string>();
            mc.description = t[1].cast<std::string>();
            auto lin = t[2].cast<py::list>();
            auto rot = t[3].cast<py::list>();
            for (std::size_t i = 0; i < 3; ++i) {
              mc.linear[i] = axis_from_state<LinearAxis>(lin[i], k_linear_state);
            }
            for (std::size_t i = 0; i < 2; ++i) {
              mc.rotary[i] = axis_from_state<RotaryAxis>(rot[i], k_rotary_state);
            }
            mc.tool_length_mm = t[4].cast<double>();
            return mc;
          }))
      .def("__repr__", [](const Machine& mc) { return "Machine('" + mc.name + "')"; });

  py::enum_<KinematicType>(m, "KinematicType",
                           "Kinematic type, from the mounts of the two rotary axes.")
      .value("TableTable", KinematicType::TableTable)
      .value("HeadHead", KinematicType::HeadHead)
      .value("HeadTable", KinematicType::HeadTable);
  m.def("kinematic_type", &kinematic_type, py::arg("machine"), "Kinematic type of a machine.");
  m.def("to_string", &enum_name<KinematicType>, py::arg("type"),
        "'table-table', 'head-head' or 'head-table' (the `type` key of machine files)");
  m.def("tilt_axis", &tilt_axis, py::arg("machine"),
        "Index (0 = R1, 1 = R2) of the tilting axis (the other one is the primary axis).");

  // kinematics/machine_file.hpp
  m.def(
      "parse_machine_toml",
      [](const std::string& text, const std::string& source) {
        return unwrap(parse_machine_toml(text, source));
      },
      py::arg("text"), py::arg("source") = "<string>",
      "Parse and validate a machine description (TOML, docs/machines.md). Raises rotsync.Error "
      "located at source:line:column of the offending key, the key named in the message.");
  m.def("machine_to_toml", &machine_to_toml, py::arg("machine"),
        "A machine as a commented TOML description that parse_machine_toml reads back.");
  m.def(
      "read_machine_file",
      [](const std::string& file) { return unwrap(run::read_machine_file(file)); }, py::arg("file"),
      "Read a machine file (run::read_machine_file, the reader of the CLI's --machine FILE too: "
      "parse_machine_toml with the file name in error locations).");

  m.def("paper_machine", &paper_machine,
        "The paper's machine (Fig. 2): B-C table-table, B about -Y carrying C about -Z, both "
        "through the WCS origin; tool length 0 mm.");
  m.def("builtin_machines", &builtin_machines, "Every built-in machine; the first is the default.");
  m.def(
      "builtin_machine", [](const std::string& n) { return unwrap(builtin_machine(n)); },
      py::arg("name"), "A built-in machine by name; rotsync.Error lists the known names.");
  m.def(
      "validate", [](const Machine& mc) { unwrap(validate(mc)); }, py::arg("machine"),
      "Check a machine (unit, non-parallel rotary directions, finite values, min < max); "
      "raises rotsync.Error.");

  m.def(
      "forward",
      [](const Machine& mc, const py::handle& axes) -> py::object {
        if (!is_rows(axes)) return py::cast(forward(mc, to_axes(axes)));
        auto a = as_matrix(axes, 5, "axes");
        const py::ssize_t n = a.shape(0);
        std::vector<double> tip, ori;
        tip.reserve(3 * static_cast<std::size_t>(n));
        ori.reserve(3 * static_cast<std::size_t>(n));
        for (py::ssize_t i = 0; i < n; ++i) {
          const Pose p = forward(mc, row_axes(a, i));
          tip.insert(tip.end(), {p.tip.x(), p.tip.y(), p.tip.z()});
          ori.insert(ori.end(), {p.orientation.x(), p.orientation.y(), p.orientation.z()});
        }
        py::dict out;
        out["tip"] = to_numpy(std::move(tip), {n, 3});
        out["orientation"] = to_numpy(std::move(ori), {n, 3});
        return out;
      },
      py::arg("machine"), py::arg("axes"),
      "Forward kinematics: Pose (tool tip and orientation, WCS) of axes [X, Y, Z, R1, R2] "
      "(mm, rad). For an (N, 5) array: a dict with tip (N, 3) and orientation (N, 3).");
  m.def(
      "forward_tip",
      [](const Machine& mc, const py::handle& axes) -> py::object {
        if (!is_rows(axes)) return py::cast(Vec3(forward_tip(mc, to_axes(axes))));
        auto a = as_matrix(axes, 5, "axes");
        const py::ssize_t n = a.shape(0);
        std::vector<double> tip;
        tip.reserve(3 * static_cast<std::size_t>(n));
        for (py::ssize_t i = 0; i < n; ++i) {
          const Vec3 t = forward_tip(mc, row_axes(a, i));
          tip.insert(tip.end(), {t.x(), t.y(), t.z()});
        }
        return to_numpy(std::move(tip), {n, 3});
      },
      py::arg("machine"), py::arg("axes"),
      "Tool-tip position (WCS) of axes [X, Y, Z, R1, R2]; (N, 5) in, (N, 3) out.");
  m.def("linear_for", py::overload_cast<const Machine&, const Vec3&, double, double>(&linear_for),
        py::arg("machine"), py::arg("tip"), py::arg("r1"), py::arg("r2"),
        "Linear axes (mm) that put the tool tip at `tip` (WCS) with rotary angles r1, r2 (rad).");

  readonly(
      py::class_<RotarySolutions>(m, "RotarySolutions",
                                  "0, 1 or 2 rotary solutions [R1, R2] (rad, in (-pi, pi]) for an "
                                  "orientation; pole/free_axis at a pole.")
          .def_property_readonly(
              "sol",
              [](const RotarySolutions& r) {
                std::vector<std::array<double, 2>> out(r.sol.begin(), r.sol.begin() + r.count);
                return out;
              },
              "the `count` solutions, list of [R1, R2]"),
      "count", &RotarySolutions::count, "pole", &RotarySolutions::pole, "free_axis",
      &RotarySolutions::free_axis, "undetermined axis at a pole (0 = R1, 1 = R2), else -1");
  m.def("rotary_solutions", &rotary_solutions, py::arg("machine"), py::arg("orientation"),
        py::arg("previous") = std::array<double, 2>{0.0, 0.0}, py::arg("pole_tol_rad") = 1e-9,
        "Rotary solutions (Paden-Kahan, all branches) for a tool orientation (WCS unit vector).");

  py::enum_<Branch>(m, "Branch", "Which IK branch to follow (CLI --branch).")
      .value("Continuity", Branch::Continuity, "least |dR1| + |dR2| from the previous position")
      .value("SymPlus", Branch::SymPlus, "Heidenhain SYM+: tilting axis >= 0, then continuity")
      .value("SymMinus", Branch::SymMinus, "Heidenhain SYM-: tilting axis <= 0, then continuity")
      .value("Shortest", Branch::Shortest, "Fanuc-style shortest rotation, then continuity");
  def_names<Branch>(
      m, "branch", "'continuity', 'sym+', 'sym-' or 'shortest'", "parse_branch",
      [](const std::string& t) { return unwrap(parse_branch(t)); },
      "Branch from its name; rotsync.Error lists the names.");
  readwrite(py::class_<IkOptions>(m, "IkOptions", "Inverse-kinematics options.")
                .def(py::init([](double tol, Branch b, bool travel) {
                       return IkOptions{tol, b, travel};
                     }),
                     py::arg("pole_tol_rad") = 1e-9, py::arg("branch") = Branch::Continuity,
                     py::arg("check_travel") = true),
            "pole_tol_rad", &IkOptions::pole_tol_rad,
            "orientation within this angle of the pole counts as the pole, rad", "branch",
            &IkOptions::branch, "branch preference", "check_travel", &IkOptions::check_travel,
            "reject branches outside the machine's travel (LimitExceeded when none is left)")
      .def(pickle_members(&IkOptions::pole_tol_rad, &IkOptions::branch, &IkOptions::check_travel));
  readonly(
      py::class_<IkBranch>(m, "IkBranch", "One IK branch: axes, whether within every travel limit.")
          .def_property_readonly("axes", [](const IkBranch& b) { return from_axes(b.axes); }),
      "within_travel", &IkBranch::within_travel, "violation", &IkBranch::violation,
      "the first travel limit it violates ('' if none)");
  readonly(py::class_<IkBranches>(m, "IkBranches",
                                  "Every IK branch of a pose (0, 1 or 2) and the pole flags.")
               .def_property_readonly(
                   "branch",
                   [](const IkBranches& b) {
                     return std::vector<IkBranch>(b.branch.begin(), b.branch.begin() + b.count);
                   },
                   "the `count` branches"),
           "count", &IkBranches::count, "pole", &IkBranches::pole, "free_axis",
           &IkBranches::free_axis);
  m.def(
      "inverse_branches",
      [](const Machine& mc, const Pose& pose, const py::handle& previous, const IkOptions& opt) {
        return inverse_branches(mc, pose, to_axes(previous, "previous"), opt);
      },
      py::arg("machine"), py::arg("pose"),
      py::arg_v("previous", std::array<double, 5>{}, "[0, 0, 0, 0, 0]"),
      py::arg_v("opt", IkOptions{}, "IkOptions()"),
      "Every IK branch of pose, unwound next to previous; travel is marked, not filtered.");
  m.def(
      "travel_violation",
      [](const Machine& mc, const py::handle& axes) { return travel_violation(mc, to_axes(axes)); },
      py::arg("machine"), py::arg("axes"),
      "First travel limit violated by axes ('' if within every limit).");
  readonly(py::class_<PoleState>(m, "PoleState",
                                 "Whether an orientation is at the pole, and the free axis."),
           "pole", &PoleState::pole, "free_axis", &PoleState::free_axis);
  m.def("pole_state", &pole_state, py::arg("machine"), py::arg("orientation"), py::arg("tol_rad"),
        "Whether a tool orientation (WCS) is within tol_rad of the pole, and which axis is free.");
  readonly(py::class_<analysis::PoleEvent>(m, "PoleEvent",
                                           "One passage through the pole (times s, angles rad)."),
           "axis", &analysis::PoleEvent::axis, "free axis (0 = R1, 1 = R2)", "enter_t_s",
           &analysis::PoleEvent::enter_t_s, "leave_t_s", &analysis::PoleEvent::leave_t_s,
           "held_rad", &analysis::PoleEvent::held_rad, "swing_rad", &analysis::PoleEvent::swing_rad,
           "signed jump on leaving (0 if it never left)", "left", &analysis::PoleEvent::left);
  py::class_<analysis::PoleMonitor>(m, "PoleMonitor",
                                    "Streaming detector of pole passages from reference axes.")
      .def(py::init<const Machine&, double>(), py::arg("machine"), py::arg("tol_rad") = 1e-9,
           py::keep_alive<1, 2>())
      .def(
          "add",
          [](analysis::PoleMonitor& pm, double t, const py::handle& ref) {
            pm.add(t, to_axes(ref, "ref"));
          },
          py::arg("t_s"), py::arg("ref"))
      .def("events", &analysis::PoleMonitor::events);
  m.def(
      "inverse",
      [](const Machine& mc, const Pose& pose, const py::handle& previous, const IkOptions& opt) {
        return from_axes(unwrap(inverse(mc, pose, to_axes(previous, "previous"), opt)));
      },
      py::arg("machine"), py::arg("pose"),
      py::arg_v("previous", std::array<double, 5>{}, "[0, 0, 0, 0, 0]"),
      py::arg_v("opt", IkOptions{}, "IkOptions()"),
      "Inverse kinematics by continuity with `previous` (least rotary motion, unwound); "
      "returns axes [X, Y, Z, R1, R2]. Raises rotsync.Error (NoSolution) if unreachable.");
  m.def(
      "inverse",
      [](const Machine& mc, const py::handle& tips, const py::handle& orientations,
         const py::handle& previous, const IkOptions& opt) {
        auto t = as_matrix(tips, 3, "tips");
        auto o = as_matrix(orientations, 3, "orientations");
        const py::ssize_t n = t.shape(0);
        if (o.shape(0) != n) {
          throw_invalid("orientations: expected " + std::to_string(n) +
                        " rows (one per tip), got " + std::to_string(o.shape(0)));
        }
        Axes5 prev = to_axes(previous, "previous");
        std::vector<double> out;
        out.reserve(5 * static_cast<std::size_t>(n));
        for (py::ssize_t i = 0; i < n; ++i) {
          const Pose p{Vec3(t.at(i, 0), t.at(i, 1), t.at(i, 2)),
                       Vec3(o.at(i, 0), o.at(i, 1), o.at(i, 2))};
          auto r = inverse(mc, p, prev, opt);
          if (!r) {
            Error e = std::move(r).error();
            e.message = "pose " + std::to_string(i) + ": " + e.message;
            throw Exception(std::move(e));
          }
          prev = *r;
          out.insert(out.end(), prev.v.begin(), prev.v.end());
        }
        return to_numpy(std::move(out), {n, 5});
      },
      py::arg("machine"), py::arg("tips"), py::arg("orientations"),
      py::arg_v("previous", std::array<double, 5>{}, "[0, 0, 0, 0, 0]"),
      py::arg_v("opt", IkOptions{}, "IkOptions()"),
      "Vectorised inverse kinematics of poses tips (N, 3), orientations (N, 3), each by "
      "continuity with the one before (the first with `previous`); returns (N, 5) axes.");
  m.def("unwind", &unwind, py::arg("a"), py::arg("reference"),
        "Nearest equivalent of angle a to reference (a + 2 pi k).");
  m.def(
      "with_rotary_angles",
      [](const Path& path, const Machine& mc, const IkOptions& opt) {
        return unwrap(with_rotary_angles(path, mc, opt));
      },
      py::arg("path"), py::arg("machine"), py::arg_v("ik", IkOptions{}, "IkOptions()"),
      "The path with rotary angles on every point by IK following continuity from all axes "
      "at 0 (as simulate seeds it; the primary axis held at the pole): what "
      "`rotsync generate singularity --form angles` writes. Raises rotsync.Error naming the "
      "point.");

  mirror(m, sub,
         {"Mount",
          "RotaryAxis",
          "LinearAxis",
          "Machine",
          "paper_machine",
          "builtin_machines",
          "builtin_machine",
          "validate",
          "forward",
          "forward_tip",
          "linear_for",
          "RotarySolutions",
          "rotary_solutions",
          "IkOptions",
          "inverse",
          "unwind",
          "Branch",
          "parse_branch",
          "IkBranch",
          "IkBranches",
          "inverse_branches",
          "travel_violation",
          "PoleState",
          "pole_state",
          "PoleEvent",
          "PoleMonitor",
          "KinematicType",
          "kinematic_type",
          "tilt_axis",
          "parse_machine_toml",
          "machine_to_toml",
          "read_machine_file",
          "with_rotary_angles"});
}

}  // namespace rotsync::python
