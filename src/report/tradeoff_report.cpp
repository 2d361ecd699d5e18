#include "rotsync/report/tradeoff_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>

#include "json_text.hpp"
#include "rotsync/report/axis_loads_json.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/types.hpp"
#include "rotsync/version.hpp"
#include "tradeoff_detail.hpp"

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
  return point_words(p, "mcs x{:g}", "planned {:g} mm/{:g} deg");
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
    o["axis_loads"] = axis_loads_json(p.loads);
    if (p.plan) o["planned"] = plan_stats_json(*p.plan);
    runs.push_back(std::move(o));
  }
  j["runs"] = std::move(runs);
  return detail::json_text(j, 2) + "\n";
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

std::string point_words(const analysis::TradeoffPoint& p, std::string_view mcs,
                        std::string_view planned) {
  switch (p.scheme) {
    case smoothing::Scheme::Mcs:
      return fmt::format(fmt::runtime(mcs), p.filter_scale);
    case smoothing::Scheme::Wcs:
      return "wcs";
    default:
      return fmt::format(fmt::runtime(planned), p.tolerance_mm, rad_to_deg(p.rotary_tolerance_rad));
  }
}

Result<void> write_tradeoff_figure(const TradeoffReport& r, const std::filesystem::path& base) {
  return write_figure(detail::tradeoff_figure(detail::tradeoff_rows(r)), base);
}

namespace detail {
namespace {

std::string point_label(const analysis::TradeoffPoint& p) {
  return point_words(p, "x{:g}", "{:g} mm/{:g}°");
}

/// The drawing groups, in drawing order: the front first (the HTML's first colour).
enum class Group { Front, Mcs, Wcs, Planned, Infeasible };

Group group_of(const TradeoffRow& r) {
  if (!r.feasible) return Group::Infeasible;
  if (r.scheme == "mcs") return Group::Mcs;
  if (r.scheme == "wcs") return Group::Wcs;
  return Group::Planned;
}

/// The error drawn, µm: below the numerical floor (1 nm) it is 0, as the front counts it.
double drawn_um(const TradeoffRow& r) {
  return r.max_abs_contour_error_mm < analysis::k_tradeoff_error_floor_mm
             ? 0.0
             : r.max_abs_contour_error_mm * 1000.0;
}

/// The groups' curves (x settled time s, y max |e| µm); the front sorted by time.
std::vector<Curve> tradeoff_curves(const TradeoffRows& t) {
  std::vector<Curve> c{
      Curve{"Pareto front", {}, {}, "●", true, {}}, Curve{"mcs (T x scale)", {}, {}, "○", true, {}},
      Curve{"wcs (ideal)", {}, {}, "△", false, {}}, Curve{"planned", {}, {}, "+", false, {}},
      Curve{"infeasible", {}, {}, "×", false, {}}};
  std::vector<const TradeoffRow*> front;
  for (const auto& r : t.rows) {
    Curve& g = c[static_cast<std::size_t>(group_of(r))];
    g.x.push_back(r.settled_time_s);
    g.y.push_back(drawn_um(r));
    g.point_labels.push_back(r.point_label);
    if (r.pareto) front.push_back(&r);
  }
  std::stable_sort(front.begin(), front.end(), [](const auto* a, const auto* b) {
    return a->settled_time_s < b->settled_time_s;
  });
  for (const auto* r : front) {
    c[0].x.push_back(r->settled_time_s);
    c[0].y.push_back(drawn_um(*r));
  }
  std::erase_if(c, [](const Curve& g) { return g.x.empty(); });
  return c;
}

/// The first field of a tradeoff.json run that is missing or of the wrong type, as
/// "runs[i].key: expected …"; empty if the run has every field it is drawn from.
std::string bad_field(const nlohmann::json& run, std::size_t i) {
  if (!run.is_object()) return fmt::format("runs[{}]: expected an object", i);
  const auto need = [&](const char* key, bool ok, const char* what) {
    return ok ? std::string() : fmt::format("runs[{}].{}: expected {}", i, key, what);
  };
  const auto number = [&](const char* key) {
    return need(key, run.contains(key) && run[key].is_number(), "a number");
  };
  const auto boolean = [&](const char* key) {
    return need(key, run.contains(key) && run[key].is_boolean(), "true or false");
  };
  const std::string scheme = run.contains("scheme") && run["scheme"].is_string()
                                 ? run["scheme"].get<std::string>()
                                 : std::string();
  std::vector<std::string> e{
      need("scheme", scheme == "mcs" || scheme == "wcs" || scheme == "planned",
           "mcs, wcs or planned"),
      number("motion_time_s"),
      number("settled_time_s"),
      number("max_abs_contour_error_mm"),
      number("worst_axis_load_ratio"),
      boolean("feasible"),
      boolean("pareto")};
  if (scheme == "planned") {
    e.push_back(number("tolerance_mm"));
    e.push_back(number("rotary_tolerance_deg"));
  } else {
    e.push_back(number("filter_scale"));
  }
  for (auto& m : e) {
    if (!m.empty()) return m;
  }
  return {};
}

}  // namespace

TradeoffRows tradeoff_rows(const TradeoffReport& r) {
  TradeoffRows t;
  t.title = r.test ? fmt::format("reversal test of {} at F{:g} on {}", r.test->axis,
                                 r.test->feed_mm_min, r.machine)
                   : fmt::format("{} on {}", r.program, r.machine);
  for (const auto& p : r.points) {
    t.rows.push_back(TradeoffRow{std::string(to_string(p.scheme)), label(p), point_label(p),
                                 p.motion_time_s, p.settled_time_s, p.max_abs_error_mm,
                                 worst_load_ratio(p), p.feasible, p.pareto});
  }
  return t;
}

Result<TradeoffRows> tradeoff_rows(const nlohmann::json& j, const std::string& file) {
  if (!j.is_object() || j.value("kind", std::string()) != "tradeoff" || !j.contains("runs") ||
      !j["runs"].is_array()) {
    return fail(ErrorCode::Parse,
                fmt::format("{}: expected a trade-off (an object with \"kind\": \"tradeoff\" and "
                            "\"runs\")",
                            file));
  }
  TradeoffRows t;
  const std::string machine = j.value("machine", std::string("?"));
  if (j.contains("test") && j["test"].is_object()) {
    const auto& test = j["test"];
    t.title =
        fmt::format("reversal test of {} at F{:g} on {}", test.value("axis", std::string("C")),
                    test.value("feed_mm_per_min", 0.0), machine);
  } else {
    t.title = fmt::format("{} on {}", j.value("program", std::string("program")), machine);
  }
  for (std::size_t i = 0; i < j["runs"].size(); ++i) {
    const auto& run = j["runs"][i];
    if (const std::string e = bad_field(run, i); !e.empty()) {
      return fail(ErrorCode::Parse, fmt::format("{}: {}", file, e));
    }
    analysis::TradeoffPoint p;  // the labels from the run's own parameters
    const std::string scheme = run["scheme"].get<std::string>();
    p.scheme = scheme == "mcs"   ? smoothing::Scheme::Mcs
               : scheme == "wcs" ? smoothing::Scheme::Wcs
                                 : smoothing::Scheme::Planned;
    if (p.scheme == smoothing::Scheme::Planned) {
      p.tolerance_mm = run["tolerance_mm"].get<double>();
      p.rotary_tolerance_rad = deg_to_rad(run["rotary_tolerance_deg"].get<double>());
    } else {
      p.filter_scale = run["filter_scale"].get<double>();
    }
    t.rows.push_back(TradeoffRow{
        scheme, label(p), point_label(p), run["motion_time_s"].get<double>(),
        run["settled_time_s"].get<double>(), run["max_abs_contour_error_mm"].get<double>(),
        run["worst_axis_load_ratio"].get<double>(), run["feasible"].get<bool>(),
        run["pareto"].get<bool>()});
  }
  return t;
}

Figure tradeoff_figure(const TradeoffRows& t) {
  Panel panel;
  panel.title = t.title + " (errors below 1 nm drawn at 1 nm)";
  panel.x_label = "settled time (s)";
  panel.y_label = "max |contour error| (µm, log)";
  panel.log_y = true;      // the errors span decades: 1 nm to 100 µm
  panel.log_floor = 1e-3;  // µm: 1 nm
  double lo = 1e300, hi = -1e300;
  for (const auto& r : t.rows) {
    lo = std::min(lo, r.settled_time_s);
    hi = std::max(hi, r.settled_time_s);
  }
  if (hi >= lo) {  // room for the points at the ends and their labels
    const double pad = std::max(0.08 * (hi - lo), 1e-3);
    panel.x_range = std::array<double, 2>{lo - pad, hi + 2.0 * pad};
  }
  panel.curves = tradeoff_curves(t);
  Figure fig;
  fig.panels.push_back(std::move(panel));
  fig.width_px = 1200;
  fig.height_px = 620;
  return fig;
}

}  // namespace detail

}  // namespace rotsync::report
