#include "rotsync/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "rotsync/limits.hpp"

namespace rotsync {
namespace {

using kinematics::Machine;

constexpr const char* k_axis_label[5] = {"X (axis 1)", "Y (axis 2)", "Z (axis 3)", "R1 (axis 4)",
                                         "R2 (axis 5)"};

Result<void> validate_chains(const SimConfig& cfg) {
  ROTSYNC_TRY(smoothing::validate(cfg.filter));
  for (std::size_t i = 0; i < 5; ++i) {
    if (!cfg.axis_filter[i]) continue;
    if (auto v = smoothing::validate(*cfg.axis_filter[i]); !v) {
      Error e = std::move(v).error();
      e.message = fmt::format("chain of axis {}: {}", k_axis_label[i], e.message);
      return Unexpected{std::move(e)};
    }
    if (std::abs(cfg.axis_filter[i]->cycle_s - cfg.filter.cycle_s) > 1e-15) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("chain of axis {}: cycle {} s differs from the cycle {} s of the "
                              "other axes; all axes share one cycle",
                              k_axis_label[i], cfg.axis_filter[i]->cycle_s, cfg.filter.cycle_s));
    }
  }
  if (cfg.scheme == smoothing::Scheme::Wcs &&
      (!(chain_of(cfg, 0) == chain_of(cfg, 1)) || !(chain_of(cfg, 0) == chain_of(cfg, 2)) ||
       !(chain_of(cfg, 3) == chain_of(cfg, 4)))) {
    return fail(ErrorCode::InvalidArgument,
                "under the WCS scheme X, Y and Z must share one chain and the two rotary axes "
                "another (the path length is filtered once for the tip, once for the "
                "orientation); give per-axis chains to 'linear' or 'rotary' as a group");
  }
  if (cfg.servo) ROTSYNC_TRY(servo::validate(*cfg.servo));
  if (cfg.before) ROTSYNC_TRY(interp::validate(*cfg.before));
  return {};
}

}  // namespace

Result<void> validate(const SimConfig& cfg) {
  ROTSYNC_TRY(validate_chains(cfg));
  if (!(cfg.extra_settle_s >= 0.0 && cfg.extra_settle_s <= 1e6)) {
    return fail_field(ErrorCode::InvalidArgument, "extra_settle_s",
                      fmt::format("extra_settle_s must be in [0, 1e6] s (got {})",
                                  cfg.extra_settle_s));
  }
  if (!(cfg.max_cycles >= 1.0 && cfg.max_cycles <= k_max_cycles)) {
    return fail_field(ErrorCode::InvalidArgument, "max_cycles",
                      fmt::format("max_cycles must be in [1, 1e12] (got {})", cfg.max_cycles));
  }
  return {};
}

const smoothing::FilterConfig& chain_of(const SimConfig& cfg, std::size_t axis) {
  return cfg.axis_filter[axis] ? *cfg.axis_filter[axis] : cfg.filter;
}

bool has_axis_chains(const SimConfig& cfg) {
  for (std::size_t i = 1; i < 5; ++i) {
    if (!(chain_of(cfg, i) == chain_of(cfg, 0))) return true;
  }
  return false;
}

Result<SimConfig> resolve_feed(const SimConfig& cfg, double feed_mm_s) {
  SimConfig out = cfg;
  auto f = smoothing::resolve_feed(cfg.filter, feed_mm_s);
  if (!f) return Unexpected{f.error()};
  out.filter = *f;
  for (std::size_t i = 0; i < 5; ++i) {
    if (!cfg.axis_filter[i]) continue;
    auto a = smoothing::resolve_feed(*cfg.axis_filter[i], feed_mm_s);
    if (!a) {
      Error e = std::move(a).error();
      e.message = fmt::format("chain of axis {}: {}", k_axis_label[i], e.message);
      return Unexpected{std::move(e)};
    }
    out.axis_filter[i] = *a;
  }
  return out;
}

const smoothing::FilterConfig& longest_chain(const SimConfig& cfg) {
  const smoothing::FilterConfig* best = &chain_of(cfg, 0);
  int span = smoothing::span_cycles(*best);
  for (std::size_t i = 1; i < 5; ++i) {
    const int s = smoothing::span_cycles(chain_of(cfg, i));
    if (s > span) span = s, best = &chain_of(cfg, i);
  }
  return *best;
}

}  // namespace rotsync
