#include "rotsync/smoothing/filter.hpp"

#include <fmt/format.h>

namespace rotsync::smoothing {

FilterConfig paper_filter() { return FilterConfig{}; }

FilterConfig moving_average_chain(const std::vector<double>& t_s, double cycle_s) {
  FilterConfig cfg;
  cfg.cycle_s = cycle_s;
  cfg.stages.clear();
  for (double t : t_s) cfg.stages.push_back(Stage{StageKind::MovingAverage, t});
  return cfg;
}

Result<void> validate(const FilterConfig& cfg) {
  if (!(cfg.cycle_s > 0.0 && cfg.cycle_s <= 0.1)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("cycle must be in (0, 0.1] s (got {} s)", cfg.cycle_s));
  }
  if (cfg.stages.empty() || cfg.stages.size() > 16) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("a filter chain needs 1 to 16 stages (got {})", cfg.stages.size()));
  }
  for (std::size_t i = 0; i < cfg.stages.size(); ++i) {
    const double t = cfg.stages[i].time_constant_s;
    if (!std::isfinite(t) || !(t > 0.0) || t > 10.0) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("filter time constant {} must be in (0, 10] s (got {} s)", i + 1, t));
    }
    if (t < cfg.cycle_s * (1.0 - 1e-9)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("filter time constant {} ({} s) is shorter than the cycle ({} s): "
                              "it must be >= the cycle",
                              i + 1, t, cfg.cycle_s));
    }
  }
  return {};
}

std::vector<int> taps(const FilterConfig& cfg) {
  std::vector<int> n;
  for (const Stage& s : cfg.stages) {
    n.push_back(std::max(1, static_cast<int>(std::lround(s.time_constant_s / cfg.cycle_s))));
  }
  return n;
}

std::vector<double> effective_time_constants(const FilterConfig& cfg) {
  std::vector<double> t;
  for (int n : taps(cfg)) t.push_back(n * cfg.cycle_s);
  return t;
}

int span_cycles(const FilterConfig& cfg) {
  int k = 0;
  for (int n : taps(cfg)) k += n - 1;
  return k;
}

std::vector<double> kernel(const FilterConfig& cfg) {
  std::vector<double> h{1.0};
  for (int n : taps(cfg)) {
    std::vector<double> out(h.size() + static_cast<std::size_t>(n) - 1, 0.0);
    for (std::size_t i = 0; i < h.size(); ++i) {
      for (int j = 0; j < n; ++j) out[i + static_cast<std::size_t>(j)] += h[i] / n;
    }
    h = std::move(out);
  }
  return h;
}

KernelMoments moments(const std::vector<double>& h, double cycle_s) {
  KernelMoments m;
  for (std::size_t k = 0; k < h.size(); ++k) m.mean_delay_s += h[k] * static_cast<double>(k) * cycle_s;
  for (std::size_t k = 0; k < h.size(); ++k) {
    const double d = static_cast<double>(k) * cycle_s - m.mean_delay_s;
    m.variance_s2 += h[k] * d * d;
  }
  return m;
}

}  // namespace rotsync::smoothing
