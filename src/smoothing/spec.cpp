#include "rotsync/smoothing/spec.hpp"


#include <fmt/format.h>

namespace rotsync::smoothing {
namespace {

constexpr const char* k_allowed =
    "stages joined by '+': fir:T1,T2,... | exp:T | bell:T | const-acc:A | "
    "before:acc=A,jerk=J[,axis-limits=0|1] (T in s, A in mm/s^2, J in mm/s^3)";

Result<interp::FeedProfileConfig> parse_before(std::string_view body) {
  interp::FeedProfileConfig c;
  const std::string allowed = "before:acc=A,jerk=J[,axis-limits=0|1] (A mm/s^2, J mm/s^3)";
  for (std::string_view kv : split(body, ',')) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string_view::npos) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("'{}' is not key=value; allowed: {}", quote(kv), allowed));
    }
    auto v = parse_finite(kv.substr(eq + 1));
    if (!v) return Unexpected{v.error()};
    const std::string_view key = kv.substr(0, eq);
    if (key == "acc") c.accel_mm_s2 = *v;
    else if (key == "jerk") c.jerk_mm_s3 = *v;
    else if (key == "axis-limits" && (*v == 0.0 || *v == 1.0)) c.axis_limits = *v != 0.0;
    else {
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
    const std::size_t colon = part.find(':');
    if (colon == std::string_view::npos) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("'{}' has no ':'; allowed: {}", quote(part), k_allowed));
    }
    const std::string_view kind = part.substr(0, colon);
    const std::string_view body = part.substr(colon + 1);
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
    StageKind k{};
    if (kind == "fir") k = StageKind::MovingAverage;
    else if (kind == "exp") k = StageKind::Exponential;
    else if (kind == "bell") k = StageKind::Bell;
    else if (kind == "const-acc") k = StageKind::ConstAccel;
    else {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("unknown acc/dec family '{}'; allowed: {}", quote(kind), k_allowed));
    }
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
  cfg.stages = spec.stages.empty()
                   ? std::vector<Stage>{Stage{StageKind::MovingAverage, cycle_s}}  // identity
                   : spec.stages;
  ROTSYNC_TRY(validate(cfg));
  return cfg;
}

}  // namespace rotsync::smoothing
