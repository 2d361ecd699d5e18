#include "rotsync/report/paper_figures.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace rotsync::report {

Result<FilterResponse> filter_response(const smoothing::FilterConfig& cfg) {
  ROTSYNC_TRY(smoothing::validate(cfg));
  const std::vector<double> h = smoothing::kernel(cfg);
  if (h.size() > 1'000'000) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("the filter's kernel has {} cycles, more than 1e6 to draw", h.size()));
  }
  FilterResponse r;
  const double dt = cfg.cycle_s;
  smoothing::FilterChain<1> chain(cfg);  // the filter of the simulation, streaming
  chain.reset({0.0});
  for (std::size_t k = 0; k <= h.size(); ++k) {
    r.t_s.push_back(static_cast<double>(k) * dt);
    r.kernel_per_s.push_back(k < h.size() ? h[k] / dt : 0.0);
    r.step.push_back(chain.step({1.0})[0]);
  }
  return r;
}

Result<PathSpeed> path_speed(const Table& t) {
  const char* need[] = {"t_s", "s_ref_mm", "tip_x_mm", "tip_y_mm", "tip_z_mm"};
  for (const char* n : need) {
    if (!t.column(n)) return fail(ErrorCode::Parse, fmt::format("time series without a '{}' column", n));
  }
  PathSpeed p;
  p.t_s = *t.column("t_s");
  p.reference_mm_min = derivative(p.t_s, *t.column("s_ref_mm"));
  const auto vx = derivative(p.t_s, *t.column("tip_x_mm"));
  const auto vy = derivative(p.t_s, *t.column("tip_y_mm"));
  const auto vz = derivative(p.t_s, *t.column("tip_z_mm"));
  p.tip_mm_min.resize(p.t_s.size());
  for (std::size_t i = 0; i < p.t_s.size(); ++i) {
    p.reference_mm_min[i] *= 60.0;
    p.tip_mm_min[i] = 60.0 * std::sqrt(vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
  }
  return p;
}

std::optional<std::array<double, 2>> transition_window(const Table& t) {
  const auto* ts = t.column("t_s");
  if (!ts || ts->size() < 3) return std::nullopt;
  double t0 = INFINITY, t1 = -INFINITY;
  for (const std::string& name : t.names) {
    if (name.find("_cmd_") == std::string::npos || !name.ends_with("_deg")) continue;
    const auto v = derivative(*ts, *t.column(name));
    double peak = 0.0;
    for (double x : v) peak = std::max(peak, std::abs(x));
    if (!(peak > 1e-9)) continue;  // at rest
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (std::abs(v[i]) > 0.01 * peak) t0 = std::min(t0, (*ts)[i]), t1 = std::max(t1, (*ts)[i]);
    }
  }
  if (!(t1 >= t0)) return std::nullopt;
  const double pad = 0.5 * std::max(t1 - t0, 2.0 * ((*ts)[1] - (*ts)[0]));
  return std::array<double, 2>{std::max(ts->front(), t0 - pad), std::min(ts->back(), t1 + pad)};
}

}  // namespace rotsync::report
