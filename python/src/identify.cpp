// analysis/identify.hpp: the control's effective smoothing from reversal-test steps.
#include "rotsync/analysis/identify.hpp"

#include <fmt/format.h>

#include "common.hpp"

namespace rotsync::python {

using namespace rotsync::analysis;

void init_identify(py::module_& m, py::module_& sub) {
  readwrite(
      py::class_<ReversalObservation>(
          m, "ReversalObservation",
          "One measured (or simulated) reversal test; feeds in mm/s, omega in rad/s.")
          .def(py::init([](double f, double w, double x0, double step, double step_u,
                           std::optional<double> before, std::optional<double> after,
                           double plateau_u, double feed_u, double omega_u,
                           std::optional<double> tilt_before, std::optional<double> tilt_after,
                           double tilt_u) {
                 return ReversalObservation{f,           w,          x0,        step,   step_u,
                                            before,      after,      plateau_u, feed_u, omega_u,
                                            tilt_before, tilt_after, tilt_u};
               }),
               py::arg("feed_mm_s"), py::arg("omega_rad_s"), py::arg("offset_mm"),
               py::arg("step_mm"), py::arg("step_u_mm") = 0.0,
               py::arg("plateau_before_mm") = py::none(), py::arg("plateau_after_mm") = py::none(),
               py::arg("plateau_u_mm") = 0.0, py::arg("feed_u_rel") = 0.0,
               py::arg("omega_u_rel") = 0.0, py::arg("tilt_before") = py::none(),
               py::arg("tilt_after") = py::none(), py::arg("tilt_u") = 0.0),
      "feed_mm_s", &ReversalObservation::feed_mm_s, "F, WCS tool-tip feed, mm/s", "omega_rad_s",
      &ReversalObservation::omega_rad_s, "|omega| of the reversing axis, rad/s", "offset_mm",
      &ReversalObservation::offset_mm, "X0, mm", "step_mm", &ReversalObservation::step_mm,
      "step between the plateaus (sign ignored), mm", "step_u_mm", &ReversalObservation::step_u_mm,
      "its standard uncertainty, mm", "plateau_before_mm", &ReversalObservation::plateau_before_mm,
      "optional, mm", "plateau_after_mm", &ReversalObservation::plateau_after_mm, "optional, mm",
      "plateau_u_mm", &ReversalObservation::plateau_u_mm, "feed_u_rel",
      &ReversalObservation::feed_u_rel, "omega_u_rel", &ReversalObservation::omega_u_rel,
      "tilt_before", &ReversalObservation::tilt_before,
      "optional slope of the error along the line before the reversal, mm/mm", "tilt_after",
      &ReversalObservation::tilt_after, "optional, after it, mm/mm", "tilt_u",
      &ReversalObservation::tilt_u, "standard uncertainty of each tilt, mm/mm");
  readonly(py::class_<Estimate>(m, "Estimate", "A value with its standard uncertainty (k = 1)."),
           "value", &Estimate::value, "u", &Estimate::u)
      .def("__repr__",
           [](const Estimate& e) { return fmt::format("Estimate(value={}, u={})", e.value, e.u); });
  readonly(py::class_<ObservationFit>(m, "ObservationFit",
                                      "What one observation says (variances s^2, times s)."),
           "variance_s2", &ObservationFit::variance_s2, "sigma^2 from the step (shape-bracketed)",
           "variance_box_s2", &ObservationFit::variance_box_s2, "sigma^2 if one moving average",
           "variance_gauss_s2", &ObservationFit::variance_gauss_s2, "sigma^2 if Gaussian",
           "variance_plateau_s2", &ObservationFit::variance_plateau_s2,
           "sigma^2 from the plateaus, or None", "consistency_z", &ObservationFit::consistency_z,
           "|sigma^2(step) - sigma^2(plateaus)| over their combined uncertainty, or None",
           "warning", &ObservationFit::warning, "set when consistency_z > 3", "fir1_s",
           &ObservationFit::fir1_s, "equivalent single moving average T = sqrt(12 sigma^2)",
           "fir2_s", &ObservationFit::fir2_s, "two equal moving averages, T = sqrt(6 sigma^2) each",
           "accel_if_const_acc_mm_s2", &ObservationFit::accel_if_const_acc_mm_s2,
           "A = F / T if all of it were one const-acc stage", "tilt_lag", &ObservationFit::tilt_lag,
           "with tilts: their antisymmetric part oriented by after - before (> 0 for a lag), mm/mm",
           "tilt_common", &ObservationFit::tilt_common,
           "with tilts: (before + after)/2, a set-up or straightness tilt, mm/mm",
           "variance_symmetric_s2", &ObservationFit::variance_symmetric_s2,
           "with a lag chosen: sigma^2 - tau^2, else None");
  readonly(py::class_<LagFit>(
               m, "LagFit", "The lag term from the plateau tilts and the model choice (times s)."),
           "tests", &LagFit::tests, "tau3_s3", &LagFit::tau3_s3, "tau_s", &LagFit::tau_s,
           "tau when tau^3 > 2 u(tau^3), else None", "tau_upper95_s", &LagFit::tau_upper95_s, "z",
           &LagFit::z, "chi2_symmetric", &LagFit::chi2_symmetric, "chi2_lag", &LagFit::chi2_lag,
           "delta_chi2", &LagFit::delta_chi2, "p_symmetric", &LagFit::p_symmetric, "p_lag_fit",
           &LagFit::p_lag_fit, "delta_aic", &LagFit::delta_aic, "delta_bic", &LagFit::delta_bic,
           "lag_supported", &LagFit::lag_supported, "model", &LagFit::model,
           "symmetric, symmetric+lag or neither", "strength", &LagFit::strength,
           "none, weak, strong or decisive", "verdict", &LagFit::verdict);
  readonly(py::class_<FeedScaling>(m, "FeedScaling",
                                   "sigma^2 = sigma0^2 + b F^2 fitted over >= 2 feeds."),
           "sigma0_s2", &FeedScaling::sigma0_s2, "b_s2_per_mm2_s2", &FeedScaling::b_s2_per_mm2_s2,
           "b, s^4/mm^2", "accel_mm_s2", &FeedScaling::accel_mm_s2,
           "A = 1/sqrt(12 b) when b > 2 u(b), else None", "scales_with_feed",
           &FeedScaling::scales_with_feed, "chi2", &FeedScaling::chi2, "dof", &FeedScaling::dof,
           "verdict", &FeedScaling::verdict);
  readonly(py::class_<Identification>(m, "Identification",
                                      "fits (one per observation) and scaling (or None)."),
           "fits", &Identification::fits, "scaling", &Identification::scaling, "lag",
           &Identification::lag, "the lag term (with tilts), or None");
  m.def("lag_tilt", &lag_tilt, py::arg("omega_rad_s"), py::arg("tau_s"),
        py::arg("variance_sym_s2") = 0.0,
        "Tilt of the plateau before the reversal (mm/mm) that a lag tau adds for a positive rate.");
  m.def("step_box", &step_box, py::arg("feed_mm_s"), py::arg("omega_rad_s"), py::arg("t_s"),
        "Exact step 2 F |phi'(omega)| of one continuous moving average of T, mm.");
  m.def("step_gauss", &step_gauss, py::arg("feed_mm_s"), py::arg("omega_rad_s"),
        py::arg("variance_s2"), "Exact step of a Gaussian kernel of variance sigma^2, mm.");
  m.def(
      "identify", [](const std::vector<ReversalObservation>& obs) { return unwrap(identify(obs)); },
      py::arg("obs"),
      "Identify the effective smoothing from observations (as `rotsync identify`); raises "
      "rotsync.Error for an observation out of range or a step too large for any kernel.");
  mirror(m, sub,
         {"ReversalObservation", "Estimate", "ObservationFit", "FeedScaling", "LagFit",
          "Identification", "lag_tilt", "step_box", "step_gauss", "identify"});
}

}  // namespace rotsync::python
