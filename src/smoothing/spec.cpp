#include "rotsync/smoothing/spec.hpp"

#include <fmt/format.h>

#include <optional>

#include "rotsync/named.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::smoothing {
namespace {

constexpr const char* k_allowed =
    "stages joined by '+': fir:T1,T2,... | exp:T | bell:T | const-acc:A | "
    "before:acc=A,jerk=J[,axis-limits=0|1] (T in s, A in mm/s^2, J in mm/s^3)";

/// The families of filter stages by their word in a spec.
constexpr Named<StageKind> k_families[] = {{StageKind::MovingAverage, "fir"},
                                           {StageKind::Exponential, "exp"},
                                           {StageKind::Bell, "bell"},
                                           {StageKind::ConstAccel, "const-acc"}};

Result<interp::FeedProfileConfig> parse_before(std::string_view body) {
  interp::FeedProfileConfig c;
  const std::string allowed = "before:acc=A,jerk=J[,axis-limits=0|1] (A mm/s^2, J mm/s^3)";
  for (std::string_view kv : split(body, ',')) {
    const auto pair = split_key_value(kv, allowed);
    if (!pair) return Unexpected{pair.error()};
    const auto [key, value] = *pair;
    auto v = parse_finite(value);
    if (!v) return Unexpected{v.error()};
    if (key == "acc") {
      c.accel_mm_s2 = *v;
    } else if (key == "jerk") {
      c.jerk_mm_s3 = *v;
    } else if (key == "axis-limits" && (*v == 0.0 || *v == 1.0)) {
      c.axis_limits = *v != 0.0;
    } else {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("unknown key or value '{}'; allowed: {}", quote(kv), allowed));
    }
  }
  ROTSYNC_TRY(interp::validate(c));
  return c;
}

}  // namespace

Result<AccDecSpec> parse_accdec(std::string_view text) {
  AccDecSpec spec;
  for (std::string_view part : split(text, '+')) {
    const auto stage = split_once(part, ':');
    if (!stage) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("'{}' has no ':'; allowed: {}", quote(part), k_allowed));
    }
    const auto [kind, body] = *stage;
    if (kind == "before") {
      if (spec.before) return fail(ErrorCode::InvalidArgument, "'before:' given twice");
      auto b = parse_before(body);
      if (!b) return Unexpected{b.error()};
      spec.before = *b;
      continue;
    }
    auto values = parse_numbers(body);
    if (!values) {
      Error e = std::move(values).error();
      e.message += fmt::format(" (in '{}'); allowed: {}", quote(part), k_allowed);
      return Unexpected{std::move(e)};
    }
    const std::optional<StageKind> family = parse_named(k_families, kind);
    if (!family) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("unknown acc/dec family '{}'; allowed: {}", quote(kind), k_allowed));
    }
    const StageKind k = *family;
    for (double v : *values) {
      if (spec.stages.size() >= 16) {
        return fail(ErrorCode::InvalidArgument, "more than 16 filter stages");
      }
      spec.stages.push_back(k == StageKind::ConstAccel ? Stage{k, 0.0, v} : Stage{k, v});
    }
  }
  return spec;
}

Result<FilterConfig> accdec_filter(const AccDecSpec& spec, double cycle_s) {
  FilterConfig cfg;
  cfg.cycle_s = cycle_s;
  // No stage: one moving average of one cycle, the identity.
  cfg.stages = spec.stages.empty() ? std::vector<Stage>{Stage{StageKind::MovingAverage, cycle_s}}
                                   : spec.stages;
  ROTSYNC_TRY(validate(cfg));
  return cfg;
}

}  // namespace rotsync::smoothing
