#include "rotsync/report/tradeoff_report.hpp"

#include <algorithm>
#include <array>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "axis_loads_json.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/types.hpp"
#include "rotsync/version.hpp"

namespace rotsync::report {
namespace {

bool planned(const analysis::TradeoffPoint& p) { return p.scheme == smoothing::Scheme::Planned; }

std::string fir_text(const std::vector<double>& t) {
  std::string s;
  for (double v : t) {
    if (!s.empty()) s += ';';
    s += fmt::format("{:g}", v);
  }
  return s;
}

/// What a point is, in a few words ("mcs x0.5", "wcs", "planned 0.01 mm/0.1 deg").
std::string label(const analysis::TradeoffPoint& p) {
  switch (p.scheme) {
    case smoothing::Scheme::Mcs: return fmt::format("mcs x{:g}", p.filter_scale);
    case smoothing::Scheme::Wcs: return "wcs";
    default:
      return fmt::format("planned {:g} mm/{:g} deg", p.tolerance_mm,
                         rad_to_deg(p.rotary_tolerance_rad));
  }
}

}  // namespace

double worst_load_ratio(const analysis::TradeoffPoint& p) {
  double w = 0.0;
  for (const auto& a : p.loads.axis) w = std::max(w, a.worst_ratio());
  return w;
}

std::string tradeoff_json(const TradeoffReport& r) {
  nlohmann::json j;
  j["kind"] = "tradeoff";
  j["rotsync_version"] = std::string(k_version);
  j["machine"] = r.machine;
  j["cycle_s"] = r.filter.cycle_s;
  j["fir_s"] = smoothing::effective_time_constants(r.filter);
  if (r.test) {
    j["test"] = {{"kind", "reversal"},
                 {"axis", std::string(1, r.test->axis)},
                 {"feed_mm_per_min", r.test->feed_mm_min},
                 {"x0_mm", r.test->offset_mm},
                 {"y_start_mm", r.test->y_start()},
                 {"length_mm", r.test->length_mm},
                 {"peak_deg", r.test->peak_deg},
                 {"blocks_per_half", r.test->blocks_per_half}};
  }
  if (!r.program.empty()) j["program"] = r.program;
  j["time_note"] =
      "settled_time_s: from the start until every commanded axis is at rest at the end of the "
      "path (motion time plus the smoothing's delay); the Pareto front is over the feasible "
      "runs (every axis within its limits), errors below 1 nm counted as 0";
  nlohmann::json runs = nlohmann::json::array();
  for (const auto& p : r.points) {
    nlohmann::json o;
    o["scheme"] = std::string(to_string(p.scheme));
    o["filter_scale"] = planned(p) ? nlohmann::json(nullptr) : nlohmann::json(p.filter_scale);
    o["fir_s"] = planned(p) ? nlohmann::json(nullptr) : nlohmann::json(p.time_constants_s);
    o["tolerance_mm"] = planned(p) ? nlohmann::json(p.tolerance_mm) : nlohmann::json(nullptr);
    o["rotary_tolerance_deg"] =
        planned(p) ? nlohmann::json(rad_to_deg(p.rotary_tolerance_rad)) : nlohmann::json(nullptr);
    o["motion_time_s"] = p.motion_time_s;
    o["settled_time_s"] = p.settled_time_s;
    o["max_abs_contour_error_mm"] = p.max_abs_error_mm;
    o["feasible"] = p.feasible;
    o["pareto"] = p.pareto;
    o["worst_axis_load_ratio"] = worst_load_ratio(p);
    o["violations"] = p.loads.violations;
    o["axis_loads"] = detail::axis_loads_json(p.loads);
    if (p.plan) o["planned"] = detail::plan_stats_json(*p.plan);
    runs.push_back(std::move(o));
  }
  j["runs"] = std::move(runs);
  return j.dump(2) + "\n";
}

std::string tradeoff_csv(const TradeoffReport& r) {
  std::string s =
      "scheme,filter_scale,fir_s,tolerance_mm,rotary_tolerance_deg,motion_time_s,"
      "settled_time_s,max_abs_contour_error_mm,feasible,pareto,worst_axis_load_ratio\n";
  for (const auto& p : r.points) {
    const bool pl = planned(p);
    s += fmt::format("{},{},{},{},{},{:.6f},{:.6f},{:.9g},{},{},{:.6g}\n", to_string(p.scheme),
                     pl ? "" : fmt::format("{:g}", p.filter_scale),
                     pl ? "" : fir_text(p.time_constants_s),
                     pl ? fmt::format("{:g}", p.tolerance_mm) : "",
                     pl ? fmt::format("{:g}", rad_to_deg(p.rotary_tolerance_rad)) : "",
                     p.motion_time_s, p.settled_time_s, p.max_abs_error_mm, p.feasible ? 1 : 0,
                     p.pareto ? 1 : 0, worst_load_ratio(p));
  }
  return s;
}

std::string tradeoff_table(const TradeoffReport& r) {
  std::string s = fmt::format("{:<26} {:>10} {:>10} {:>12} {:>9} {:>10} {}\n", "run", "motion s",
                              "settled s", "max|e| mm", "feasible", "load/lim", "front");
  for (const auto& p : r.points) {
    s += fmt::format("{:<26} {:>10.4f} {:>10.4f} {:>12.6f} {:>9} {:>10.3g} {}\n", label(p),
                     p.motion_time_s, p.settled_time_s, p.max_abs_error_mm,
                     p.feasible ? "yes" : "no", worst_load_ratio(p), p.pareto ? "*" : "");
  }
  return s;
}

Result<void> write_tradeoff_figure(const TradeoffReport& r, const std::filesystem::path& base) {
  Curve mcs{"mcs (T x scale)", {}, {}, "○", true, {}};
  Curve wcs{"wcs (ideal)", {}, {}, "△", false, {}};
  Curve plan{"planned", {}, {}, "+", false, {}};
  Curve bad{"infeasible", {}, {}, "×", false, {}};
  std::vector<const analysis::TradeoffPoint*> front;
  double lo = 1e300, hi = -1e300;
  for (const auto& p : r.points) {
    Curve& c = !p.feasible ? bad : p.scheme == smoothing::Scheme::Mcs ? mcs
               : p.scheme == smoothing::Scheme::Wcs                 ? wcs
                                                                    : plan;
    c.x.push_back(p.settled_time_s);
    c.y.push_back(p.max_abs_error_mm * 1000.0);
    c.point_labels.push_back(
        p.scheme == smoothing::Scheme::Mcs   ? fmt::format("x{:g}", p.filter_scale)
        : p.scheme == smoothing::Scheme::Wcs ? std::string("wcs")
                                             : fmt::format("{:g} mm/{:g}°", p.tolerance_mm,
                                                           rad_to_deg(p.rotary_tolerance_rad)));
    lo = std::min(lo, p.settled_time_s);
    hi = std::max(hi, p.settled_time_s);
    if (p.pareto) front.push_back(&p);
  }
  std::sort(front.begin(), front.end(), [](const auto* a, const auto* b) {
    return a->settled_time_s < b->settled_time_s;
  });
  Curve pf{"Pareto front", {}, {}, "●", true, {}};
  for (const auto* p : front) {
    pf.x.push_back(p->settled_time_s);
    pf.y.push_back(p->max_abs_error_mm * 1000.0);
  }
  Panel panel;
  panel.title = r.test ? fmt::format("reversal test of {} at F{:g} on {}", r.test->axis,
                                     r.test->feed_mm_min, r.machine)
                       : fmt::format("{} on {}", r.program, r.machine);
  panel.x_label = "settled time (s)";
  panel.y_label = "max |contour error| (µm)";
  if (hi >= lo) {  // room for the points at the ends and their labels
    const double pad = std::max(0.08 * (hi - lo), 1e-3);
    panel.x_range = std::array<double, 2>{lo - pad, hi + 2.0 * pad};
  }
  for (Curve* c : {&pf, &mcs, &wcs, &plan, &bad}) {
    if (!c->x.empty()) panel.curves.push_back(*c);
  }
  Figure fig;
  fig.panels.push_back(std::move(panel));
  fig.width_px = 1200;
  fig.height_px = 620;
  return write_figure(fig, base);
}

}  // namespace rotsync::report
