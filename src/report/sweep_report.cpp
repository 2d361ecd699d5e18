#include "rotsync/report/sweep_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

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

}  // namespace rotsync::report
