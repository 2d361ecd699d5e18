// run.hpp's `rotsync simulate PROGRAM` as one call: rotsync.simulate_file runs run::simulate
// (the CLI's request, the CLI's report: axis loads, limit violations, worst blocks included),
// and rotsync.ControllerSpec / resolve_sim_config turn the controller model's text forms
// (the CLI's --accdec, --servo, ...) into a SimConfig with the CLI's checks.
#include <fmt/format.h>

#include "common.hpp"
#include "json_util.hpp"
#include "rotsync/report/simulate_report.hpp"
#include "rotsync/run/controller.hpp"
#include "rotsync/run/simulate.hpp"

namespace rotsync::python {

namespace {

Result<report::SimulateReport> simulate_file(
    const std::string& program, const kinematics::Machine& machine, const SimConfig& sim,
    const std::vector<smoothing::Scheme>& schemes, const std::optional<nc::ReadOptions>& read,
    const std::optional<std::string>& reversal_axis, bool program_tolerances,
    std::size_t worst_blocks, const std::optional<std::string>& out, const std::string& series,
    std::size_t series_every, unsigned jobs) {
  run::SimulateRequest q;
  q.program = program;
  q.read = read.value_or(nc::ReadOptions{});
  q.read.machine = machine;
  q.sim = sim;
  q.read.ik = sim.ik;  // the run's IK is the reader's (run::SimulateRequest)
  q.schemes = schemes;
  if (reversal_axis) {
    if (reversal_axis->size() != 1) {
      return fail_field(
          ErrorCode::InvalidArgument, "reversal_axis",
          fmt::format("reversal_axis must be 'A', 'B' or 'C' (got '{}')", *reversal_axis));
    }
    q.reversal_axis = (*reversal_axis)[0];
  }
  q.tolerance_given = q.rotary_tolerance_given = !program_tolerances;
  q.worst_blocks = worst_blocks;
  if (out) q.out = *out;
  q.out_name = "out";
  auto format = report::parse_series_format(series);
  if (!format) return Unexpected{format.error()};
  q.run.series = {*format, series_every};
  q.run.threads = jobs;
  py::gil_scoped_release nogil;
  return run::simulate(q);
}

constexpr const char* k_controller_spec_doc =
    "The controller model as the CLI's options write it (--fir, --cycle, --accdec, "
    "--axis-accdec, --servo, --axis-servo, --max-cycles, --tolerance, --rotary-tolerance); "
    "resolve_sim_config turns it into a SimConfig.";

void init_controller(py::module_& m) {
  readwrite(
      py::class_<run::ControllerSpec>(m, "ControllerSpec", k_controller_spec_doc)
          .def(py::init([](std::vector<double> fir_s, double cycle_s, std::string accdec,
                           std::vector<std::string> axis_accdec, std::string servo,
                           std::vector<std::string> axis_servo, double max_cycles,
                           double tolerance_mm, double rotary_tolerance_deg) {
                 return run::ControllerSpec{std::move(fir_s),    cycle_s,
                                            std::move(accdec),   std::move(axis_accdec),
                                            std::move(servo),    std::move(axis_servo),
                                            max_cycles,          tolerance_mm,
                                            rotary_tolerance_deg};
               }),
               py::arg_v("fir_s", run::ControllerSpec{}.fir_s, "[0.1, 0.064]"),
               py::arg("cycle_s") = 0.001, py::arg("accdec") = "",
               py::arg("axis_accdec") = std::vector<std::string>{}, py::arg("servo") = "",
               py::arg("axis_servo") = std::vector<std::string>{}, py::arg("max_cycles") = 1e8,
               py::arg("tolerance_mm") = 0.01, py::arg("rotary_tolerance_deg") = 0.1),
      "fir_s", &run::ControllerSpec::fir_s, "cycle_s", &run::ControllerSpec::cycle_s, "accdec",
      &run::ControllerSpec::accdec, "axis_accdec", &run::ControllerSpec::axis_accdec, "servo",
      &run::ControllerSpec::servo, "axis_servo", &run::ControllerSpec::axis_servo, "max_cycles",
      &run::ControllerSpec::max_cycles, "tolerance_mm", &run::ControllerSpec::tolerance_mm,
      "rotary_tolerance_deg", &run::ControllerSpec::rotary_tolerance_deg)
      .def(
          "describe", [](const run::ControllerSpec& s) { return run::describe(s); },
          "One line, as the reports write it (e.g. 'fir:0.1,0.064; C=exp:0.03').");
  m.def(
      "resolve_sim_config",
      [](const run::ControllerSpec& spec, const kinematics::Machine& machine) {
        return unwrap(run::resolve_sim_config(spec, machine));
      },
      py::arg("spec"), py::arg("machine"),
      "The SimConfig the spec describes for the machine (axis letters from its axis names), "
      "validated. Raises rotsync.Error whose field names the setting ('accdec', 'fir_s', "
      "'servo', 'axis_accdec[i]', 'tolerance_mm', ...).");
}

}  // namespace

void init_simulate_file(py::module_& m) {
  init_controller(m);
  readonly(py::class_<report::SimulateRun>(m, "SimulateRun", "One scheme's run of a program."),
           "scheme", &report::SimulateRun::scheme, "stats", &report::SimulateRun::stats,
           "SimStats: max_abs_error_* over feed moves only", "reversal",
           &report::SimulateRun::reversal, "ReversalSummary of a reversal-test program, else None",
           "singularity", &report::SimulateRun::singularity,
           "SingularitySummary of a near-singularity program, else None", "series_file",
           &report::SimulateRun::series_file, "its time series file in `out` ('' if none)", "loads",
           &report::SimulateRun::loads,
           "AxisLoads of the commands (limit violations: loads.exceedances)")
      .def_property_readonly(
          "worst_block_count", [](const report::SimulateRun& r) { return r.worst_blocks.size(); },
          "blocks listed by contour error (their records: to_dict()'s 'worst_blocks')");
  readonly(py::class_<report::SimulateReport>(
               m, "SimulateReport",
               "What `rotsync simulate PROGRAM` reports (its summary.json "
               "and table)."),
           "program", &report::SimulateReport::program, "dialect", &report::SimulateReport::dialect,
           "lines", &report::SimulateReport::lines, "motion_blocks",
           &report::SimulateReport::motion_blocks, "path_points",
           &report::SimulateReport::path_points, "path_length_mm",
           &report::SimulateReport::path_length_mm, "warnings", &report::SimulateReport::warnings,
           "machine", &report::SimulateReport::machine, "runs", &report::SimulateReport::runs,
           "SimulateRun per scheme")
      .def(
          "to_dict",
          [](const report::SimulateReport& r) {
            return json_text_to_py(report::simulate_summary_json(r));
          },
          "summary.json of `rotsync simulate` (a list, one record per run).")
      .def("table", &report::simulate_table, "The table `rotsync simulate` prints.");
  m.def(
      "simulate_file",
      [](const std::string& program, const kinematics::Machine& machine, const SimConfig& sim,
         const std::vector<smoothing::Scheme>& schemes, const std::optional<nc::ReadOptions>& read,
         const std::optional<std::string>& reversal_axis, bool program_tolerances,
         std::size_t worst_blocks, const std::optional<std::string>& out, const std::string& series,
         std::size_t series_every, unsigned jobs) {
        return unwrap(simulate_file(program, machine, sim, schemes, read, reversal_axis,
                                    program_tolerances, worst_blocks, out, series, series_every,
                                    jobs));
      },
      py::arg("program"), py::arg("machine"), py::arg_v("sim", SimConfig{}, "SimConfig()"),
      py::arg_v("schemes", std::vector{smoothing::Scheme::Mcs, smoothing::Scheme::Wcs},
                "[Scheme.Mcs, Scheme.Wcs]"),
      py::arg("read") = py::none(), py::arg("reversal_axis") = py::none(),
      py::arg("program_tolerances") = true, py::arg("worst_blocks") = 5,
      py::arg("out") = py::none(), py::arg("series") = "csv", py::arg("series_every") = 1,
      py::arg("jobs") = 0,
      "`rotsync simulate PROGRAM` (run::simulate): read the file (`read`, its machine and IK "
      "replaced by `machine` and sim.ik), find the test it is, run every scheme (sim with its "
      "scheme replaced; program_tolerances: the program's own blend tolerances where it sets "
      "them, as the CLI without --tolerance), and, with `out`, write summary.json and the "
      "time series (`series`: csv, npz or none). Returns a SimulateReport. Raises "
      "rotsync.Error (the reader's file:line:column, or the field of a bad setting).");
}

}  // namespace rotsync::python
