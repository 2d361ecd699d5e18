#include "rotsync/report/wire_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>

namespace rotsync::report {
namespace {

using nlohmann::json;

/// A double as JSON: a number (nlohmann writes the shortest text that reads back exactly),
/// or the text of a value JSON has no number for.
json number(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
}

double number_of(const json& j) {
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
    throw json::type_error::create(302, "not a number: " + s, &j);
  }
  return j.get<double>();
}

/// Writes the fields a `visit` names.
struct Out {
  json j = json::object();
  void operator()(const char* k, const double& v) { j[k] = number(v); }
  void operator()(const char* k, const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(number(x));
    j[k] = std::move(a);
  }
  template <class T>
  void operator()(const char* k, const std::optional<T>& v) {
    if (!v) {
      j[k] = nullptr;
      return;
    }
    Out o;
    o("v", *v);
    j[k] = std::move(o.j["v"]);
  }
  template <class T>
  void operator()(const char* k, const T& v) {
    if constexpr (std::is_enum_v<T>) {
      j[k] = static_cast<int>(v);
    } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string> ||
                         std::is_same_v<T, std::vector<std::string>>) {
      j[k] = v;
    } else {
      j[k] = wire(v);
    }
  }
  template <class T>
  static json wire(const T& v);
};

/// Reads them back.
struct In {
  const json& j;
  void operator()(const char* k, double& v) const { v = number_of(j.at(k)); }
  void operator()(const char* k, std::vector<double>& v) const {
    v.clear();
    for (const auto& x : j.at(k)) v.push_back(number_of(x));
  }
  template <class T>
  void operator()(const char* k, std::optional<T>& v) const {
    if (j.at(k).is_null()) {
      v.reset();
      return;
    }
    const json box = {{"v", j.at(k)}};
    T x{};
    In{box}("v", x);
    v = std::move(x);
  }
  template <class T>
  void operator()(const char* k, T& v) const {
    if constexpr (std::is_enum_v<T>) {
      v = static_cast<T>(j.at(k).get<int>());
    } else if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, std::string> ||
                         std::is_same_v<T, std::vector<std::string>>) {
      v = j.at(k).get<T>();
    } else {
      read(j.at(k), v);
    }
  }
  template <class T>
  static void read(const json& j, T& v);
};

// Every field of each type, once: what is written is what is read.
template <class V>
void visit(V& v, analysis::Peak& p) {
  v("value", p.value), v("t_s", p.t_s), v("line", p.line);
}
template <class V>
void visit(V& v, analysis::AxisLoad& a) {
  v("name", a.name), v("rotary", a.rotary), v("velocity", a.velocity), v("accel", a.accel);
  v("jerk", a.jerk), v("min_pos", a.min_pos), v("max_pos", a.max_pos);
  v("min_pos_line", a.min_pos_line), v("max_pos_line", a.max_pos_line);
  v("limit_velocity", a.limit_velocity), v("limit_accel", a.limit_accel);
  v("limit_jerk", a.limit_jerk), v("velocity_exceeded", a.velocity_exceeded);
  v("accel_exceeded", a.accel_exceeded), v("jerk_exceeded", a.jerk_exceeded);
  v("travel_exceeded", a.travel_exceeded);
}
template <class V>
void visit(V& v, analysis::LimitExceedance& e) {
  v("axis", e.axis), v("quantity", e.quantity), v("value", e.value), v("limit", e.limit);
  v("t_s", e.t_s), v("line", e.line), v("rapid", e.rapid);
}
template <class V>
void visit(V& v, analysis::AxisLoads& l) {
  for (std::size_t i = 0; i < l.axis.size(); ++i)
    v(("axis" + std::to_string(i)).c_str(), l.axis[i]);
  v("cycle_s", l.cycle_s), v("violations", l.violations);
  v("exceedances", l.exceedances), v("nonfinite_samples", l.nonfinite_samples);
}
template <class V>
void visit(V& v, analysis::ReversalPrediction& p) {
  v("plateau_before_mm", p.plateau_before_mm), v("plateau_after_mm", p.plateau_after_mm);
  v("step_mm", p.step_mm);
}
template <class V>
void visit(V& v, interp::PlanStats& p) {
  v("tolerance_mm", p.tolerance_mm), v("rotary_tolerance_rad", p.rotary_tolerance_rad);
  v("max_tip_deviation_mm", p.max_tip_deviation_mm);
  v("max_orientation_deviation_rad", p.max_orientation_deviation_rad);
  v("jerk_window_s", p.jerk_window_s), v("nodes", p.nodes), v("repairs", p.repairs);
  v("verified", p.verified);
}
template <class V>
void visit(V& v, analysis::ReversalSummary& s) {
  v("omega_rad_s", s.omega_rad_s), v("max_abs_error_mm", s.max_abs_error_mm);
  v("max_abs_error_t_s", s.max_abs_error_t_s), v("plateau_before_mm", s.plateau_before_mm);
  v("plateau_after_mm", s.plateau_after_mm), v("step_mm", s.step_mm);
  v("plateau_before_spread_mm", s.plateau_before_spread_mm);
  v("plateau_after_spread_mm", s.plateau_after_spread_mm);
  v("plateau_before_tilt", s.plateau_before_tilt), v("plateau_after_tilt", s.plateau_after_tilt);
  v("plateau_before_tilt_u", s.plateau_before_tilt_u);
  v("plateau_after_tilt_u", s.plateau_after_tilt_u), v("plateau_note", s.plateau_note);
  v("predicted", s.predicted), v("prediction_note", s.prediction_note);
  v("max_abs_error_act_mm", s.max_abs_error_act_mm);
  v("plateau_before_act_mm", s.plateau_before_act_mm);
  v("plateau_after_act_mm", s.plateau_after_act_mm), v("step_act_mm", s.step_act_mm);
  v("motion_time_s", s.motion_time_s), v("plan", s.plan);
}
template <class V>
void visit(V& v, analysis::TradeoffPoint& p) {
  v("scheme", p.scheme), v("filter_scale", p.filter_scale);
  v("time_constants_s", p.time_constants_s), v("tolerance_mm", p.tolerance_mm);
  v("rotary_tolerance_rad", p.rotary_tolerance_rad), v("motion_time_s", p.motion_time_s);
  v("settled_time_s", p.settled_time_s), v("max_abs_error_mm", p.max_abs_error_mm);
  v("loads", p.loads), v("feasible", p.feasible), v("plan", p.plan), v("pareto", p.pareto);
}

template <class T>
json Out::wire(const T& v) {
  if constexpr (std::is_same_v<T, std::vector<analysis::LimitExceedance>>) {
    json a = json::array();
    for (const auto& e : v) a.push_back(wire(e));
    return a;
  } else {
    Out o;
    visit(o, const_cast<T&>(v));  // visit names the fields; Out only reads them
    return std::move(o.j);
  }
}

template <class T>
void In::read(const json& j, T& v) {
  if constexpr (std::is_same_v<T, std::vector<analysis::LimitExceedance>>) {
    v.clear();
    for (const auto& e : j) read(e, v.emplace_back());
  } else {
    In in{j};
    visit(in, v);
  }
}

template <class T>
Result<T> from_wire(const json& j, const char* what) {
  T v{};
  try {
    In::read(j, v);
  } catch (const json::exception& e) {
    return fail(ErrorCode::Parse, fmt::format("{} as JSON: {}", what, e.what()));
  }
  return v;
}

}  // namespace

json wire_json(const analysis::ReversalSummary& s) { return Out::wire(s); }
json wire_json(const analysis::AxisLoads& l) { return Out::wire(l); }
json wire_json(const analysis::TradeoffPoint& p) { return Out::wire(p); }

Result<analysis::ReversalSummary> reversal_summary_from_wire(const json& j) {
  return from_wire<analysis::ReversalSummary>(j, "a reversal summary");
}
Result<analysis::AxisLoads> axis_loads_from_wire(const json& j) {
  return from_wire<analysis::AxisLoads>(j, "axis loads");
}
Result<analysis::TradeoffPoint> tradeoff_point_from_wire(const json& j) {
  return from_wire<analysis::TradeoffPoint>(j, "a trade-off point");
}

}  // namespace rotsync::report
