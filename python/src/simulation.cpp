// simulation.hpp: simulate() with the per-cycle series returned as numpy arrays (no copies:
// the vectors filled during the run are handed to numpy).
#include "rotsync/sim/simulation.hpp"

#include <fmt/format.h>

#include <memory>

#include "common.hpp"
#include "long_call.hpp"
#include "rotsync/sim/simulator.hpp"
#include "sim_series.hpp"

namespace rotsync::python {

namespace {

/// What simulate() returns in Python.
struct SimResult {
  SimStats stats;
  py::dict series;
};

using AxisFilters = std::array<std::optional<smoothing::FilterConfig>, 5>;

/// rotsync.Simulator: owns copies of the path and machine the workspace refers to.
struct PySimulator {
  std::unique_ptr<Path> path;
  std::unique_ptr<kinematics::Machine> machine;
  std::optional<Simulator> sim;
};

}  // namespace

void init_simulation(py::module_& m) {
  readwrite(
      py::class_<SimConfig>(
          m, "SimConfig",
          "Settings of the virtual control: scheme, the shared acc/dec chain `filter`, "
          "per-axis chains `axis_filter` (CLI --axis-accdec), servo loops `servo` "
          "(--servo) and the S-curve feed profile before interpolation `before` "
          "(--accdec before:...).")
          .def(py::init([](smoothing::Scheme scheme, smoothing::FilterConfig filter,
                           kinematics::IkOptions ik, std::optional<Vec3> error_dir,
                           double extra_settle_s, AxisFilters axis_filter,
                           std::optional<servo::ServoConfig> servo,
                           std::optional<interp::FeedProfileConfig> before, double max_cycles,
                           interp::PlannerConfig planner) {
                 return SimConfig{scheme,
                                  std::move(filter),
                                  ik,
                                  error_dir,
                                  extra_settle_s,
                                  std::move(axis_filter),
                                  servo,
                                  before,
                                  planner,
                                  max_cycles,
                                  {}};
               }),
               py::arg("scheme") = smoothing::Scheme::Mcs,
               py::arg_v("filter", smoothing::paper_filter(), "paper_filter()"),
               py::arg_v("ik", kinematics::IkOptions{}, "IkOptions()"),
               py::arg("error_dir") = py::none(), py::arg("extra_settle_s") = 0.0,
               py::arg_v("axis_filter", AxisFilters{}, "[None] * 5"), py::arg("servo") = py::none(),
               py::arg("before") = py::none(), py::arg("max_cycles") = SimConfig{}.max_cycles,
               py::arg_v("planner", interp::PlannerConfig{}, "PlannerConfig()")),
      "scheme", &SimConfig::scheme, "filter", &SimConfig::filter,
      "FilterConfig (a copy: assign a new one to change)", "ik", &SimConfig::ik, "error_dir",
      &SimConfig::error_dir,
      "WCS direction of the signed contour error, or None (error = distance)", "extra_settle_s",
      &SimConfig::extra_settle_s,
      "standstill after the motion, in addition to the filters' span, s", "axis_filter",
      &SimConfig::axis_filter,
      "per-axis chains [X, Y, Z, R1, R2], None = `filter` (a copy: assign a new list); "
      "same cycle as `filter`; under WCS X, Y, Z share one chain and R1, R2 another",
      "servo", &SimConfig::servo, "ServoConfig or None (actual axes = commands)", "before",
      &SimConfig::before, "FeedProfileConfig (S-curve acc/dec before interpolation) or None",
      "planner", &SimConfig::planner,
      "PlannerConfig of the planned scheme (Scheme.Planned): tolerances, grid "
      "(a copy: assign a new one to change)",
      "max_cycles", &SimConfig::max_cycles,
      "largest number of cycles a run may take (CLI --max-cycles), in [1, 1e12]; "
      "a longer run raises rotsync.Error before it starts")
      .def(py::pickle(
          [](const SimConfig& c) {
            return py::make_tuple(c.scheme, c.filter,
                                  py::make_tuple(c.ik.pole_tol_rad, c.ik.branch, c.ik.check_travel),
                                  c.error_dir, c.extra_settle_s, c.axis_filter, c.servo, c.before,
                                  c.max_cycles, c.planner);
          },
          [](const py::tuple& t) {
            auto ik = t[2].cast<py::tuple>();
            return SimConfig{
                t[0].cast<smoothing::Scheme>(),
                t[1].cast<smoothing::FilterConfig>(),
                kinematics::IkOptions{ik[0].cast<double>(), ik[1].cast<kinematics::Branch>(),
                                      ik[2].cast<bool>()},
                t[3].cast<std::optional<Vec3>>(),
                t[4].cast<double>(),
                t[5].cast<AxisFilters>(),
                t[6].cast<std::optional<servo::ServoConfig>>(),
                t[7].cast<std::optional<interp::FeedProfileConfig>>(),
                t.size() > 9 ? t[9].cast<interp::PlannerConfig>() : interp::PlannerConfig{},
                t[8].cast<double>(),
                {}};
          }))
      .def("__repr__", [](const SimConfig& c) {
        int chains = 0;
        for (const auto& f : c.axis_filter) chains += f ? 1 : 0;
        return fmt::format(
            "SimConfig(scheme={}, {} filter stages, cycle_s={}, error_dir={}, "
            "extra_settle_s={}, {} axis chains, servo={}, before={})",
            to_string(c.scheme), c.filter.stages.size(), c.filter.cycle_s,
            c.error_dir
                ? fmt::format("[{}, {}, {}]", c.error_dir->x(), c.error_dir->y(), c.error_dir->z())
                : std::string("None"),
            c.extra_settle_s, chains, c.servo ? "yes" : "None",
            c.before ? fmt::format("accel {} mm/s^2, jerk {} mm/s^3", c.before->accel_mm_s2,
                                   c.before->jerk_mm_s3)
                     : std::string("None"));
      });
  m.def(
      "chain_of",
      [](const SimConfig& c, std::size_t i) {
        if (i >= 5) throw_invalid(fmt::format("axis must be in [0, 4] (got {})", i));
        return chain_of(c, i);
      },
      py::arg("cfg"), py::arg("axis"), "The chain axis i (0..4 = X Y Z R1 R2) uses.");
  m.def("has_axis_chains", &has_axis_chains, py::arg("cfg"),
        "True if the axes do not all use the same chain.");
  m.def(
      "resolve_feed", [](const SimConfig& c, double f) { return unwrap(resolve_feed(c, f)); },
      py::arg("cfg"), py::arg("feed_mm_s"),
      "cfg with the ConstAccel stages of every chain resolved for feed F (mm/s).");
  m.def("longest_chain", &longest_chain, py::arg("cfg"),
        "The chain with the longest span the simulation uses.");

  readonly(
      readonly(readonly(py::class_<Sample>(m, "Sample",
                                           "One cycle of the simulation (what a sink receives)."),
                        "index", &Sample::index, "t_s", &Sample::t_s, "s_ref_mm", &Sample::s_ref_mm)
                   .def_property_readonly("ref", [](const Sample& s) { return from_axes(s.ref); })
                   .def_property_readonly("cmd", [](const Sample& s) { return from_axes(s.cmd); }),
               "tip", &Sample::tip, "s_near_mm", &Sample::s_near_mm, "error_mm", &Sample::error_mm,
               "distance_mm", &Sample::distance_mm)
          .def_property_readonly(
              "act", [](const Sample& s) { return from_axes(s.act); },
              "actual axes (servo output; with a servo only)"),
      "tip_act", &Sample::tip_act, "WCS tool tip of act", "error_act_mm", &Sample::error_act_mm,
      "distance_act_mm", &Sample::distance_act_mm, "ref_segment", &Sample::ref_segment,
      "path segment (arriving point) of the reference; 0 at the first point", "feed_mm_s",
      &Sample::feed_mm_s, "programmed feed of that segment, mm/s", "rapid", &Sample::rapid,
      "on a rapid move (left out of the contour error statistics)");

  readonly(
      readonly(py::class_<SimStats>(m, "SimStats", "What every simulation reports."), "cycles",
               &SimStats::cycles, "motion_time_s", &SimStats::motion_time_s, "rapid_cycles",
               &SimStats::rapid_cycles, "cycles on rapid moves, left out of max_abs_error_*",
               "max_abs_error_mm", &SimStats::max_abs_error_mm, "max_abs_error_t_s",
               &SimStats::max_abs_error_t_s, "max_abs_error_s_mm", &SimStats::max_abs_error_s_mm,
               "max_abs_error_line", &SimStats::max_abs_error_line,
               "program line of the path segment nearest to the tool tip where the largest "
               "error occurs (0 if the path is not from a program)")
          .def_property_readonly(
              "max_abs_error_block_number",
              [](const SimStats& s) -> std::optional<int> {
                if (s.max_abs_error_block < 0) return std::nullopt;
                return s.max_abs_error_block;
              },
              "N number of that block, or None if it has none"),
      "max_abs_error_act_mm", &SimStats::max_abs_error_act_mm,
      "with a servo: max |error| of the actual axes, else None", "max_abs_error_act_t_s",
      &SimStats::max_abs_error_act_t_s, "plan", &SimStats::plan,
      "PlanStats (planned scheme) or None")
      .def("__repr__", [](const SimStats& s) {
        return fmt::format(
            "SimStats(cycles={}, motion_time_s={}, max_abs_error_mm={}, "
            "max_abs_error_t_s={}, max_abs_error_s_mm={})",
            s.cycles, s.motion_time_s, s.max_abs_error_mm, s.max_abs_error_t_s,
            s.max_abs_error_s_mm);
      });

  py::class_<SimResult> result(
      m, "SimResult",
      (std::string("Result of simulate(): stats (SimStats) and the time series "
                   "as numpy arrays, by attribute or key: ") +
       k_series_doc)
          .c_str());
  result.def_readonly("stats", &SimResult::stats);
  add_series_access(result, "SimResult");

  m.def(
      "simulate",
      [](const Path& path, const kinematics::Machine& machine, const SimConfig& cfg,
         const std::optional<std::function<void(const Sample&)>>& sink, bool record) {
        Series s;
        if (record) s.reserve(path, cfg);
        const SimConfig c = detached(cfg);  // copies: used without the GIL
        const kinematics::Machine mc = machine;
        Result<SimStats> r = run_recorded(
            s, record, sink, [&](const SampleSink& k) { return simulate(path, mc, c, k); });
        SimResult out{unwrap(std::move(r)), py::dict()};
        if (record) out.series = std::move(s).to_dict();
        return out;
      },
      py::arg("path"), py::arg("machine"), py::arg_v("cfg", SimConfig{}, "SimConfig()"),
      py::arg("sink") = py::none(), py::arg("record") = true,
      (std::string("Run the virtual control over the whole path. Returns a SimResult with "
                   "stats and, if record, the series: ") +
       k_series_doc +
       ". `sink`, if given, is called with every Sample (slow: one Python call per cycle). "
       "Raises rotsync.Error for a bad filter or a kinematic failure (naming time and path "
       "length).")
          .c_str());

  py::class_<PySimulator>(
      m, "Simulator",
      "The virtual control as a workspace driven cycle by cycle (C++ rotsync::Simulator): "
      "step() returns the next Sample or None at the end; iterating yields every Sample; "
      "run() the remaining cycles. simulate() is Simulator(...).run(); the path and machine "
      "are copied.")
      .def(py::init([](const Path& path, const kinematics::Machine& machine, const SimConfig& cfg) {
             PySimulator s{std::make_unique<Path>(path),
                           std::make_unique<kinematics::Machine>(machine), std::nullopt};
             s.sim.emplace(unwrap(Simulator::create(*s.path, *s.machine, detached(cfg))));
             return s;
           }),
           py::arg("path"), py::arg("machine"), py::arg_v("cfg", SimConfig{}, "SimConfig()"))
      .def(
          "step",
          [](PySimulator& s) -> std::optional<Sample> {
            Sample out;
            if (!unwrap(s.sim->step(out))) return std::nullopt;
            return out;
          },
          "The next cycle's Sample, or None once the run has ended. Raises rotsync.Error "
          "(naming time and path length) for a kinematic failure.")
      .def("__iter__", [](PySimulator& s) -> PySimulator& { return s; })
      .def("__next__",
           [](PySimulator& s) {
             Sample out;
             if (!unwrap(s.sim->step(out))) throw py::stop_iteration();
             return out;
           })
      .def(
          "run",
          [](PySimulator& s, const std::optional<std::function<void(const Sample&)>>& sink) {
            return unwrap(s.sim->run(sink ? SampleSink(*sink) : SampleSink{}));
          },
          py::arg("sink") = py::none(),
          "Every remaining cycle (each to `sink` if given), then the run's SimStats.")
      .def_property_readonly(
          "cycle_count", [](const PySimulator& s) { return s.sim->cycle_count(); },
          "Cycles the whole run takes (known before the first).")
      .def_property_readonly(
          "stats", [](const PySimulator& s) { return s.sim->stats(); },
          "SimStats of the cycles run so far.");
}

}  // namespace rotsync::python
