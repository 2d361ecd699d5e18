#include "rotsync/analysis/identify.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string_view>

namespace rotsync::analysis {
namespace {

/// Root of an increasing f on [lo, hi] by bisection (f(lo) < 0 < f(hi) checked by caller).
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Q(dof/2, x/2): P(χ² with `dof` degrees of freedom >= x), by the recurrence
/// Q(a + 1, y) = Q(a, y) + y^a e^{−y} / Γ(a + 1) from Q(1/2, y) = erfc(√y) or Q(1, y) = e^{−y}.
double chi2_survival(double x, int dof) {
  if (dof <= 0) return 1.0;
  if (!(x > 0.0)) return 1.0;
  const double y = 0.5 * x;
  double a = dof % 2 == 1 ? 0.5 : 1.0;
  double q = dof % 2 == 1 ? std::erfc(std::sqrt(y)) : std::exp(-y);
  for (; a + 0.5 < 0.5 * dof; a += 1.0) q += std::exp(a * std::log(y) - y - std::lgamma(a + 1.0));
  return std::clamp(q, 0.0, 1.0);
}

/// (sin x − x cos x), by its series where the difference would cancel.
double sin_minus_xcos(double x) {
  if (std::abs(x) < 1e-2) {
    const double x2 = x * x;
    return x * x2 * (1.0 / 3.0 - x2 / 30.0 + x2 * x2 / 840.0);
  }
  return std::sin(x) - x * std::cos(x);
}

/// Fit of the lag term to the observations with tilts (fits[i] already filled).
Result<std::optional<LagFit>> fit_lag(const std::vector<ReversalObservation>& obs,
                                      std::vector<ObservationFit>& fits) {
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    if (obs[i].tilt_before) idx.push_back(i);
  }
  if (idx.empty()) return std::optional<LagFit>{};
  std::vector<double> y(idx.size()), u(idx.size()), w(idx.size()), v(idx.size());
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const ReversalObservation& o = obs[idx[k]];
    // Orientation: a lag tilts each plateau away from the other (before: the sign of
    // before − after), so the sign of after − before, from the plateaus or the signed step.
    const double dir = o.plateau_before_mm && o.plateau_after_mm
                           ? *o.plateau_after_mm - *o.plateau_before_mm
                           : o.step_mm;
    const double sign = dir < 0.0 ? -1.0 : 1.0;
    y[k] = -sign * 0.5 * (*o.tilt_before - *o.tilt_after);
    u[k] = o.tilt_u / std::sqrt(2.0);  // half the difference of two independent tilts
    w[k] = o.omega_rad_s;
    v[k] = fits[idx[k]].variance_s2.value;
    fits[idx[k]].tilt_lag = Estimate{y[k], u[k]};
    fits[idx[k]].tilt_common = Estimate{0.5 * (*o.tilt_before + *o.tilt_after), u[k]};
  }
  // y = τ³ a(τ) with a → ω³/3 for small ωτ: linear least squares in τ³ with a(τ) updated
  // from the previous τ (the correction is O((ωτ)²), so a few passes converge).
  double k3 = 0.0, uk = 0.0, tau = 0.0;
  std::vector<double> a(idx.size());
  for (int pass = 0; pass < 8; ++pass) {
    double S = 0.0, Sy = 0.0;
    for (std::size_t k = 0; k < idx.size(); ++k) {
      a[k] = tau > 0.0 ? lag_tilt(w[k], tau, std::max(v[k] - tau * tau, 0.0)) / (tau * tau * tau)
                       : w[k] * w[k] * w[k] / 3.0;
      S += a[k] * a[k] / (u[k] * u[k]);
      Sy += a[k] * y[k] / (u[k] * u[k]);
    }
    k3 = Sy / S;
    uk = 1.0 / std::sqrt(S);
    tau = k3 > 0.0 ? std::cbrt(k3) : 0.0;
  }
  LagFit L;
  L.tests = static_cast<int>(idx.size());
  L.tau3_s3 = {k3, uk};
  for (std::size_t k = 0; k < idx.size(); ++k) {
    L.chi2_symmetric += y[k] * y[k] / (u[k] * u[k]);
    L.chi2_lag += std::pow((y[k] - a[k] * k3) / u[k], 2);
  }
  L.z = k3 / uk;
  L.delta_chi2 = std::max(0.0, L.chi2_symmetric - L.chi2_lag);
  L.p_symmetric = chi2_survival(L.delta_chi2, 1);
  L.p_lag_fit = chi2_survival(L.chi2_lag, L.tests - 1);
  L.delta_aic = L.delta_chi2 - 2.0;
  L.delta_bic = L.delta_chi2 - std::log(2.0 * L.tests);
  L.tau_upper95_s = std::cbrt(std::max(k3, 0.0) + 1.645 * uk);
  if (k3 > 2.0 * uk) L.tau_s = Estimate{tau, uk / (3.0 * tau * tau)};
  for (double x : {k3, uk, L.chi2_symmetric, L.chi2_lag, L.z, L.tau_upper95_s}) {
    if (!std::isfinite(x)) {
      return fail(ErrorCode::NotFinite,
                  "the lag fit is not finite for these tilts and "
                  "uncertainties (too far apart)");
    }
  }
  const double z = std::sqrt(L.delta_chi2);
  L.strength = z >= 5.0 ? "decisive" : z >= 3.0 ? "strong" : z >= 2.0 ? "weak" : "none";
  L.lag_supported = k3 > 0.0 && z >= 3.0;
  const std::string stats = fmt::format("Δχ² = {:.3g}, p = {:.2g}, ΔAIC = {:.3g}", L.delta_chi2,
                                        L.p_symmetric, L.delta_aic);
  if (L.lag_supported) {
    L.model = "symmetric+lag";
    L.verdict = fmt::format(
        "the plateau tilts show a first-order lag ({} evidence, {}): tau = {:.4g} ± {:.2g} ms "
        "(kappa3 = 2 tau^3)",
        L.strength, stats, L.tau_s->value * 1e3, L.tau_s->u * 1e3);
    if (L.p_lag_fit < 1e-3) {
      L.verdict += fmt::format(
          "; but one tau does not fit every test (chi2 = {:.3g}, {} dof, "
          "p = {:.2g}): another asymmetry",
          L.chi2_lag, L.tests - 1, L.p_lag_fit);
    }
    for (std::size_t k = 0; k < idx.size(); ++k) {
      ObservationFit& f = fits[idx[k]];
      const double vs = f.variance_s2.value - tau * tau;
      const double us = std::hypot(f.variance_s2.u, 2.0 * tau * L.tau_s->u);
      f.variance_symmetric_s2 = Estimate{vs, us};
      if (vs < -3.0 * us) {
        const std::string wl = fmt::format(
            "the lag alone (tau^2 = {:.4g} ms^2) has more variance than the step shows "
            "({:.4g} ± {:.2g} ms^2): tilts and step are not those of one lag plus a symmetric "
            "kernel",
            tau * tau * 1e6, f.variance_s2.value * 1e6, f.variance_s2.u * 1e6);
        f.warning = f.warning.empty() ? wl : f.warning + "; " + wl;
      }
    }
  } else if (k3 < 0.0 && z >= 3.0) {
    L.model = "neither";
    L.verdict = fmt::format(
        "the plateaus tilt the opposite way to a lag ({}): neither a symmetric kernel nor a "
        "lag; check the signs (a lag tilts each plateau away from the other: the tilt before "
        "the reversal has the sign of before − after; without plateaus the step's sign, "
        "after − before, orients them)",
        stats);
  } else {
    L.model = "symmetric";
    L.verdict = fmt::format(
        "no {}evidence for a lag in the plateau tilts ({}): the symmetric model suffices; "
        "tau < {:.3g} ms (95 %)",
        L.strength == "weak" ? "conclusive " : "", stats, L.tau_upper95_s * 1e3);
  }
  return std::optional<LagFit>{L};
}

}  // namespace

double lag_tilt(double w, double tau, double var_sym) {
  const double x = w * tau;
  return std::exp(-0.5 * var_sym * w * w) * sin_minus_xcos(x) / (1.0 + x * x);
}

double step_box(double F, double w, double T) {
  // φ = sin x / x, x = ωT/2; |φ'(ω)| = (T/2)(sin x − x cos x)/x².
  const double x = 0.5 * w * T;
  if (std::abs(x) < 1e-4) return 2.0 * F * (T * T / 12.0) * w;
  return 2.0 * F * 0.5 * T * (std::sin(x) - x * std::cos(x)) / (x * x);
}

double step_gauss(double F, double w, double var) {
  return 2.0 * F * var * w * std::exp(-0.5 * var * w * w);
}

namespace {

/// The ranges in which every quantity of a test's fit (rates, kernels, their products) stays
/// finite; errors name the test (`which`).
Result<void> check_observation(const ReversalObservation& o, const std::string& which) {
  auto bad = [&](const std::string& what, std::string field = {}) {
    return fail_field(ErrorCode::InvalidArgument, std::move(field), which + ": " + what);
  };
  // Ranges in which every quantity below (rates, kernels, their products) stays finite.
  if (!(o.feed_mm_s >= 1e-5 && o.feed_mm_s <= 1e5)) {
    return bad(std::isfinite(o.feed_mm_s)
                   ? fmt::format("feed_mm_s must be in [1e-5, 1e5] mm/s (got {})", o.feed_mm_s)
                   : std::string("feed_mm_s must be in [1e-5, 1e5] mm/s (got a value beyond the "
                                 "range of a double)"));
  }
  if (!(o.omega_rad_s >= 1e-9 && o.omega_rad_s <= 1e3)) {
    return bad(std::isfinite(o.omega_rad_s)
                   ? fmt::format("omega_rad_s must be in [1e-9, 1e3] rad/s (got {})", o.omega_rad_s)
                   : std::string("omega_rad_s must be in [1e-9, 1e3] rad/s (got a value beyond "
                                 "the range of a double)"));
  }
  if (!(std::abs(o.offset_mm) <= 1e5)) {
    return bad(fmt::format("offset_mm must be in [-1e5, 1e5] mm (got {})", o.offset_mm));
  }
  const double step = std::abs(o.step_mm);
  if (!(step >= 1e-12 && step <= 1e3)) {
    return bad(fmt::format("|step_mm| must be in [1e-12, 1e3] mm (got {})", o.step_mm));
  }
  for (double u : {o.step_u_mm, o.plateau_u_mm, o.feed_u_rel, o.omega_u_rel}) {
    if (!(u >= 0.0 && u <= 1e3))
      return bad(fmt::format("uncertainties must be in [0, 1e3] (got {})", u));
  }
  if (o.tilt_before.has_value() != o.tilt_after.has_value()) {
    return bad("give both tilts (before and after the reversal) or neither");
  }
  if (o.tilt_before) {
    for (double t : {*o.tilt_before, *o.tilt_after}) {
      if (!(std::abs(t) <= 1.0))
        return bad(fmt::format("tilts must be in [-1, 1] mm/mm (got {})", t), "tilts");
    }
    if (!(o.tilt_u > 0.0 && o.tilt_u <= 1.0)) {
      return bad(fmt::format("tilt_u must be in (0, 1] mm/mm with tilts (got {})", o.tilt_u),
                 "tilt_u");
    }
  }
  for (const auto& p : {o.plateau_before_mm, o.plateau_after_mm}) {
    if (p && !(std::abs(*p) <= 1e3)) {
      return bad(fmt::format("plateaus must be in [-1e3, 1e3] mm (got {})", *p));
    }
  }
  return {};
}

/// Feed scaling: weighted least squares of σ² = σ0² + b F² over the tests' fits; none for
/// fewer than two distinct feeds or an ill-conditioned fit (not NaN).
std::optional<FeedScaling> feed_scaling(const std::vector<ReversalObservation>& obs,
                                        const std::vector<ObservationFit>& fits) {
  std::vector<double> feeds;
  for (const auto& o : obs) feeds.push_back(o.feed_mm_s);
  std::sort(feeds.begin(), feeds.end());
  const bool distinct = feeds.back() > feeds.front() * (1.0 + 1e-6);
  if (obs.size() >= 2 && distinct) {
    const int n = static_cast<int>(obs.size());
    Eigen::MatrixXd A(n, 2);
    Eigen::VectorXd y(n);
    for (int i = 0; i < n; ++i) {
      const double u = std::max(fits[static_cast<std::size_t>(i)].variance_s2.u, 1e-300);
      const double F = obs[static_cast<std::size_t>(i)].feed_mm_s;
      A(i, 0) = 1.0 / u;
      A(i, 1) = F * F / u;
      y(i) = fits[static_cast<std::size_t>(i)].variance_s2.value / u;
    }
    const Eigen::Matrix2d N = A.transpose() * A;
    const Eigen::Matrix2d C = N.inverse();  // covariance of [σ0², b]
    const Eigen::Vector2d p = C * (A.transpose() * y);
    FeedScaling s;
    s.sigma0_s2 = {p(0), std::sqrt(C(0, 0))};
    s.b_s2_per_mm2_s2 = {p(1), std::sqrt(C(1, 1))};
    s.chi2 = (A * p - y).squaredNorm();
    s.dof = n - 2;
    if (!(std::isfinite(p(0)) && std::isfinite(p(1)) && std::isfinite(s.sigma0_s2.u) &&
          std::isfinite(s.b_s2_per_mm2_s2.u) && std::isfinite(s.chi2))) {
      // An ill-conditioned fit (feeds or uncertainties too far apart): no scaling, not NaN.
      return std::nullopt;
    }
    s.scales_with_feed = p(1) > 2.0 * s.b_s2_per_mm2_s2.u;
    if (s.scales_with_feed) {
      const double acc = 1.0 / std::sqrt(12.0 * p(1));
      s.accel_mm_s2 = Estimate{acc, 0.5 * acc * s.b_s2_per_mm2_s2.u / p(1)};
      s.verdict = fmt::format(
          "the smoothing grows with the feed: consistent with a constant-acceleration stage of "
          "A = {:.0f} ± {:.0f} mm/s² (T = F/A) plus a fixed part of variance {:.3g} ± {:.2g} s²",
          acc, s.accel_mm_s2->u, p(0), s.sigma0_s2.u);
    } else {
      s.verdict = fmt::format(
          "no significant growth with the feed (b = {:.3g} ± {:.2g} s⁴/mm²): consistent with "
          "fixed time constants",
          p(1), s.b_s2_per_mm2_s2.u);
    }
    return s;
  }
  return std::nullopt;
}

}  // namespace

Result<Identification> identify(const std::vector<ReversalObservation>& obs) {
  if (obs.empty()) return fail(ErrorCode::InvalidArgument, "identify needs at least one test");
  Identification out;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const ReversalObservation& o = obs[i];
    const std::string which = fmt::format("test {} (F {:g} mm/min)", i + 1, o.feed_mm_s * 60.0);
    ROTSYNC_TRY(check_observation(o, which));
    const double step = std::abs(o.step_mm);
    const double F = o.feed_mm_s, w = o.omega_rad_s;
    // The kernel parameter p in [0, hi] whose step_of(F, w, p) is `step` (the step increases
    // with p up to hi), or an error if even hi gives less ("a step ... larger than any `kernel`").
    auto invert = [&](auto step_of, double hi, std::string_view kernel) -> Result<double> {
      if (step >= step_of(F, w, hi)) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("{}: a step of {:g} mm is larger than any {} (max {:g} mm)", which,
                                step, kernel, step_of(F, w, hi)));
      }
      return bisect([&](double p) { return step_of(F, w, p) - step; }, 0.0, hi);
    };
    // Box: step_box increases with T up to x = ωT/2 ≈ 2.08 (max of (sin x − x cos x)/x).
    const auto t_box =
        invert(step_box, 2.0 * 2.0815 / w, "moving average can give at this feed and rate");
    if (!t_box) return Unexpected{t_box.error()};
    // Gaussian: increasing in σ² up to σ²ω² = 1.
    const auto v_gauss_r = invert(step_gauss, 1.0 / (w * w), "Gaussian kernel can give");
    if (!v_gauss_r) return Unexpected{v_gauss_r.error()};
    const double v_gauss = *v_gauss_r;
    ObservationFit fit;
    fit.variance_box_s2 = *t_box * *t_box / 12.0;
    fit.variance_gauss_s2 = v_gauss;
    const double v = 0.5 * (fit.variance_box_s2 + v_gauss);
    // σ² ∝ step / (F ω) to first order.
    const double rel2 =
        std::pow(o.step_u_mm / step, 2) + std::pow(o.feed_u_rel, 2) + std::pow(o.omega_u_rel, 2);
    const double u_model = std::abs(fit.variance_box_s2 - v_gauss) / 2.0 / std::sqrt(3.0);
    fit.variance_s2 = {v, std::sqrt(rel2 * v * v + u_model * u_model)};
    const double rel_v = fit.variance_s2.u / v;
    fit.fir1_s = {std::sqrt(12.0 * v), 0.5 * rel_v * std::sqrt(12.0 * v)};
    fit.fir2_s = {std::sqrt(6.0 * v), 0.5 * rel_v * std::sqrt(6.0 * v)};
    const double a = F / fit.fir1_s.value;
    fit.accel_if_const_acc_mm_s2 = {
        a, a * std::sqrt(0.25 * rel_v * rel_v + o.feed_u_rel * o.feed_u_rel)};
    if (o.plateau_before_mm && o.plateau_after_mm) {
      // (b + a)/2 = X0(φ − 1), φ ≈ 1 − σ²ω²/2.
      const double m = 0.5 * (*o.plateau_before_mm + *o.plateau_after_mm);
      const double d = o.offset_mm * w * w;
      if (std::abs(d) > 0.0) {
        // −2m/(X0ω²) = σ² − μ4ω²/12: the fourth moment, bracketed as for the step
        // (μ4 = c σ⁴, c in [1.8, 3]), corrects it and enters its uncertainty.
        const double v2 = -2.0 * m / d;
        const double vp = v2 * (1.0 + 2.4 * v2 * w * w / 12.0);
        const double u_mod = 0.6 * v2 * v2 * w * w / 12.0 / std::sqrt(3.0);
        const double up = std::sqrt(std::pow(2.0 * (o.plateau_u_mm / std::sqrt(2.0)) / d, 2) +
                                    vp * vp * 4.0 * o.omega_u_rel * o.omega_u_rel + u_mod * u_mod);
        fit.variance_plateau_s2 = Estimate{vp, up};
        // Cross-check: one symmetric kernel gives both; beyond 3 standard uncertainties the
        // inputs do not describe one (X0, the plateau windows, or a lag's asymmetry).
        const double diff = std::abs(fit.variance_s2.value - vp);
        const double uc = std::hypot(fit.variance_s2.u, up);
        fit.consistency_z = uc > 0.0 ? diff / uc : (diff > 1e-12 * std::abs(v) ? 1e300 : 0.0);
        if (*fit.consistency_z > 3.0) {
          fit.warning = fmt::format(
              "sigma^2 from the step ({:.4g} ± {:.2g} ms^2) and from the plateaus ({:.4g} ± {:.2g} "
              "ms^2) "
              "differ by {} standard uncertainties: the inputs are not those of one kernel "
              "symmetric "
              "about its mean (check X0 and the plateaus, or a first-order lag)",
              fit.variance_s2.value * 1e6, fit.variance_s2.u * 1e6, vp * 1e6, up * 1e6,
              *fit.consistency_z > 1e6 ? std::string("more than 1e6")
                                       : fmt::format("{:.1f}", *fit.consistency_z));
        }
      }
    }
    for (double x :
         {fit.variance_s2.value, fit.variance_s2.u, fit.fir1_s.value, fit.fir1_s.u, fit.fir2_s.u,
          fit.accel_if_const_acc_mm_s2.value, fit.accel_if_const_acc_mm_s2.u}) {
      if (!std::isfinite(x)) {
        return fail(ErrorCode::NotFinite,
                    which +
                        ": the fit is not finite for these values (step, feed and rate "
                        "too far apart)");
      }
    }
    if (fit.variance_plateau_s2 && !(std::isfinite(fit.variance_plateau_s2->value) &&
                                     std::isfinite(fit.variance_plateau_s2->u))) {
      fit.variance_plateau_s2.reset();
    }
    out.fits.push_back(fit);
  }
  auto lag = fit_lag(obs, out.fits);
  if (!lag) return Unexpected{lag.error()};
  out.lag = *lag;
  out.scaling = feed_scaling(obs, out.fits);
  return out;
}

double fitted_tilt_u(double tilt_before, double tilt_after, double se_before, double se_after,
                     double tilt_u) {
  const double se = std::max(se_before, se_after);
  const double model = 1e-4 * std::max(std::abs(tilt_before), std::abs(tilt_after));
  return std::max(std::hypot(se, tilt_u, model), 1e-12);
}

}  // namespace rotsync::analysis
