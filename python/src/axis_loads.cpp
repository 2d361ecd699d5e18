// analysis/axis_loads.hpp: peak velocity, acceleration, jerk of the commands against the
// machine's limits, and the WCS feed search.
#include "rotsync/analysis/axis_loads.hpp"

#include <fmt/format.h>

#include "common.hpp"
#include "json_util.hpp"
#include "long_call.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/report/axis_loads_json.hpp"

namespace rotsync::python {

using namespace rotsync::analysis;

void init_axis_loads(py::module_& m, py::module_& sub) {
  readonly(py::class_<Peak>(m, "Peak", "Peak of one derivative: absolute value and time (s)."),
           "value", &Peak::value, "mm/s^n or rad/s^n", "t_s", &Peak::t_s)
      .def("__repr__",
           [](const Peak& p) { return fmt::format("Peak(value={}, t_s={})", p.value, p.t_s); });
  readonly(
      py::class_<AxisLoad>(
          m, "AxisLoad", "Loads of one axis (rotary in rad, rad/s, ...; linear in mm, mm/s, ...)."),
      "name", &AxisLoad::name, "rotary", &AxisLoad::rotary, "velocity", &AxisLoad::velocity,
      "accel", &AxisLoad::accel, "jerk", &AxisLoad::jerk, "min_pos", &AxisLoad::min_pos,
      "travel used", "max_pos", &AxisLoad::max_pos, "limit_velocity", &AxisLoad::limit_velocity,
      "0 = not limited", "limit_accel", &AxisLoad::limit_accel, "limit_jerk", &AxisLoad::limit_jerk,
      "velocity_exceeded", &AxisLoad::velocity_exceeded, "accel_exceeded",
      &AxisLoad::accel_exceeded, "jerk_exceeded", &AxisLoad::jerk_exceeded, "travel_exceeded",
      &AxisLoad::travel_exceeded)
      .def("worst_ratio", &AxisLoad::worst_ratio,
           "largest peak/limit over the limited derivatives (0 if none)");
  readonly(py::class_<AxisLoads>(m, "AxisLoads", "Loads of all five axes.")
               .def_property_readonly(
                   "axis",
                   [](const AxisLoads& l) {
                     return std::vector<AxisLoad>(l.axis.begin(), l.axis.end());
                   },
                   "list of 5 AxisLoad [X, Y, Z, R1, R2]"),
           "cycle_s", &AxisLoads::cycle_s, "violations", &AxisLoads::violations,
           "one line per exceeded limit")
      .def("dynamic_exceeded", &AxisLoads::dynamic_exceeded)
      .def(
          "to_dict", [](const AxisLoads& l) { return json_to_py(report::axis_loads_json(l)); },
          "The `axis_loads` record of summary.json (deg for rotary axes, None for no limit).");
  py::class_<AxisLoadAccumulator>(
      m, "AxisLoadAccumulator",
      "Streaming accumulator: add() every Sample (or add_series), then finish().")
      .def(py::init([](const kinematics::Machine& mc, double cycle_s) {
             unwrap(kinematics::validate(mc));
             if (!(cycle_s >= k_min_cycle_s && cycle_s <= 0.1)) {
               throw_invalid(fmt::format("cycle_s must be in [1e-06, 0.1] s (got {})", cycle_s));
             }
             return AxisLoadAccumulator(mc, cycle_s);
           }),
           py::arg("machine"), py::arg("cycle_s"))
      .def(
          "add",
          [](AxisLoadAccumulator& a, const Sample& smp) {
            require_finite(smp.t_s, "sample.t_s");
            require_finite(smp.cmd, "sample.cmd");
            a.add(smp);
          },
          py::arg("sample"))
      .def(
          "add",
          [](AxisLoadAccumulator& a, double t, const py::handle& cmd) {
            require_finite(t, "t_s");
            const Axes5 x = to_axes(cmd, "cmd");
            require_finite(x, "cmd");
            a.add(t, x);
          },
          py::arg("t_s"), py::arg("cmd"))
      .def(
          "add_series",
          [](AxisLoadAccumulator& a, const py::handle& t, const py::handle& cmd) {
            auto tt = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(t);
            auto c = as_matrix(cmd, 5, "cmd");
            if (!tt || tt.ndim() != 1 || tt.shape(0) != c.shape(0)) {
              throw_invalid(fmt::format(
                  "t: expected an array of shape ({},) (one time per row of cmd)", c.shape(0)));
            }
            const double* p = c.data();
            for (py::ssize_t i = 0; i < c.shape(0); ++i) {
              Axes5 x;
              for (std::size_t j = 0; j < 5; ++j) x[j] = p[i * 5 + static_cast<py::ssize_t>(j)];
              require_finite(tt.at(i), "t");
              require_finite(x, "cmd");
              a.add(tt.at(i), x);
            }
          },
          py::arg("t"), py::arg("cmd"),
          "add every row: t (N,) s, cmd (N, 5) axes [X Y Z R1 R2] mm/rad")
      .def("finish", &AxisLoadAccumulator::finish);

  readonly(py::class_<FeedLimit>(m, "FeedLimit", "Result of the feed search for the WCS scheme."),
           "within_at_programmed", &FeedLimit::within_at_programmed, "scale", &FeedLimit::scale,
           "largest feed scale within every limit (<= 1), or None", "motion_time_s",
           &FeedLimit::motion_time_s, "limited_motion_time_s", &FeedLimit::limited_motion_time_s,
           "extra_time_s", &FeedLimit::extra_time_s, "estimated_scale", &FeedLimit::estimated_scale,
           "estimate from linear scaling when not within even at k_min, or None", "simulations",
           &FeedLimit::simulations, "note", &FeedLimit::note)
      .def(
          "to_dict",
          [](const FeedLimit& f, double feed) {
            return json_to_py(report::feed_limit_json(f, feed));
          },
          py::arg("programmed_feed_mm_min"), "The `feed_limit` record of summary.json.");
  m.def(
      "feed_within_limits",
      [](const std::function<Path(double)>& path_at, const kinematics::Machine& mc,
         const SimConfig& sim, const AxisLoads& at, double motion_time_s, double k_min) {
        return unwrap(feed_within_limits(
            [&](double k) -> Result<Path> {
              try {
                return path_at(k);
              } catch (const Exception& e) {
                return Unexpected{e.error()};
              }
            },
            mc, sim, at, motion_time_s, k_min));
      },
      py::arg("path_at"), py::arg("machine"), py::arg("sim"), py::arg("at_programmed"),
      py::arg("motion_time_s"), py::arg("k_min") = 0.01,
      "Largest uniform feed scale k in [k_min, 1] keeping the commands of `sim` within every "
      "dynamic "
      "limit; path_at(k) returns the Path at scale k.");
  m.def(
      "simulate_loads",
      [](const Path& p, const kinematics::Machine& mc, const SimConfig& sim) {
        SimStats st;
        AxisLoads l;
        const kinematics::Machine machine_copy = mc;  // copies: used without the GIL
        const SimConfig c = detached(sim);
        {
          py::gil_scoped_release nogil;
          auto r = simulate_loads(p, machine_copy, c, &st);
          if (r)
            l = *r;
          else
            throw Exception(std::move(r).error());
        }
        return py::make_tuple(l, st);
      },
      py::arg("path"), py::arg("machine"), py::arg_v("sim", SimConfig{}, "SimConfig()"),
      "Loads of one simulation run: a tuple (AxisLoads, SimStats).");

  mirror(m, sub,
         {"Peak", "AxisLoad", "AxisLoads", "AxisLoadAccumulator", "FeedLimit", "feed_within_limits",
          "simulate_loads"});
}

}  // namespace rotsync::python
