// The Python module `rotsync`: every binding file registers its C++ module's names at the
// top level (rotsync.Machine) and in a submodule named after the C++ namespace
// (rotsync.kinematics.Machine).
#include "common.hpp"
#include "rotsync/version.hpp"

namespace rotsync::python {
void init_sweep(py::module_& m);     // sweep.cpp
void init_tradeoff(py::module_& m);  // tradeoff.cpp
}  // namespace rotsync::python

PYBIND11_MODULE(rotsync, m) {
  namespace rp = rotsync::python;
  m.doc() =
      "rotsync: virtual test bench for the dynamic synchronisation error of rotary and linear "
      "axes on five-axis machines (reversal and near-singularity tests, MCS/WCS smoothing, "
      "acc/dec families, servo, NC programs, machine files, identification, logs, surface "
      "scans). Units: mm, "
      "s, rad; feeds of tests in mm/min as in the CLI. Errors raise rotsync.Error.";
  m.attr("__version__") = std::string(rotsync::k_version);
  auto kin = m.def_submodule("kinematics", "Machines, forward and inverse kinematics");
  auto smo = m.def_submodule("smoothing", "Acc/dec filters and schemes");
  auto tp = m.def_submodule("testpiece", "Test paths");
  auto an = m.def_submodule("analysis", "Reversal summaries and the closed form");
  auto rep = m.def_submodule("report", "summary.json records");
  auto srv = m.def_submodule("servo", "Servo loops per axis");
  auto nc = m.def_submodule("nc", "NC programs: reader, writer, dialects, simulation");
  // `import rotsync.kinematics` and `from rotsync.nc import ...` work, as the stubs say.
  auto modules = pybind11::module_::import("sys").attr("modules");
  for (const auto& [name, sub] : {std::pair{"kinematics", kin},
                                  {"smoothing", smo},
                                  {"testpiece", tp},
                                  {"analysis", an},
                                  {"report", rep},
                                  {"servo", srv},
                                  {"nc", nc}}) {
    modules[pybind11::str(std::string("rotsync.") + name)] = sub;
  }
  rp::init_errors(m);
  rp::init_types(m);
  rp::init_path(m);
  rp::init_kinematics(m, kin);
  rp::init_smoothing(m, smo);
  rp::init_testpiece(m, tp);
  rp::init_servo(m, srv);
  rp::init_simulation(m);
  rp::init_analysis(m, an);
  rp::init_report(m, rep);
  rp::init_axis_loads(m, an);
  rp::init_singularity(m, tp, an, rep);
  rp::init_identify(m, an);
  rp::init_measured(m, an);
  rp::init_nc(m, nc);
  rp::init_linuxcnc(m, nc);
  rp::init_compensate(m);
  rp::init_simulate_file(m);
  rp::init_sweep(m);
  rp::init_tradeoff(m);
  rp::seal_classes(m);
}
