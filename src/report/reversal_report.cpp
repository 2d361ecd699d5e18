#include "rotsync/report/reversal_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "json_text.hpp"
#include "rotsync/report/axis_loads_json.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/version.hpp"

namespace rotsync::report {
namespace {

nlohmann::json opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

/// One plateau's fields (`side` before or after the reversal): its level, its spread, its
/// tilt and the tilt's uncertainty; null where the level or the tilt is not known.
void put_plateau(nlohmann::json& j, const std::string& side, const std::optional<double>& level,
                 double spread, const std::optional<double>& tilt, double tilt_u) {
  const std::string key = "plateau_" + side;
  j[key + "_mm"] = opt(level);
  j[key + "_spread_mm"] = level ? nlohmann::json(spread) : nlohmann::json(nullptr);
  j[key + "_tilt_mm_per_mm"] = opt(tilt);
  j[key + "_tilt_u_mm_per_mm"] = tilt ? nlohmann::json(tilt_u) : nlohmann::json(nullptr);
}

std::string opt_str(const std::optional<double>& v) {
  return v ? fmt::format("{:+.4f}", *v) : std::string("    -  ");
}

}  // namespace

std::string reversal_summary_json(const std::vector<ReversalRun>& runs) {
  nlohmann::json arr = nlohmann::json::array();
  for (const ReversalRun& r : runs) {
    const auto& s = r.summary;
    nlohmann::json j;
    j["feed_mm_per_min"] = r.test.feed_mm_min;
    j["scheme"] = std::string(to_string(r.scheme));
    j["axis"] = std::string(1, r.test.axis);
    j["omega_deg_per_min"] = rad_per_s_to_deg_per_min(s.omega_rad_s);
    j["max_abs_contour_error_mm"] = s.max_abs_error_mm;
    j["max_abs_contour_error_time_s"] = s.max_abs_error_t_s;
    j["motion_time_s"] = s.motion_time_s;
    if (s.plan) j["planned"] = plan_stats_json(*s.plan);
    put_plateau(j, "before", s.plateau_before_mm, s.plateau_before_spread_mm, s.plateau_before_tilt,
                s.plateau_before_tilt_u);
    put_plateau(j, "after", s.plateau_after_mm, s.plateau_after_spread_mm, s.plateau_after_tilt,
                s.plateau_after_tilt_u);
    j["step_mm"] = opt(s.step_mm);
    if (!s.plateau_note.empty()) j["plateau_note"] = s.plateau_note;
    if (!s.prediction_note.empty()) j["prediction_note"] = s.prediction_note;
    j["predicted"] = predicted_record(s.predicted);
    j["x0_mm"] = r.test.offset_mm;
    j["y_start_mm"] = r.test.y_start();
    j["length_mm"] = r.test.length_mm;
    j["peak_deg"] = r.test.peak_deg;
    j["blocks_per_half"] = r.test.blocks_per_half;
    j["cycle_s"] = r.filter.cycle_s;
    j["fir_s"] = smoothing::effective_time_constants(r.filter);
    if (!r.accdec.empty()) {  // controller-model runs: resolved stages and kernel moments
      nlohmann::json stages = nlohmann::json::array();
      const auto t_eff = smoothing::effective_time_constants(r.filter);
      for (std::size_t i = 0; i < r.filter.stages.size(); ++i) {
        nlohmann::json st{{"kind", smoothing::to_string(r.filter.stages[i].kind)},
                          {"time_constant_s", t_eff[i]}};
        if (r.filter.stages[i].kind == smoothing::StageKind::ConstAccel) {
          st["accel_mm_per_s2"] = r.filter.stages[i].accel_mm_s2;
        }
        stages.push_back(std::move(st));
      }
      j["accdec_stages"] = std::move(stages);
      const smoothing::KernelMoments m = smoothing::chain_moments(r.filter);
      j["kernel_mean_delay_s"] = m.mean_delay_s;
      j["kernel_variance_s2"] = m.variance_s2;
      j["accdec"] = r.accdec;
    }
    if (s.max_abs_error_act_mm) {
      j["actual"] = {{"max_abs_contour_error_mm", *s.max_abs_error_act_mm},
                     {"plateau_before_mm", opt(s.plateau_before_act_mm)},
                     {"plateau_after_mm", opt(s.plateau_after_act_mm)},
                     {"step_mm", opt(s.step_act_mm)}};
    }
    j["machine"] = r.machine;
    if (!r.filter_label.empty()) j["filter"] = r.filter_label;
    if (const auto key = series_key(r.series_file); !key.empty())
      j[std::string(key)] = r.series_file;
    j["rotsync_version"] = std::string(k_version);
    if (r.loads) j["axis_loads"] = axis_loads_json(*r.loads);
    nlohmann::json warnings = r.warnings;
    if (r.loads) {
      for (const auto& v : r.loads->violations) warnings.push_back(v);
    }
    j["warnings"] = std::move(warnings);
    if (r.feed_limit) j["feed_limit"] = feed_limit_json(*r.feed_limit, r.test.feed_mm_min);
    arr.push_back(std::move(j));
  }
  return detail::json_text(arr, 2) + "\n";
}

std::string reversal_table(const std::vector<ReversalRun>& runs) {
  std::string out =
      fmt::format("{:>9} {:>7} {:>4} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}\n",
                  "F mm/min", "scheme", "axis", "w deg/min", "max|e| mm", "before mm", "after mm",
                  "step mm", "pred bef", "pred aft", "pred step", "time s");
  for (const ReversalRun& r : runs) {
    const auto& s = r.summary;
    const auto p = s.predicted;
    out += fmt::format(
        "{:>9.1f} {:>7} {:>4} {:>10.2f} {:>9.4f} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8.4f}\n",
        r.test.feed_mm_min, to_string(r.scheme), r.test.axis,
        rad_per_s_to_deg_per_min(s.omega_rad_s), s.max_abs_error_mm, opt_str(s.plateau_before_mm),
        opt_str(s.plateau_after_mm), opt_str(s.step_mm),
        opt_str(p ? std::optional(p->plateau_before_mm) : std::nullopt),
        opt_str(p ? std::optional(p->plateau_after_mm) : std::nullopt),
        opt_str(p ? std::optional(p->step_mm) : std::nullopt), s.motion_time_s);
    if (s.max_abs_error_act_mm) {
      out +=
          fmt::format("{:>9} {:>7} {:>4} {:>10} {:>9.4f} {:>9} {:>9} {:>9}   (actual: servo)\n", "",
                      "act", "", "", *s.max_abs_error_act_mm, opt_str(s.plateau_before_act_mm),
                      opt_str(s.plateau_after_act_mm), opt_str(s.step_act_mm));
    }
  }
  return out;
}

std::string reversal_notes(const std::vector<ReversalRun>& runs) {
  std::string out;
  std::vector<std::string> notes;  // each reason once (the same for most runs)
  for (const auto& r : runs) {
    const std::string& n = r.summary.prediction_note;
    if (n.empty() || std::find(notes.begin(), notes.end(), n) != notes.end()) continue;
    notes.push_back(n);
    out += fmt::format("F{:g} {}: {}\n", r.test.feed_mm_min, to_string(r.scheme), n);
  }
  for (const auto& r : runs) {
    if (!r.loads) continue;
    for (const auto& v : r.loads->violations) {
      out += fmt::format("F{:g} {}: {}\n", r.test.feed_mm_min, to_string(r.scheme), v);
    }
    const auto& fl = r.feed_limit;
    if (fl && fl->scale && !fl->within_at_programmed) {
      out += fmt::format("F{:g} wcs: every axis within its limits at F{:.1f} (+{:.3f} s)\n",
                         r.test.feed_mm_min, *fl->scale * r.test.feed_mm_min, *fl->extra_time_s);
    } else if (fl && fl->estimated_scale) {
      out += fmt::format("F{:g} wcs: {}; estimate F{:.2f} (motion {:.1f} s instead of {:.3f} s)\n",
                         r.test.feed_mm_min, fl->note, *fl->estimated_scale * r.test.feed_mm_min,
                         fl->motion_time_s / *fl->estimated_scale, fl->motion_time_s);
    }
  }
  return out;
}

nlohmann::json predicted_record(const std::optional<analysis::ReversalPrediction>& predicted) {
  if (!predicted) {
    return {{"plateau_before_mm", nullptr}, {"plateau_after_mm", nullptr}, {"step_mm", nullptr}};
  }
  return {{"plateau_before_mm", predicted->plateau_before_mm},
          {"plateau_after_mm", predicted->plateau_after_mm},
          {"step_mm", predicted->step_mm}};
}

}  // namespace rotsync::report
