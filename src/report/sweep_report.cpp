#include "rotsync/report/sweep_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <utility>

namespace rotsync::report {
namespace {

/// A CSV field: quoted (quotes doubled) when it holds a separator, a quote or a line break.
std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string num(double v) { return fmt::format("{:.9g}", v); }
std::string num(const std::optional<double>& v) { return v ? num(*v) : std::string(); }

}  // namespace

std::string sweep_summary_json(const SweepTable& t) {
  std::vector<ReversalRun> runs;
  runs.reserve(t.cells.size());
  for (const auto& c : t.cells) runs.push_back(c.run);
  return reversal_summary_json(runs);
}

std::string sweep_csv(const SweepTable& t) {
  std::string csv =
      "machine,axis,filter,scheme,feed_mm_per_min,omega_deg_per_min,x0_mm,peak_deg,"
      "max_abs_contour_error_mm,plateau_before_mm,plateau_after_mm,step_mm,"
      "plateau_before_spread_mm,plateau_after_spread_mm,predicted_step_mm,warnings\n";
  for (const auto& c : t.cells) {
    const ReversalRun& r = c.run;
    const auto& s = r.summary;
    std::vector<std::string> warnings = r.warnings;
    if (r.loads)
      warnings.insert(warnings.end(), r.loads->violations.begin(), r.loads->violations.end());
    std::string w;
    for (const auto& x : warnings) w += (w.empty() ? "" : "; ") + x;
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_text(r.machine),
                       std::string(1, r.test.axis), csv_text(r.filter_label), to_string(r.scheme),
                       num(r.test.feed_mm_min), num(rad_per_s_to_deg_per_min(s.omega_rad_s)),
                       num(r.test.offset_mm), num(r.test.peak_deg), num(s.max_abs_error_mm),
                       num(s.plateau_before_mm), num(s.plateau_after_mm), num(s.step_mm),
                       s.plateau_before_mm ? num(s.plateau_before_spread_mm) : std::string(),
                       s.plateau_after_mm ? num(s.plateau_after_spread_mm) : std::string(),
                       s.predicted ? num(s.predicted->step_mm) : std::string(), csv_text(w));
  }
  return csv;
}

std::vector<SweepHeatMap> sweep_heatmaps(const SweepTable& t) {
  std::vector<SweepHeatMap> maps;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int what = 0; what < 2; ++what) {
    const std::size_t first = maps.size();
    double largest = 0.0;
    for (std::size_t mi = 0; mi < t.machines.size(); ++mi) {
      for (std::size_t si = 0; si < t.schemes.size(); ++si) {
        const std::string sch(to_string(t.schemes[si]));
        HeatMap h;
        h.title =
            fmt::format("{} ({}, {})", what == 0 ? "max |contour error|" : "step at the reversal",
                        sch, t.machines[mi]);
        h.x_label = "feed F (mm/min)";
        h.y_label = "filter setting";
        h.z_label = what == 0 ? "max |e| (um)" : "step (um)";
        h.signed_values = what == 1;
        for (double f : t.feeds_mm_min) h.x_ticks.push_back(fmt::format("{:g}", f));
        h.y_ticks = t.filters;
        h.z.assign(t.filters.size(), std::vector<double>(t.feeds_mm_min.size(), nan));
        for (const auto& c : t.cells) {
          if (c.machine != mi || c.scheme != si) continue;
          const auto& s = c.run.summary;
          // mm -> um; below the numerical floor (1 nm) a value is noise: 0.
          auto um = [](double mm) { return std::abs(mm) < k_error_floor_mm ? 0.0 : mm * 1e3; };
          const double v = what == 0 ? um(s.max_abs_error_mm) : s.step_mm ? um(*s.step_mm) : nan;
          h.z[c.filter][c.feed] = v;
          if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
        }
        maps.push_back(
            {fmt::format("heatmap_{}_{}_{}", what == 0 ? "max_error" : "step", sch, t.machines[mi]),
             std::move(h)});
      }
    }
    // One scale for the quantity, centred on 0; below the numerical floor it is 1 nm wide
    // (every cell then the colour of 0).
    const double half = std::max(largest, k_error_floor_mm * 1e3);
    for (std::size_t k = first; k < maps.size(); ++k) maps[k].map.half_range = half;
  }
  return maps;
}

/// The texts and the tick labels of a heat map, by their keys in heatmaps.json (written and
/// read in this order).
constexpr std::pair<const char*, std::string HeatMap::*> k_heatmap_texts[] = {
    {"title", &HeatMap::title},
    {"x_label", &HeatMap::x_label},
    {"y_label", &HeatMap::y_label},
    {"z_label", &HeatMap::z_label}};
constexpr std::pair<const char*, std::vector<std::string> HeatMap::*> k_heatmap_ticks[] = {
    {"x_ticks", &HeatMap::x_ticks}, {"y_ticks", &HeatMap::y_ticks}};

std::string heatmaps_json(const std::vector<SweepHeatMap>& maps) {
  nlohmann::json all = nlohmann::json::array();
  for (const auto& h : maps) {
    const HeatMap& m = h.map;
    nlohmann::json z = nlohmann::json::array();
    for (const auto& row : m.z) {
      nlohmann::json r = nlohmann::json::array();
      for (double v : row) r.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json());
      z.push_back(std::move(r));
    }
    nlohmann::json e = {
        {"file_base", h.file_base},
        {"z", std::move(z)},
        {"half_range", m.half_range ? nlohmann::json(*m.half_range) : nlohmann::json()},
        {"signed_values", m.signed_values}};
    for (const auto& [key, member] : k_heatmap_texts) e[key] = m.*member;
    for (const auto& [key, member] : k_heatmap_ticks) e[key] = m.*member;
    all.push_back(std::move(e));
  }
  return nlohmann::json{{"heatmaps", std::move(all)}}.dump() + "\n";
}

Result<std::vector<SweepHeatMap>> heatmaps_from_json(std::string_view text,
                                                     const std::string& source) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  auto bad = [&](const std::string& what) {
    return fail(ErrorCode::Parse, fmt::format("{}: not a heat-map file: {}", source, what));
  };
  if (j.is_discarded()) return bad("not JSON");
  if (!j.is_object() || !j.contains("heatmaps") || !j["heatmaps"].is_array()) {
    return bad("no \"heatmaps\" array");
  }
  std::vector<SweepHeatMap> maps;
  for (const auto& e : j["heatmaps"]) {
    SweepHeatMap h;
    try {
      h.file_base = e.at("file_base").get<std::string>();
      HeatMap& m = h.map;
      for (const auto& [key, member] : k_heatmap_texts) m.*member = e.at(key).get<std::string>();
      for (const auto& [key, member] : k_heatmap_ticks) {
        m.*member = e.at(key).get<std::vector<std::string>>();
      }
      for (const auto& row : e.at("z")) {
        std::vector<double> r;
        for (const auto& v : row) {
          r.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
        }
        m.z.push_back(std::move(r));
      }
      const auto& half = e.at("half_range");
      if (!half.is_null()) m.half_range = half.get<double>();
      m.signed_values = e.at("signed_values").get<bool>();
    } catch (const nlohmann::json::exception& x) {
      return bad(fmt::format("heat map {}: {}", maps.size() + 1, x.what()));
    }
    maps.push_back(std::move(h));
  }
  return maps;
}

}  // namespace rotsync::report
