#include "rotsync/analysis/surface.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <fmt/format.h>

#include "rotsync/limits.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::analysis {
namespace {

/// Convex hull (Andrew's monotone chain) of points sorted by x then z.
std::vector<std::pair<double, double>> hull(std::vector<std::pair<double, double>> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
  };
  std::vector<std::pair<double, double>> h(2 * p.size());
  std::size_t k = 0;
  for (const auto& q : p) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], q) <= 0) --k;
    h[k++] = q;
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

std::optional<Line2> fit_line(const std::vector<double>& x, const std::vector<double>& z) {
  const std::size_t n = x.size();
  if (n < 2) return std::nullopt;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  const double mz = std::accumulate(z.begin(), z.end(), 0.0) / static_cast<double>(n);
  double sxx = 0.0, sxz = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxz += (x[i] - mx) * (z[i] - mz);
  }
  if (!(sxx > 0.0)) return std::nullopt;
  const double a = sxz / sxx;
  return Line2{a, mz - a * mx};
}

double straightness_least_squares(const std::vector<double>& x, const std::vector<double>& z) {
  const auto l = fit_line(x, z);
  if (!l) return 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = z[i] - l->at(x[i]);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  return hi - lo;
}

MinimumZone straightness_minimum_zone(const std::vector<double>& x, const std::vector<double>& z) {
  std::vector<std::pair<double, double>> p;
  for (std::size_t i = 0; i < x.size(); ++i) p.emplace_back(x[i], z[i]);
  const auto h = hull(p);
  auto width = [&](double a) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& q : h) {
      const double r = q.second - a * q.first;
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    return hi - lo;
  };
  MinimumZone best{std::numeric_limits<double>::infinity(), 0.0};
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[(i + 1) % h.size()];
    if (b.first == a.first) continue;  // vertical edge: not a candidate slope
    const double s = (b.second - a.second) / (b.first - a.first);
    const double w = width(s);
    if (w < best.width_mm) best = {w, s};
  }
  if (!std::isfinite(best.width_mm)) best = {width(0.0), 0.0};
  return best;
}

Result<void> validate(const StepOptions& opt) {
  if (!(opt.transition_mm >= 0.0 && opt.transition_mm <= k_max_transition_mm)) {
    return fail_field(ErrorCode::InvalidArgument, "transition_mm",
                      fmt::format("transition_mm must be in [0, {:g}] mm (got {})",
                                  k_max_transition_mm, opt.transition_mm));
  }
  if (opt.outlier_mad_k && !(*opt.outlier_mad_k >= k_min_mad_k && *opt.outlier_mad_k <= k_max_mad_k)) {
    return fail_field(ErrorCode::InvalidArgument, "outlier_mad_k",
                      fmt::format("outlier factor K of mad:K must be in [{:g}, {:g}] (got {})",
                                  k_min_mad_k, k_max_mad_k, *opt.outlier_mad_k));
  }
  return {};
}

Result<ProfileResult> analyze_profile(const Profile& p, const StepOptions& opt) {
  if (p.x_mm.size() < 3) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("profile at line {} has {} points; at least 3 are needed", p.source_line,
                            p.x_mm.size()));
  }
  if (std::all_of(p.x_mm.begin(), p.x_mm.end(), [&](double x) { return x == p.x_mm.front(); })) {
    // No line through it: straightness and step are undefined (fuzz_surface found this).
    return fail(ErrorCode::InvalidArgument,
                fmt::format("profile at line {} has all its {} points at x = {} mm; a profile "
                            "needs at least 2 distinct x",
                            p.source_line, p.x_mm.size(), p.x_mm.front()));
  }
  ROTSYNC_TRY(validate(opt));
  ProfileResult r;
  r.y_mm = p.y_mm;
  r.invalid_points = p.invalid_points;
  r.blank_points = p.blank_points;
  const auto [mn, mx] = std::minmax_element(p.x_mm.begin(), p.x_mm.end());
  r.reversal_x_mm = opt.reversal_x_mm ? *opt.reversal_x_mm : 0.5 * (*mn + *mx);
  const double lo_edge = r.reversal_x_mm - 0.5 * opt.transition_mm;
  const double hi_edge = r.reversal_x_mm + 0.5 * opt.transition_mm;
  // side: -1 left, +1 right, 0 transition zone.
  const std::size_t n = p.x_mm.size();
  std::vector<int> side(n);
  for (std::size_t i = 0; i < n; ++i) side[i] = p.x_mm[i] < lo_edge ? -1 : p.x_mm[i] > hi_edge ? 1 : 0;
  std::vector<char> keep(n, 1);
  auto fit_side = [&](int s) {
    std::vector<double> xs, zs;
    for (std::size_t i = 0; i < n; ++i) {
      if (keep[i] && side[i] == s) {
        xs.push_back(p.x_mm[i]);
        zs.push_back(p.z_mm[i]);
      }
    }
    return fit_line(xs, zs);
  };
  r.left = fit_side(-1);
  r.right = fit_side(1);
  if (opt.outlier_mad_k) {
    double zscale = 1.0;
    for (double z : p.z_mm) zscale = std::max(zscale, std::abs(z));
    for (int iter = 0; iter < 100 && r.left && r.right; ++iter) {
      // Residuals of every point outside the transition zone to the current lines; the
      // median and MAD of the kept ones; the new kept set: all within the limit (a point
      // rejected on a line biased by the outliers comes back once the line is not).
      std::vector<double> res(n, 0.0), kept_res;
      for (std::size_t i = 0; i < n; ++i) {
        if (side[i] == 0) continue;
        res[i] = p.z_mm[i] - (side[i] < 0 ? r.left : r.right)->at(p.x_mm[i]);
        if (keep[i]) kept_res.push_back(res[i]);
      }
      auto median = [](std::vector<double> v) {
        const std::size_t h = v.size() / 2;
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
        double m = v[h];
        if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
        return m;
      };
      const double med = median(kept_res);
      for (double& v : kept_res) v = std::abs(v - med);
      // Rounding floor: a noise-free profile has MAD ~ 1e-16 of its heights.
      const double limit = std::max(*opt.outlier_mad_k * 1.4826 * median(kept_res), 1e-12 * zscale);
      std::vector<char> next(n, 1);
      for (std::size_t i = 0; i < n; ++i) next[i] = side[i] == 0 || std::abs(res[i] - med) <= limit;
      if (next == keep) break;
      const std::vector<char> prev = keep;
      keep = next;
      r.left = fit_side(-1);
      r.right = fit_side(1);
      if (!r.left || !r.right) {  // too few left on a side: keep the last set that fitted
        keep = prev;
        r.left = fit_side(-1);
        r.right = fit_side(1);
        break;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!keep[i]) r.outlier_x_mm.push_back(p.x_mm[i]);
    }
  }
  std::vector<double> xk, zk;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep[i]) {
      xk.push_back(p.x_mm[i]);
      zk.push_back(p.z_mm[i]);
    }
  }
  r.points = xk.size();
  r.straightness_ls_mm = straightness_least_squares(xk, zk);
  r.straightness_mz_mm = straightness_minimum_zone(xk, zk).width_mm;
  if (r.left && r.right) {
    r.step_mm = r.right->at(r.reversal_x_mm) - r.left->at(r.reversal_x_mm);
  } else {
    r.note = fmt::format("fewer than 2 distinct points on a side of x = {:.3f} mm outside the "
                         "transition zone of {:.3f} mm",
                         r.reversal_x_mm, opt.transition_mm);
  }
  return r;
}

}  // namespace rotsync::analysis
