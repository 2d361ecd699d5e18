// sim/linuxcnc.hpp: LinuxCNC 2.9's motion of a program from its INI file (the CLI's
// `simulate --control linuxcnc --ini`), the per-cycle series as numpy arrays.
#include "rotsync/sim/linuxcnc.hpp"

#include "common.hpp"

namespace rotsync::python {

void init_linuxcnc(py::module_& m, py::module_& sub) {
  const auto fn = [](const std::string& program, const std::string& ini,
                     const std::optional<kinematics::Machine>& machine) {
    auto cfg = unwrap(nc::read_linuxcnc_ini(ini));
    auto first = unwrap(nc::read_linuxcnc_program_file(program, cfg, {}));
    auto home = unwrap(sim::linuxcnc_home_world(cfg, machine, first.tcp));
    auto prog = unwrap(nc::read_linuxcnc_program_file(program, cfg, home));
    std::vector<double> t, joint, coarse, world, vel, line;
    auto r = unwrap(sim::simulate_linuxcnc(prog, cfg, machine, [&](const sim::LinuxcncSample& s) {
      t.push_back(s.t_s);
      joint.insert(joint.end(), s.joint.begin(), s.joint.end());
      coarse.insert(coarse.end(), s.coarse.begin(), s.coarse.end());
      world.insert(world.end(), s.world.begin(), s.world.end());
      vel.push_back(s.vel);
      line.push_back(s.line);
    }));
    const auto n = static_cast<py::ssize_t>(t.size());
    py::dict d;
    d["t"] = to_numpy(std::move(t), {n});
    d["joint"] = to_numpy(std::move(joint), {n, 5});
    d["coarse"] = to_numpy(std::move(coarse), {n, 5});
    d["world"] = to_numpy(std::move(world), {n, 6});
    d["vel"] = to_numpy(std::move(vel), {n});
    d["line"] = to_numpy(std::move(line), {n});
    d["segments"] = r.segments;
    d["motion_time_s"] = r.motion_time_s;
    py::list warnings;
    for (const auto& w : r.warnings) warnings.append(w.to_string());
    d["warnings"] = warnings;
    return d;
  };
  const char* doc =
      "LinuxCNC 2.9's motion of an NC program, configured from its INI file (as `rotsync "
      "simulate PROGRAM --control linuxcnc --ini INI`; docs/linuxcnc.md). With `machine`, that "
      "machine gives the kinematics. Returns a dict: t (s), joint (N, 5) joint commands after "
      "the cubic stage and coarse (N, 5) before it (X Y Z mm, rotary deg, LinuxCNC's units), "
      "world (N, 6) planned X Y Z A B C, vel (mm/s), line, segments, motion_time_s, warnings.";
  m.def("simulate_linuxcnc", fn, py::arg("program"), py::arg("ini"),
        py::arg("machine") = py::none(), doc);
  sub.def("simulate_linuxcnc", fn, py::arg("program"), py::arg("ini"),
          py::arg("machine") = py::none(), doc);
}

}  // namespace rotsync::python
