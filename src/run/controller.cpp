#include "rotsync/run/controller.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <string>
#include <utility>

#include "rotsync/interp/planner.hpp"
#include "rotsync/servo/spec.hpp"
#include "rotsync/smoothing/spec.hpp"

namespace rotsync::run {
namespace {

/// `e` as an error about the setting `field` (its own field cleared).
Error about(std::string field, Error e) {
  e.field = std::move(field);
  return e;
}

/// "C=exp:0.03" -> axis indices and the text after '='. Besides the machine's axis letters,
/// "linear" names X, Y, Z and "rotary" both rotary axes.
Result<std::pair<std::vector<std::size_t>, std::string>> split_axis(const std::string& field,
                                                                    const std::string& text,
                                                                    const kinematics::Machine& m) {
  const auto names = m.axis_names();
  const std::size_t eq = text.find('=');
  std::string list;
  for (const auto& n : names) list += n + ", ";
  list += "linear, rotary";
  if (eq == std::string::npos) {
    return fail_field(ErrorCode::InvalidArgument, field,
                      fmt::format("'{}' must be AXIS=..., AXIS one of {}", text, list));
  }
  const std::string ax = text.substr(0, eq);
  const std::string rest = text.substr(eq + 1);
  if (ax == "linear") return std::pair{std::vector<std::size_t>{0, 1, 2}, rest};
  if (ax == "rotary") return std::pair{std::vector<std::size_t>{3, 4}, rest};
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == ax) return std::pair{std::vector<std::size_t>{i}, rest};
  }
  return fail_field(
      ErrorCode::InvalidArgument, field,
      fmt::format("axis '{}' is not an axis of machine {}; allowed: {}", ax, m.name, list));
}

/// The planner's own ranges, each tolerance checked alone to name its setting.
Result<void> resolve_planner(const ControllerSpec& spec, SimConfig& sim) {
  sim.planner.tolerance_mm = spec.tolerance_mm;
  sim.planner.rotary_tolerance_rad =
      deg_to_rad_stated(spec.rotary_tolerance_deg, interp::k_max_rotary_tolerance_rad);
  interp::PlannerConfig tip;
  tip.tolerance_mm = spec.tolerance_mm;
  if (auto v = interp::validate(tip); !v) return Unexpected{about("tolerance_mm", v.error())};
  interp::PlannerConfig rotary;
  rotary.rotary_tolerance_rad = sim.planner.rotary_tolerance_rad;
  if (auto v = interp::validate(rotary); !v) {
    return Unexpected{about("rotary_tolerance_deg", v.error())};
  }
  return {};
}

Result<void> resolve_axis_chains(const ControllerSpec& spec, const kinematics::Machine& m,
                                 SimConfig& sim) {
  for (std::size_t k = 0; k < spec.axis_accdec.size(); ++k) {
    const std::string field = fmt::format("axis_accdec[{}]", k);
    auto ax = split_axis("axis_accdec", spec.axis_accdec[k], m);
    if (!ax) return Unexpected{ax.error()};
    auto parsed = smoothing::parse_accdec(ax->second);
    if (!parsed) return Unexpected{about(field, parsed.error())};
    if (parsed->before) {
      return fail_field(
          ErrorCode::InvalidArgument, field,
          "'before:' acts on the path, not on one axis: give it in the shared chain (accdec)");
    }
    if (parsed->stages.empty()) {
      return fail_field(ErrorCode::InvalidArgument, field, "no filter stage");
    }
    auto c = smoothing::accdec_filter(*parsed, sim.filter.cycle_s);
    if (!c) return Unexpected{about(field, c.error())};
    for (std::size_t i : ax->first) sim.axis_filter[i] = *c;
  }
  return {};
}

Result<void> resolve_servos(const ControllerSpec& spec, const kinematics::Machine& m,
                            SimConfig& sim) {
  if (spec.servo.empty() && spec.axis_servo.empty()) return {};
  sim.servo = servo::ServoConfig{};
  if (!spec.servo.empty()) {
    servo::AxisServo all;
    if (auto r = servo::parse_servo(spec.servo, all); !r) {
      return Unexpected{about("servo", r.error())};
    }
    sim.servo->axes.fill(all);
  }
  for (std::size_t k = 0; k < spec.axis_servo.size(); ++k) {
    const std::string field = fmt::format("axis_servo[{}]", k);
    auto ax = split_axis("axis_servo", spec.axis_servo[k], m);
    if (!ax) return Unexpected{ax.error()};
    for (std::size_t i : ax->first) {
      if (auto r = servo::parse_servo(ax->second, sim.servo->axes[i]); !r) {
        return Unexpected{about(field, r.error())};
      }
    }
  }
  if (auto v = servo::validate(*sim.servo); !v) {
    return Unexpected{about(spec.servo.empty() ? "axis_servo" : "servo", v.error())};
  }
  return {};
}

}  // namespace

Result<smoothing::FilterConfig> resolve_filter(const ControllerSpec& spec) {
  if (!spec.accdec.empty()) {
    auto parsed = smoothing::parse_accdec(spec.accdec);
    if (!parsed) return Unexpected{about("accdec", parsed.error())};
    auto cfg = smoothing::accdec_filter(*parsed, spec.cycle_s);
    if (!cfg) {
      if (cfg.error().field == "cycle_s") return Unexpected{cfg.error()};
      return Unexpected{about("accdec", cfg.error())};
    }
    return *cfg;
  }
  smoothing::FilterConfig cfg = smoothing::moving_average_chain(spec.fir_s, spec.cycle_s);
  if (auto v = smoothing::validate(cfg); !v) {
    if (v.error().field == "cycle_s") return Unexpected{v.error()};
    return Unexpected{about("fir_s", v.error())};
  }
  return cfg;
}

Result<SimConfig> resolve_sim_config(const ControllerSpec& spec, const kinematics::Machine& m) {
  SimConfig sim;
  auto f = resolve_filter(spec);
  if (!f) return Unexpected{f.error()};
  sim.filter = *f;
  sim.max_cycles = spec.max_cycles;
  ROTSYNC_TRY(resolve_planner(spec, sim));
  if (!spec.accdec.empty()) sim.before = smoothing::parse_accdec(spec.accdec)->before;  // parsed
  ROTSYNC_TRY(resolve_axis_chains(spec, m, sim));
  ROTSYNC_TRY(resolve_servos(spec, m, sim));
  ROTSYNC_TRY(validate(sim));
  return sim;
}

std::string describe(const ControllerSpec& spec) {
  std::string d =
      spec.accdec.empty() ? fmt::format("fir:{}", fmt::join(spec.fir_s, ",")) : spec.accdec;
  for (const auto& a : spec.axis_accdec) d += "; " + a;
  if (!spec.servo.empty()) d += "; servo " + spec.servo;
  for (const auto& a : spec.axis_servo) d += "; servo " + a;
  return d;
}

Result<kinematics::IkOptions> resolve_ik(const std::string& branch, double pole_tol_deg) {
  auto b = kinematics::parse_branch(branch);
  if (!b) return Unexpected{b.error()};
  kinematics::IkOptions ik;
  ik.branch = *b;
  ik.pole_tol_rad = deg_to_rad_stated(pole_tol_deg, kinematics::k_max_pole_tol_rad);
  ROTSYNC_TRY(kinematics::validate(ik));
  return ik;
}

double deg_to_rad_stated(double deg, double max_rad) {
  const double rad = deg_to_rad(deg);
  const double stated = std::stod(fmt::format("{:.4g}", rad_to_deg(max_rad)));
  return rad > max_rad && deg <= stated ? max_rad : rad;
}

}  // namespace rotsync::run
