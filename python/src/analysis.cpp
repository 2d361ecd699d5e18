// analysis/reversal.hpp and report/reversal_report.hpp: reversal summaries, the closed form,
// and summary.json records (same keys as `rotsync reversal`).
#include <fmt/format.h>

#include "common.hpp"
#include "json_util.hpp"
#include "long_call.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/report/reversal_report.hpp"

namespace rotsync::python {

using namespace rotsync::analysis;

namespace {

py::object opt(const std::optional<double>& v) {
  return v ? py::object(py::float_(*v)) : py::none();
}

/// The keys of summary.json that come from the summary (report/reversal_report.cpp).
void summary_keys(py::dict& j, const ReversalSummary& s) {
  j["omega_deg_per_min"] = rad_per_s_to_deg_per_min(s.omega_rad_s);
  j["max_abs_contour_error_mm"] = s.max_abs_error_mm;
  j["max_abs_contour_error_time_s"] = s.max_abs_error_t_s;
  j["plateau_before_mm"] = opt(s.plateau_before_mm);
  j["plateau_after_mm"] = opt(s.plateau_after_mm);
  j["step_mm"] = opt(s.step_mm);
  j["plateau_before_spread_mm"] =
      s.plateau_before_mm ? opt(s.plateau_before_spread_mm) : py::none();
  j["plateau_after_spread_mm"] = s.plateau_after_mm ? opt(s.plateau_after_spread_mm) : py::none();
  j["plateau_before_tilt_mm_per_mm"] = opt(s.plateau_before_tilt);
  j["plateau_after_tilt_mm_per_mm"] = opt(s.plateau_after_tilt);
  j["plateau_before_tilt_u_mm_per_mm"] =
      s.plateau_before_tilt ? opt(s.plateau_before_tilt_u) : py::none();
  j["plateau_after_tilt_u_mm_per_mm"] =
      s.plateau_after_tilt ? opt(s.plateau_after_tilt_u) : py::none();
  if (!s.plateau_note.empty()) j["plateau_note"] = s.plateau_note;
  py::dict p;
  p["plateau_before_mm"] = s.predicted ? opt(s.predicted->plateau_before_mm) : py::none();
  p["plateau_after_mm"] = s.predicted ? opt(s.predicted->plateau_after_mm) : py::none();
  p["step_mm"] = s.predicted ? opt(s.predicted->step_mm) : py::none();
  j["predicted"] = p;
}

}  // namespace

void init_analysis(py::module_& m, py::module_& sub) {
  readwrite(
      py::class_<ReversalPrediction>(m, "ReversalPrediction", "Predicted plateaus and step, mm.")
          .def(py::init<>()),
      "plateau_before_mm", &ReversalPrediction::plateau_before_mm, "plateau_after_mm",
      &ReversalPrediction::plateau_after_mm, "step_mm", &ReversalPrediction::step_mm)
      .def("__repr__", [](const ReversalPrediction& p) {
        return "ReversalPrediction(plateau_before_mm=" + std::to_string(p.plateau_before_mm) +
               ", plateau_after_mm=" + std::to_string(p.plateau_after_mm) +
               ", step_mm=" + std::to_string(p.step_mm) + ")";
      });
  m.def(
      "predict_reversal",
      [](double f, double w, double x0, const smoothing::FilterConfig& c) {
        unwrap(smoothing::validate(c));
        return predict_reversal(f, w, x0, c);
      },
      py::arg("feed_mm_s"), py::arg("omega_rad_s"), py::arg("offset_mm"), py::arg("filter"),
      "Closed form for a moving-average chain sampled at its cycle: plateaus "
      "X0 (phi(w) - 1) -/+ F phi'(w), step 2 F phi'(w). F in mm/s, omega signed (see "
      "reversal_sense), rad/s.");
  m.def("predict_reversal_continuous", &predict_reversal_continuous, py::arg("feed_mm_s"),
        py::arg("omega_rad_s"), py::arg("offset_mm"), py::arg("t_s"),
        "Closed form for continuous-time moving averages of time constants t_s (phi_i = sinc(w T_i "
        "/ 2)).");
  m.def("predict_reversal_moments", &predict_reversal_moments, py::arg("feed_mm_s"),
        py::arg("omega_rad_s"), py::arg("offset_mm"), py::arg("variance_s2"),
        "Small-omega form from the kernel variance: dX ~ var w (+/-F - X0 w / 2).");
  m.def("paper_eq14", &paper_eq14, py::arg("feed_mm_s"), py::arg("omega_rad_s"),
        py::arg("offset_mm"), py::arg("t1_s"), py::arg("t2_s"), py::arg("t_s"),
        "The paper's Eq. 14 at time t (documented as wrong; not used for predictions).");
  m.def("reversal_sense", &reversal_sense, py::arg("cfg"), py::arg("machine"),
        "+1 or -1 turning the test's |omega| into predict_reversal's omega, or None when the "
        "closed form does not apply to this machine's axis.");

  readonly(
      py::class_<ReversalSummary>(m, "ReversalSummary", "Measured summary of one reversal run."),
      "omega_rad_s", &ReversalSummary::omega_rad_s, "|omega| of the reversing axis",
      "max_abs_error_mm", &ReversalSummary::max_abs_error_mm, "max_abs_error_t_s",
      &ReversalSummary::max_abs_error_t_s, "plateau_before_mm", &ReversalSummary::plateau_before_mm,
      "mean over the steady window before the reversal, or None", "plateau_after_mm",
      &ReversalSummary::plateau_after_mm, "step_mm", &ReversalSummary::step_mm,
      "after - before, or None", "plateau_before_spread_mm",
      &ReversalSummary::plateau_before_spread_mm, "plateau_after_spread_mm",
      &ReversalSummary::plateau_after_spread_mm, "plateau_note", &ReversalSummary::plateau_note,
      "prediction_note", &ReversalSummary::prediction_note, "why predicted is None, if it is",
      "predicted", &ReversalSummary::predicted, "ReversalPrediction or None")
      .def("__repr__",
           [](const ReversalSummary& s) {
             auto o = [](const std::optional<double>& v) {
               return v ? fmt::format("{}", *v) : std::string("None");
             };
             return fmt::format(
                 "ReversalSummary(omega_rad_s={}, max_abs_error_mm={}, plateau_before_mm={}, "
                 "plateau_after_mm={}, step_mm={}, predicted step_mm={})",
                 s.omega_rad_s, s.max_abs_error_mm, o(s.plateau_before_mm), o(s.plateau_after_mm),
                 o(s.step_mm), o(s.predicted ? std::optional(s.predicted->step_mm) : std::nullopt));
           })
      .def(
          "to_dict",
          [](const ReversalSummary& s) {
            py::dict j;
            summary_keys(j, s);
            return j;
          },
          "The summary's keys of summary.json (omega_deg_per_min, max_abs_contour_error_mm, ..., "
          "predicted); ReversalRun.to_dict() adds the settings.");

  readonly(py::class_<ReversalWindows>(m, "ReversalWindows",
                                       "Steady windows [lo, hi] (s) of the output."),
           "before_lo_s", &ReversalWindows::before_lo_s, "before_hi_s",
           &ReversalWindows::before_hi_s, "after_lo_s", &ReversalWindows::after_lo_s, "after_hi_s",
           &ReversalWindows::after_hi_s);
  m.def("reversal_windows", &reversal_windows, py::arg("cfg"), py::arg("filter"),
        "Steady windows: from the filters' span after a change of the reference law to the next.");

  py::class_<ReversalAccumulator>(m, "ReversalAccumulator",
                                  "Streaming accumulator: add() every Sample, then finish(stats).")
      .def(py::init<const testpiece::ReversalConfig&, const smoothing::FilterConfig&>(),
           py::arg("cfg"), py::arg("filter"))
      .def("add", &ReversalAccumulator::add, py::arg("sample"))
      .def("finish", &ReversalAccumulator::finish, py::arg("stats"));

  m.def("reversal_sim_config", &reversal_sim_config, py::arg("cfg"),
        py::arg_v("sim", SimConfig{}, "SimConfig()"),
        "The SimConfig of a reversal test: sim with the test's error direction set.");
  m.def(
      "run_reversal",
      [](const testpiece::ReversalConfig& cfg, const kinematics::Machine& machine,
         const SimConfig& sim, const std::optional<std::function<void(const Sample&)>>& sink) {
        const testpiece::ReversalConfig c = cfg;  // copies: used without the GIL
        const kinematics::Machine mc = machine;
        const SimConfig s = detached(sim);
        if (sink) return unwrap(run_reversal(c, mc, s, *sink));
        py::gil_scoped_release nogil;
        return unwrap(run_reversal(c, mc, s));
      },
      py::arg("cfg"), py::arg("machine"), py::arg_v("sim", SimConfig{}, "SimConfig()"),
      py::arg("sink") = py::none(),
      "One reversal run end to end (path, simulation, summary, closed form where it applies). "
      "Returns a ReversalSummary; for the time series use simulate(reversal_path(cfg, m), m, "
      "reversal_sim_config(cfg, sim)). Raises rotsync.Error with the CLI's message.");

  // report/reversal_report.hpp
  readwrite(
      py::class_<report::ReversalRun>(
          m, "ReversalRun", "One (feed, scheme) run of the reversal test, as in summary.json.")
          .def(py::init([](testpiece::ReversalConfig test, smoothing::Scheme scheme,
                           smoothing::FilterConfig filter, std::string machine,
                           ReversalSummary summary, std::string series_file, std::string accdec,
                           std::optional<AxisLoads> loads, std::optional<FeedLimit> feed_limit) {
                 return report::ReversalRun{test,
                                            scheme,
                                            std::move(filter),
                                            std::move(machine),
                                            std::move(summary),
                                            std::move(series_file),
                                            std::move(accdec),
                                            std::move(loads),
                                            std::move(feed_limit),
                                            {},
                                            {}};
               }),
               py::arg("test"), py::arg("scheme"), py::arg("filter"), py::arg("machine"),
               py::arg("summary"), py::arg("series_file") = "", py::arg("accdec") = "",
               py::arg("loads") = py::none(), py::arg("feed_limit") = py::none()),
      "test", &report::ReversalRun::test, "scheme", &report::ReversalRun::scheme, "filter",
      &report::ReversalRun::filter, "the chain as used (constant-acceleration stages resolved)",
      "machine", &report::ReversalRun::machine, "summary", &report::ReversalRun::summary,
      "series_file", &report::ReversalRun::series_file, "accdec", &report::ReversalRun::accdec,
      "controller model as given on the CLI ('' = none; then no accdec keys in summary.json)",
      "loads", &report::ReversalRun::loads, "AxisLoads or None", "feed_limit",
      &report::ReversalRun::feed_limit, "FeedLimit or None")
      .def(
          "to_dict",
          [](const report::ReversalRun& r) {
            return py::object(json_text_to_py(report::reversal_summary_json({r}))[py::int_(0)]);
          },
          "The run's record of summary.json (same keys, None for null).");
  def_report_texts(m, "runs", "reversal_summary_json", &report::reversal_summary_json,
                   "summary.json text for a list of ReversalRun.", "reversal_table",
                   &report::reversal_table, "The table `rotsync reversal` prints.");

  mirror(m, sub,
         {"ReversalPrediction", "predict_reversal", "predict_reversal_continuous",
          "predict_reversal_moments", "paper_eq14", "reversal_sense", "ReversalSummary",
          "ReversalWindows", "reversal_windows", "ReversalAccumulator", "reversal_sim_config",
          "run_reversal"});
}

void init_report(py::module_& m, py::module_& sub) {
  mirror(m, sub, {"ReversalRun", "reversal_summary_json", "reversal_table"});
}

}  // namespace rotsync::python
