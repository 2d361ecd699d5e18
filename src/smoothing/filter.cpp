#include "rotsync/smoothing/filter.hpp"

#include <algorithm>
#include <numbers>

#include <fmt/format.h>

#include "rotsync/limits.hpp"

namespace rotsync::smoothing {

const char* to_string(StageKind k) noexcept {
  switch (k) {
    case StageKind::MovingAverage: return "fir";
    case StageKind::Exponential: return "exp";
    case StageKind::Bell: return "bell";
    case StageKind::ConstAccel: return "const-acc";
  }
  return "?";
}

FilterConfig paper_filter() { return FilterConfig{}; }

FilterConfig moving_average_chain(const std::vector<double>& t_s, double cycle_s) {
  FilterConfig cfg;
  cfg.cycle_s = cycle_s;
  cfg.stages.clear();
  for (double t : t_s) cfg.stages.push_back(Stage{StageKind::MovingAverage, t});
  return cfg;
}

namespace {

Result<void> check_time_constant(std::size_t i, double t, double cycle_s) {
  if (!std::isfinite(t) || !(t > 0.0) || t > 10.0) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("filter time constant {} must be in (0, 10] s (got {} s)", i + 1, t));
  }
  if (t < cycle_s * (1.0 - 1e-9)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("filter time constant {} ({} s) is shorter than the cycle ({} s): "
                            "it must be >= the cycle",
                            i + 1, t, cycle_s));
  }
  return {};
}

/// Taps of the chain in floating point, before any is allocated (one rule for sizes):
/// round(T/Δt) per FIR stage, the truncated length of an exponential stage; a const-acc
/// stage counts once `resolve_feed` has set its time constant (`resolved`).
Result<void> check_taps(const FilterConfig& cfg, bool resolved) {
  double n = 0.0;
  for (const Stage& s : cfg.stages) {
    if (s.kind == StageKind::ConstAccel && !resolved) {
      n += 1.0;
      continue;
    }
    const double t = s.time_constant_s;
    n += s.kind == StageKind::Exponential ? std::ceil(std::log(1e9) * t / cfg.cycle_s) + 1.0
                                          : std::max(1.0, std::round(t / cfg.cycle_s));
  }
  return check_size("cycle_s",
                    fmt::format("the filter chain at a cycle of {:g} s", cfg.cycle_s), n,
                    k_max_filter_taps, "taps");
}

}  // namespace

Result<void> validate(const FilterConfig& cfg) {
  if (!(cfg.cycle_s >= k_min_cycle_s && cfg.cycle_s <= 0.1)) {
    return fail_field(ErrorCode::InvalidArgument, "cycle_s",
                      fmt::format("cycle_s must be in [{:g}, 0.1] s (got {} s)", k_min_cycle_s,
                                  cfg.cycle_s));
  }
  if (cfg.stages.empty() || cfg.stages.size() > 16) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("a filter chain needs 1 to 16 stages (got {})", cfg.stages.size()));
  }
  for (std::size_t i = 0; i < cfg.stages.size(); ++i) {
    const Stage& st = cfg.stages[i];
    if (st.kind == StageKind::ConstAccel) {
      if (!std::isfinite(st.accel_mm_s2) || !(st.accel_mm_s2 >= 1e-6) || st.accel_mm_s2 > 1e8) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("filter stage {}: const-acc acceleration must be in [1e-6, 1e8] "
                                "mm/s² (got {})",
                                i + 1, st.accel_mm_s2));
      }
      continue;
    }
    ROTSYNC_TRY(check_time_constant(i, st.time_constant_s, cfg.cycle_s));
  }
  ROTSYNC_TRY(check_taps(cfg, false));
  return {};
}

bool depends_on_feed(const FilterConfig& cfg) noexcept {
  return std::any_of(cfg.stages.begin(), cfg.stages.end(),
                     [](const Stage& s) { return s.kind == StageKind::ConstAccel; });
}

bool is_symmetric(const FilterConfig& cfg) noexcept {
  return std::none_of(cfg.stages.begin(), cfg.stages.end(),
                      [](const Stage& s) { return s.kind == StageKind::Exponential; });
}

Result<FilterConfig> resolve_feed(const FilterConfig& cfg, double feed_mm_s) {
  FilterConfig out = cfg;
  for (std::size_t i = 0; i < out.stages.size(); ++i) {
    Stage& st = out.stages[i];
    if (st.kind != StageKind::ConstAccel) continue;
    const double t = feed_mm_s / st.accel_mm_s2;
    if (!std::isfinite(t) || t < cfg.cycle_s * (1.0 - 1e-9) || t > 10.0) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("filter stage {}: const-acc time constant F/A = {:.6g} mm/s / {:g} "
                              "mm/s² = {:.6g} s must be in [cycle {:g} s, 10 s]",
                              i + 1, feed_mm_s, st.accel_mm_s2, t, cfg.cycle_s));
    }
    st.time_constant_s = t;
  }
  ROTSYNC_TRY(check_taps(out, true));
  return out;
}

int exponential_length(double t_s, double cycle_s) {
  return static_cast<int>(std::ceil(std::log(1e9) * t_s / cycle_s)) + 1;
}

std::vector<int> taps(const FilterConfig& cfg) {
  std::vector<int> n;
  for (const Stage& s : cfg.stages) {
    if (s.kind == StageKind::Exponential) {
      n.push_back(exponential_length(s.time_constant_s, cfg.cycle_s));
    } else {
      n.push_back(std::max(1, static_cast<int>(std::lround(s.time_constant_s / cfg.cycle_s))));
    }
  }
  return n;
}

std::vector<double> effective_time_constants(const FilterConfig& cfg) {
  std::vector<double> t;
  const std::vector<int> n = taps(cfg);
  for (std::size_t i = 0; i < n.size(); ++i) {
    t.push_back(cfg.stages[i].kind == StageKind::Exponential ? cfg.stages[i].time_constant_s
                                                              : n[i] * cfg.cycle_s);
  }
  return t;
}

int span_cycles(const FilterConfig& cfg) {
  int k = 0;
  for (int n : taps(cfg)) k += n - 1;
  return k;
}

namespace {

/// Kernel of one stage, weight per cycle of delay.
std::vector<double> stage_kernel(const Stage& st, int n, double dt) {
  std::vector<double> h(static_cast<std::size_t>(n));
  switch (st.kind) {
    case StageKind::MovingAverage:
    case StageKind::ConstAccel:
      std::fill(h.begin(), h.end(), 1.0 / n);
      break;
    case StageKind::Bell:
      h = FilterChain<1>::bell_kernel(n);
      break;
    case StageKind::Exponential: {
      // Impulse response of y[k] = a y[k-1] + b0 x[k] + b1 x[k-1].
      const double T = st.time_constant_s;
      const double a = std::exp(-dt / T);
      const double g = (T / dt) * -std::expm1(-dt / T);
      const double b0 = 1.0 - g, b1 = g - a;
      h[0] = b0;
      double w = b0 * a + b1;
      for (int k = 1; k < n; ++k, w *= a) h[static_cast<std::size_t>(k)] = w;
      break;
    }
  }
  return h;
}

}  // namespace

std::vector<double> kernel(const FilterConfig& cfg) {
  std::vector<double> h{1.0};
  const std::vector<int> n = taps(cfg);
  for (std::size_t s = 0; s < n.size(); ++s) {
    const std::vector<double> g = stage_kernel(cfg.stages[s], n[s], cfg.cycle_s);
    std::vector<double> out(h.size() + g.size() - 1, 0.0);
    for (std::size_t i = 0; i < h.size(); ++i) {
      for (std::size_t j = 0; j < g.size(); ++j) out[i + j] += h[i] * g[j];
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

KernelMoments stage_moments(const Stage& st, double dt) {
  KernelMoments m;
  if (st.kind == StageKind::Exponential) {
    m.mean_delay_s = st.time_constant_s;
    m.variance_s2 = st.time_constant_s * st.time_constant_s + dt * dt / 6.0;
    return m;
  }
  const double n = std::max(1.0, static_cast<double>(std::lround(st.time_constant_s / dt)));
  m.mean_delay_s = 0.5 * (n - 1.0) * dt;
  m.variance_s2 = (n * n - 1.0) / 12.0 * dt * dt;
  if (st.kind == StageKind::Bell && n > 1.0) {
    const double x = std::numbers::pi / n;
    m.variance_s2 -= std::cos(x) / (2.0 * std::sin(x) * std::sin(x)) * dt * dt;
  }
  return m;
}

KernelMoments chain_moments(const FilterConfig& cfg) {
  KernelMoments m;
  for (const Stage& st : cfg.stages) {
    const KernelMoments s = stage_moments(st, cfg.cycle_s);
    m.mean_delay_s += s.mean_delay_s;
    m.variance_s2 += s.variance_s2;
  }
  return m;
}

}  // namespace rotsync::smoothing
