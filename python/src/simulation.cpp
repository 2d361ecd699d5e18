// simulation.hpp: simulate() with the per-cycle series returned as numpy arrays (no copies:
// the vectors filled during the run are handed to numpy).
#include "rotsync/simulation.hpp"

#include <fmt/format.h>

#include "common.hpp"

namespace rotsync::python {

namespace {

/// The series of one run, filled cycle by cycle.
struct Series {
  std::vector<double> t, s_ref, ref, cmd, tip, s_near, error, distance;

  /// Reserve for the expected number of cycles (motion at the programmed feeds, then the
  /// filters' span and the extra standstill), so that the vectors are filled without moves.
  void reserve(const Path& path, const SimConfig& cfg) {
    const double dt = cfg.filter.cycle_s;
    if (!(dt > 0.0) || smoothing::validate(cfg.filter).has_value() == false) return;
    double motion_s = 0.0;
    for (std::size_t i = 1; i < path.size(); ++i) {
      const double len = path.s_mm[i] - path.s_mm[i - 1];
      if (path.points[i].feed_mm_s > 0.0) motion_s += len / path.points[i].feed_mm_s;
    }
    const double n = motion_s / dt + smoothing::span_cycles(cfg.filter) +
                     std::max(0.0, cfg.extra_settle_s) / dt + 16.0;
    if (!(n < 1e9)) return;  // let a huge run grow (and fail) normally
    const auto c = static_cast<std::size_t>(n);
    for (auto* v : {&t, &s_ref, &s_near, &error, &distance}) v->reserve(c);
    ref.reserve(5 * c);
    cmd.reserve(5 * c);
    tip.reserve(3 * c);
  }

  void add(const Sample& s) {
    t.push_back(s.t_s);
    s_ref.push_back(s.s_ref_mm);
    ref.insert(ref.end(), s.ref.v.begin(), s.ref.v.end());
    cmd.insert(cmd.end(), s.cmd.v.begin(), s.cmd.v.end());
    tip.insert(tip.end(), {s.tip.x(), s.tip.y(), s.tip.z()});
    s_near.push_back(s.s_near_mm);
    error.push_back(s.error_mm);
    distance.push_back(s.distance_mm);
  }
};

/// What simulate() returns in Python.
struct SimResult {
  SimStats stats;
  py::dict series;
};

const char* const k_series_doc =
    "t (N,) s; s_ref (N,) reference path length, mm; ref (N, 5) reference axes (IK of the "
    "unfiltered pose) [X Y Z R1 R2] mm/rad; cmd (N, 5) filtered axes; tip (N, 3) WCS tool tip "
    "(FK of cmd), mm; s_near (N,) path length of the nearest path point, mm; error (N,) signed "
    "contour error along error_dir, mm; distance (N,) distance to the path, mm";

}  // namespace

void init_simulation(py::module_& m) {
  py::class_<SimConfig>(m, "SimConfig", "Settings of the virtual control.")
      .def(py::init([](smoothing::Scheme scheme, smoothing::FilterConfig filter, kinematics::IkOptions ik,
                       std::optional<Vec3> error_dir, double extra_settle_s) {
             return SimConfig{scheme, std::move(filter), ik, error_dir, extra_settle_s};
           }),
           py::arg("scheme") = smoothing::Scheme::Mcs,
           py::arg_v("filter", smoothing::paper_filter(), "paper_filter()"),
           py::arg_v("ik", kinematics::IkOptions{}, "IkOptions()"), py::arg("error_dir") = py::none(),
           py::arg("extra_settle_s") = 0.0)
      .def_readwrite("scheme", &SimConfig::scheme)
      .def_readwrite("filter", &SimConfig::filter, "FilterConfig (a copy: assign a new one to change)")
      .def_readwrite("ik", &SimConfig::ik)
      .def_readwrite("error_dir", &SimConfig::error_dir,
                     "WCS direction of the signed contour error, or None (error = distance)")
      .def_readwrite("extra_settle_s", &SimConfig::extra_settle_s,
                     "standstill after the motion, in addition to the filters' span, s")
      .def(py::pickle(
          [](const SimConfig& c) {
            return py::make_tuple(c.scheme, c.filter, c.ik.pole_tol_rad, c.error_dir, c.extra_settle_s);
          },
          [](const py::tuple& t) {
            return SimConfig{t[0].cast<smoothing::Scheme>(), t[1].cast<smoothing::FilterConfig>(),
                             kinematics::IkOptions{t[2].cast<double>()}, t[3].cast<std::optional<Vec3>>(),
                             t[4].cast<double>()};
          }))
      .def("__repr__", [](const SimConfig& c) {
        return fmt::format("SimConfig(scheme={}, {} filter stages, cycle_s={}, error_dir={}, "
                           "extra_settle_s={})",
                           to_string(c.scheme), c.filter.stages.size(), c.filter.cycle_s,
                           c.error_dir ? fmt::format("[{}, {}, {}]", c.error_dir->x(), c.error_dir->y(),
                                                     c.error_dir->z())
                                       : std::string("None"),
                           c.extra_settle_s);
      });

  py::class_<Sample>(m, "Sample", "One cycle of the simulation (what a sink receives).")
      .def_readonly("index", &Sample::index)
      .def_readonly("t_s", &Sample::t_s)
      .def_readonly("s_ref_mm", &Sample::s_ref_mm)
      .def_property_readonly("ref", [](const Sample& s) { return from_axes(s.ref); })
      .def_property_readonly("cmd", [](const Sample& s) { return from_axes(s.cmd); })
      .def_readonly("tip", &Sample::tip)
      .def_readonly("s_near_mm", &Sample::s_near_mm)
      .def_readonly("error_mm", &Sample::error_mm)
      .def_readonly("distance_mm", &Sample::distance_mm);

  py::class_<SimStats>(m, "SimStats", "What every simulation reports.")
      .def_readonly("cycles", &SimStats::cycles)
      .def_readonly("motion_time_s", &SimStats::motion_time_s)
      .def_readonly("max_abs_error_mm", &SimStats::max_abs_error_mm)
      .def_readonly("max_abs_error_t_s", &SimStats::max_abs_error_t_s)
      .def_readonly("max_abs_error_s_mm", &SimStats::max_abs_error_s_mm)
      .def("__repr__", [](const SimStats& s) {
        return fmt::format("SimStats(cycles={}, motion_time_s={}, max_abs_error_mm={}, "
                           "max_abs_error_t_s={}, max_abs_error_s_mm={})",
                           s.cycles, s.motion_time_s, s.max_abs_error_mm, s.max_abs_error_t_s,
                           s.max_abs_error_s_mm);
      });

  py::class_<SimResult>(m, "SimResult",
                        (std::string("Result of simulate(): stats (SimStats) and the time series "
                                     "as numpy arrays, by attribute or key: ") + k_series_doc)
                            .c_str())
      .def_readonly("stats", &SimResult::stats)
      .def_readonly("series", &SimResult::series, "dict of the arrays (empty if record=False)")
      .def("__getitem__", [](const SimResult& r, const std::string& k) -> py::object {
        if (!r.series.contains(k)) throw py::key_error(k);
        return r.series[k.c_str()];
      })
      .def("keys", [](const SimResult& r) { return r.series.attr("keys")(); })
      .def("__getattr__", [](const SimResult& r, const std::string& k) -> py::object {
        if (!r.series.contains(k)) throw py::attribute_error("SimResult has no attribute '" + k + "'");
        return r.series[k.c_str()];
      });

  m.def(
      "simulate",
      [](const Path& path, const kinematics::Machine& machine, const SimConfig& cfg,
         const std::optional<std::function<void(const Sample&)>>& sink, bool record) {
        Series s;
        if (record) s.reserve(path, cfg);
        Result<SimStats> r = SimStats{};
        if (sink) {
          r = simulate(path, machine, cfg, [&](const Sample& x) {
            if (record) s.add(x);
            (*sink)(x);
          });
        } else {
          py::gil_scoped_release nogil;
          r = record ? simulate(path, machine, cfg, [&](const Sample& x) { s.add(x); })
                     : simulate(path, machine, cfg);
        }
        SimResult out{unwrap(std::move(r)), py::dict()};
        if (record) {
          const auto n = static_cast<py::ssize_t>(s.t.size());
          out.series["t"] = to_numpy(std::move(s.t), {n});
          out.series["s_ref"] = to_numpy(std::move(s.s_ref), {n});
          out.series["ref"] = to_numpy(std::move(s.ref), {n, 5});
          out.series["cmd"] = to_numpy(std::move(s.cmd), {n, 5});
          out.series["tip"] = to_numpy(std::move(s.tip), {n, 3});
          out.series["s_near"] = to_numpy(std::move(s.s_near), {n});
          out.series["error"] = to_numpy(std::move(s.error), {n});
          out.series["distance"] = to_numpy(std::move(s.distance), {n});
        }
        return out;
      },
      py::arg("path"), py::arg("machine"), py::arg_v("cfg", SimConfig{}, "SimConfig()"), py::arg("sink") = py::none(),
      py::arg("record") = true,
      (std::string("Run the virtual control over the whole path. Returns a SimResult with "
                   "stats and, if record, the series: ") + k_series_doc +
       ". `sink`, if given, is called with every Sample (slow: one Python call per cycle). "
       "Raises rotsync.Error for a bad filter or a kinematic failure (naming time and path "
       "length).").c_str());
}

}  // namespace rotsync::python
