// testpiece/singularity.hpp, analysis/singularity.hpp, report/singularity_report.hpp: the
// near-singularity test (§5, Fig. 15-17), its summary and summary.json.
#include "rotsync/analysis/singularity.hpp"

#include <fmt/format.h>

#include "common.hpp"
#include "json_util.hpp"
#include "long_call.hpp"
#include "rotsync/report/singularity_report.hpp"
#include "rotsync/testpiece/singularity.hpp"

namespace rotsync::python {

void init_singularity(py::module_& m, py::module_& tp, py::module_& an, py::module_& rep) {
  using testpiece::SingularityConfig;
  readwrite(
      py::class_<SingularityConfig>(
          m, "SingularityConfig",
          "Parameters of the near-singularity test (defaults as `rotsync "
          "singularity`: F1000, tilt 0.1 deg, 60 mm, Y = 2 mm, R 3 mm, 1 mm transition).")
          .def(py::init(
                   [](double f, double tilt, double len, double y, double r, double tr,
                      int blocks) { return SingularityConfig{f, tilt, len, y, r, tr, blocks}; }),
               py::arg("feed_mm_min") = 1000.0, py::arg("tilt_deg") = 0.1,
               py::arg("length_mm") = 60.0, py::arg("y_mm") = 2.0, py::arg("ball_radius_mm") = 3.0,
               py::arg("transition_mm") = 1.0, py::arg("transition_blocks") = 0),
      "feed_mm_min", &SingularityConfig::feed_mm_min, "tool (ball-centre) feed, mm/min", "tilt_deg",
      &SingularityConfig::tilt_deg, "tool tilt from the pole (Z), deg", "length_mm",
      &SingularityConfig::length_mm, "path length along X, centred on X = 0", "y_mm",
      &SingularityConfig::y_mm, "distance of the path from the C axis (WCS Y), mm",
      "ball_radius_mm", &SingularityConfig::ball_radius_mm, "transition_mm",
      &SingularityConfig::transition_mm, "length of the orientation transition",
      "transition_blocks", &SingularityConfig::transition_blocks, "0 = automatic")
      .def(pickle_members(&SingularityConfig::feed_mm_min, &SingularityConfig::tilt_deg,
                          &SingularityConfig::length_mm, &SingularityConfig::y_mm,
                          &SingularityConfig::ball_radius_mm, &SingularityConfig::transition_mm,
                          &SingularityConfig::transition_blocks))
      .def("__repr__", [](const SingularityConfig& c) {
        return fmt::format(
            "SingularityConfig(feed_mm_min={}, tilt_deg={}, length_mm={}, y_mm={}, "
            "ball_radius_mm={}, transition_mm={}, transition_blocks={})",
            c.feed_mm_min, c.tilt_deg, c.length_mm, c.y_mm, c.ball_radius_mm, c.transition_mm,
            c.transition_blocks);
      });
  m.def(
      "validate", [](const SingularityConfig& c) { unwrap(testpiece::validate(c)); },
      py::arg("cfg"),
      "Check the test's parameters (messages name the CLI's options); raises rotsync.Error.");
  m.def("singularity_normal", &testpiece::singularity_normal,
        "Surface normal n = (0, -1, 1)/sqrt(2), the direction of the signed contour error.");
  m.def("singularity_orientation", &testpiece::singularity_orientation, py::arg("cfg"),
        py::arg("x_mm"), "Tool orientation at WCS x.");
  m.def(
      "singularity_path",
      [](const SingularityConfig& c, double cycle_s) {
        return unwrap(testpiece::singularity_path(c, cycle_s));
      },
      py::arg("cfg"), py::arg("cycle_s") = 0.001,
      "The test as a Path (orientations only, so IK runs every cycle); cycle_s sizes the "
      "transition blocks.");
  mirror(m, tp,
         {"SingularityConfig", "validate", "singularity_normal", "singularity_orientation",
          "singularity_path"});

  using analysis::ErrorLocation;
  using analysis::SingularitySummary;
  readonly(py::class_<ErrorLocation>(m, "ErrorLocation",
                                     "Where an extreme of the contour error occurs."),
           "value_mm", &ErrorLocation::value_mm, "|error|", "t_s", &ErrorLocation::t_s, "s_mm",
           &ErrorLocation::s_mm, "path length of the nearest path point", "x_mm",
           &ErrorLocation::x_mm, "WCS X of the commanded tool tip")
      .def("__repr__", [](const ErrorLocation& l) {
        return fmt::format("ErrorLocation(value_mm={}, t_s={}, s_mm={}, x_mm={})", l.value_mm,
                           l.t_s, l.s_mm, l.x_mm);
      });
  readonly(py::class_<SingularitySummary>(m, "SingularitySummary",
                                          "Summary of one run of the near-singularity test."),
           "primary_axis", &SingularitySummary::primary_axis,
           "index (0 = R1, 1 = R2) of the axis that swings", "ref_swing_rad",
           &SingularitySummary::ref_swing_rad, "max - min of the primary axis, reference",
           "cmd_swing_rad", &SingularitySummary::cmd_swing_rad, "same, commands", "max_distance",
           &SingularitySummary::max_distance, "distance of the tip to the path", "max_normal",
           &SingularitySummary::max_normal, "component along the surface normal", "poles",
           &SingularitySummary::poles, "list of PoleEvent", "loads", &SingularitySummary::loads,
           "AxisLoads", "feed_limit", &SingularitySummary::feed_limit,
           "FeedLimit (WCS scheme) or None", "motion_time_s", &SingularitySummary::motion_time_s,
           "cycles", &SingularitySummary::cycles);
  py::class_<analysis::SingularityAccumulator>(
      m, "SingularityAccumulator", "Streaming accumulator: add() every Sample, then finish(stats).")
      .def(py::init<const kinematics::Machine&, double, double>(), py::arg("machine"),
           py::arg("cycle_s"), py::arg("pole_tol_rad"), py::keep_alive<1, 2>())
      .def("add", &analysis::SingularityAccumulator::add, py::arg("sample"))
      .def("finish", &analysis::SingularityAccumulator::finish, py::arg("stats"));
  m.def(
      "run_singularity",
      [](const SingularityConfig& c, const kinematics::Machine& mc, const SimConfig& sim,
         const std::optional<std::function<void(const Sample&)>>& sink, bool search_feed) {
        const SingularityConfig cc = c;  // copies: used without the GIL
        const kinematics::Machine machine_copy = mc;
        const SimConfig s = detached(sim);
        if (sink) return unwrap(analysis::run_singularity(cc, machine_copy, s, *sink, search_feed));
        py::gil_scoped_release nogil;
        return unwrap(analysis::run_singularity(cc, machine_copy, s, {}, search_feed));
      },
      py::arg("cfg"), py::arg("machine"), py::arg_v("sim", SimConfig{}, "SimConfig()"),
      py::arg("sink") = py::none(), py::arg("search_feed") = true,
      "One run end to end (path, simulation with the error along the surface normal, summary; WCS: "
      "the "
      "feed search when a limit is exceeded). For the time series use "
      "simulate(singularity_path(cfg, "
      "cycle), m, sim) with sim.error_dir = singularity_normal().");
  mirror(m, an,
         {"ErrorLocation", "SingularitySummary", "SingularityAccumulator", "run_singularity"});

  readwrite(py::class_<report::SingularityRun>(m, "SingularityRun",
                                               "One scheme's run of the near-singularity test.")
                .def(py::init([](smoothing::Scheme s, SingularitySummary sum, std::string file) {
                       return report::SingularityRun{s, std::move(sum), std::move(file)};
                     }),
                     py::arg("scheme"), py::arg("summary"), py::arg("series_file") = ""),
            "scheme", &report::SingularityRun::scheme, "summary", &report::SingularityRun::summary,
            "series_file", &report::SingularityRun::series_file);
  readwrite(
      py::class_<report::SingularityReport>(
          m, "SingularityReport", "Everything summary.json of `rotsync singularity` names.")
          .def(py::init([](SingularityConfig t, smoothing::FilterConfig f, kinematics::Machine mc,
                           kinematics::IkOptions ik, std::vector<report::SingularityRun> runs) {
                 return report::SingularityReport{t, std::move(f), std::move(mc), ik,
                                                  std::move(runs)};
               }),
               py::arg("test"), py::arg("filter"), py::arg("machine"),
               py::arg_v("ik", kinematics::IkOptions{}, "IkOptions()"),
               py::arg("runs") = std::vector<report::SingularityRun>{}),
      "test", &report::SingularityReport::test, "filter", &report::SingularityReport::filter,
      "machine", &report::SingularityReport::machine, "ik", &report::SingularityReport::ik, "runs",
      &report::SingularityReport::runs, "list of SingularityRun (a copy: assign a new list)")
      .def(
          "to_dict",
          [](const report::SingularityReport& r) {
            return json_text_to_py(report::singularity_summary_json(r));
          },
          "summary.json of `rotsync singularity` as a dict.");
  def_report_texts(m, "report", "singularity_summary_json", &report::singularity_summary_json,
                   "summary.json text of a SingularityReport.", "singularity_table",
                   &report::singularity_table, "The table `rotsync singularity` prints.");
  mirror(m, rep,
         {"SingularityRun", "SingularityReport", "singularity_summary_json", "singularity_table"});
}

}  // namespace rotsync::python
