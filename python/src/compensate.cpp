// run/compensate.hpp: a program rewritten so that the control's per-axis smoothing leaves no
// synchronisation error (as `rotsync compensate`).
#include "rotsync/run/compensate.hpp"

#include <fmt/format.h>

#include "common.hpp"
#include "long_call.hpp"

namespace rotsync::python {

using namespace rotsync::run;

namespace {

py::array_t<double> array_of(const std::vector<double>& v) {
  std::vector<double> c = v;
  const auto n = static_cast<py::ssize_t>(c.size());
  return to_numpy(std::move(c), {n});
}

CompensateTarget target_of(const std::string& t) {
  if (t == "wcs") return CompensateTarget::Wcs;
  if (t == "planned") return CompensateTarget::Planned;
  throw py::value_error(fmt::format("target must be 'wcs' or 'planned' (got '{}')", t));
}

}  // namespace

void init_compensate(py::module_& m) {
  readonly(
      readonly(
          py::class_<CompensateReport>(
              m, "CompensateReport",
              "What compensate() wrote and measured: contour errors of the tool tip to the "
              "ORIGINAL "
              "path (mm), nominal and worst over the perturbed models, axis loads, motion times, "
              "blocks, the largest change, and the figure's curves (the paper's Fig. 14b with the "
              "compensated curve) as numpy arrays."),
          "text", &CompensateReport::text, "the compensated program", "dialect",
          &CompensateReport::dialect)
          .def_property_readonly(
              "target", [](const CompensateReport& r) { return std::string(to_string(r.target)); },
              "'wcs' or 'planned'"),
      "error_before_mm", &CompensateReport::error_before_mm, "the original, nominal model",
      "error_after_mm", &CompensateReport::error_after_mm, "the compensated program, nominal model",
      "worst_before_mm", &CompensateReport::worst_before_mm,
      "over the perturbed models (with model_uncertainty > 0), else None", "worst_after_mm",
      &CompensateReport::worst_after_mm, "models", &CompensateReport::models,
      "models evaluated (nominal + perturbed)", "error_after_t_s",
      &CompensateReport::error_after_t_s, "error_after_s_mm", &CompensateReport::error_after_s_mm,
      "target_error_mm", &CompensateReport::target_error_mm, "loads_before",
      &CompensateReport::loads_before, "loads_target", &CompensateReport::loads_target,
      "loads_after", &CompensateReport::loads_after, "cut_load_ratio",
      &CompensateReport::cut_load_ratio,
      "largest peak / limit of any axis's velocity, acceleration, jerk over the cuts",
      "motion_time_before_s", &CompensateReport::motion_time_before_s, "motion_time_after_s",
      &CompensateReport::motion_time_after_s, "filter_length_s", &CompensateReport::filter_length_s,
      "sections", &CompensateReport::sections, "blocks_before", &CompensateReport::blocks_before,
      "blocks_after", &CompensateReport::blocks_after, "block_s", &CompensateReport::block_s,
      "block_rate_hz", &CompensateReport::block_rate_hz, "blend_mm", &CompensateReport::blend_mm,
      "rotary_change_rad", &CompensateReport::rotary_change_rad, "target_stretch",
      &CompensateReport::target_stretch, "max_change_mm", &CompensateReport::max_change_mm,
      "max_change_line", &CompensateReport::max_change_line, "max_rotary_change_rad",
      &CompensateReport::max_rotary_change_rad)
      .def_property_readonly(
          "iterations",
          [](const CompensateReport& r) {
            py::list out;
            for (const CompensateIteration& it : r.iterations) {
              out.append(py::dict(py::arg("error_mm") = it.error_mm,
                                  py::arg("joint_residual") = it.joint_residual));
            }
            return out;
          },
          "per full-model run: {'error_mm', 'joint_residual'}")
      .def_property_readonly(
          "curves",
          [](const CompensateReport& r) {
            const CompensateCurve& c = r.curve;
            return py::dict(py::arg("s_before_mm") = array_of(c.s_before_mm),
                            py::arg("before_mm") = array_of(c.before_mm),
                            py::arg("s_after_mm") = array_of(c.s_after_mm),
                            py::arg("after_mm") = array_of(c.after_mm),
                            py::arg("s_worst_mm") = array_of(c.s_worst_mm),
                            py::arg("worst_mm") = array_of(c.worst_mm));
          },
          "the figure's data: contour error (mm) against path length (mm) of the original, the "
          "compensated program and its worst perturbed model")
      .def("__repr__", [](const CompensateReport& r) {
        return fmt::format(
            "CompensateReport(error_before_mm={:.6g}, error_after_mm={:.6g}, blocks_after={})",
            r.error_before_mm, r.error_after_mm, r.blocks_after);
      });
  m.def(
      "compensate",
      [](const nc::Program& program, const kinematics::Machine& machine, const SimConfig& sim,
         const std::string& target, double block_ms, std::optional<double> block_mm,
         double rotary_tolerance_deg, int decimals, double model_uncertainty, bool robust,
         int iterations, double regularisation, const std::optional<nc::ReadOptions>& read,
         const std::string& program_name) {
        CompensateRequest req;
        req.program = program;
        req.program_name = program_name;
        req.machine = machine;
        req.read = read.value_or(nc::ReadOptions{});
        req.read.machine = machine;
        req.sim = detached(sim);
        req.target = target_of(target);
        req.block_s = block_ms * 1e-3;
        req.block_mm = block_mm;
        req.rotary_tolerance_rad = deg_to_rad(rotary_tolerance_deg);
        req.decimals = decimals;
        req.model_uncertainty = model_uncertainty;
        req.robust = robust;
        req.max_iterations = iterations;
        req.regularisation = regularisation;
        Result<CompensateReport> r = [&] {
          py::gil_scoped_release nogil;
          return run::compensate(req);
        }();
        return unwrap(std::move(r));
      },
      py::arg("program"), py::arg("machine"), py::arg_v("sim", SimConfig{}, "SimConfig()"),
      py::arg("target") = "wcs", py::arg("block_ms") = 4.0, py::arg("block_mm") = py::none(),
      py::arg("rotary_tolerance_deg") = 5.0, py::arg("decimals") = 4,
      py::arg("model_uncertainty") = 0.0, py::arg("robust") = false, py::arg("iterations") = 8,
      py::arg("regularisation") = 1e-4, py::arg("read") = py::none(),
      py::arg("program_name") = "ROTSYNC",
      "Rewrite a program read by read_program so that the control `sim` (its scheme MCS: "
      "per-axis smoothing) produces the target motion ('wcs' or 'planned') without "
      "synchronisation error, as `rotsync compensate`: blocks of block_ms (or block_mm), "
      "numbers with `decimals`, model_uncertainty a fraction (0.03 for 3 %). Returns a "
      "CompensateReport (its text is the program). Raises rotsync.Error naming the field or the "
      "NC line (docs/math/compensation.md).");
}

}  // namespace rotsync::python
