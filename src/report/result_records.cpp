// The typed readers (from_json) of result_json.hpp: one per record kind.
#include <fmt/format.h>

#include "result_json.hpp"

namespace rotsync::report::detail {
namespace {

Result<AxisLoadRecord> axis_load_from_json(const JsonAt& a, const std::string& name) {
  ROTSYNC_TRY(a.object());
  AxisLoadRecord r;
  r.axis = name;
  r.unit = a.has("peak_velocity_deg_per_s") ? "deg" : "mm";
  const std::string u = r.unit;
  std::optional<double> lim;
  ROTSYNC_READ(r.min, a["min_" + u].number());
  ROTSYNC_READ(r.max, a["max_" + u].number());
  ROTSYNC_READ(r.velocity, a["peak_velocity_" + u + "_per_s"].number());
  ROTSYNC_READ(r.velocity_time_s, a["peak_velocity_time_s"].number());
  ROTSYNC_READ(lim, a["limit_velocity_" + u + "_per_s"].opt_number());
  r.velocity_limit = lim.value_or(0.0);
  ROTSYNC_READ(r.accel, a["peak_accel_" + u + "_per_s2"].number());
  ROTSYNC_READ(r.accel_time_s, a["peak_accel_time_s"].number());
  ROTSYNC_READ(lim, a["limit_accel_" + u + "_per_s2"].opt_number());
  r.accel_limit = lim.value_or(0.0);
  ROTSYNC_READ(r.jerk, a["peak_jerk_" + u + "_per_s3"].number());
  ROTSYNC_READ(r.jerk_time_s, a["peak_jerk_time_s"].number());
  ROTSYNC_READ(lim, a["limit_jerk_" + u + "_per_s3"].opt_number());
  r.jerk_limit = lim.value_or(0.0);
  ROTSYNC_READ(r.velocity_exceeded, a["velocity_exceeded"].boolean());
  ROTSYNC_READ(r.accel_exceeded, a["accel_exceeded"].boolean());
  ROTSYNC_READ(r.jerk_exceeded, a["jerk_exceeded"].boolean());
  ROTSYNC_READ(r.travel_exceeded, a["travel_exceeded"].boolean());
  return r;
}

Result<void> axis_loads_from_json(const JsonAt& j, RunRecord& run) {
  if (j.value().is_null()) return {};
  ROTSYNC_TRY(j.object());
  for (const auto& [k, v] : j.value().items()) {
    if (k == "violations" || k == "any_exceeded") continue;
    AxisLoadRecord a;
    ROTSYNC_READ(a, axis_load_from_json(j[k], k));
    run.axis_loads.push_back(std::move(a));
  }
  ROTSYNC_READ(run.load_violations, j["violations"].strings());
  return {};
}

Result<void> violations_from_json(const JsonAt& j, RunRecord& run) {
  std::size_t n = 0;
  ROTSYNC_READ(n, j["limit_violations"].array_size());
  for (std::size_t i = 0; i < n; ++i) {
    const JsonAt v = j["limit_violations"].at(i);
    ROTSYNC_TRY(v.object());
    LimitViolationRecord r;
    ROTSYNC_READ(r.axis, v["axis"].string());
    ROTSYNC_READ(r.value, v["value"].number());
    ROTSYNC_READ(r.limit, v["limit"].number());
    ROTSYNC_READ(r.unit, v["unit"].string());
    ROTSYNC_READ(r.time_s, v["time_s"].number());
    ROTSYNC_READ(r.line, v["line"].integer());
    ROTSYNC_READ(r.rapid, v["rapid"].boolean());
    run.limit_violations.push_back(std::move(r));
  }
  ROTSYNC_READ(n, j["worst_blocks"].array_size());
  for (std::size_t i = 0; i < n; ++i) {
    const JsonAt v = j["worst_blocks"].at(i);
    ROTSYNC_TRY(v.object());
    WorstBlockRecord r;
    ROTSYNC_READ(r.line, v["line"].integer());
    ROTSYNC_READ(r.block_number, v["block_number"].opt_integer());
    ROTSYNC_READ(r.time_s, v["time_s"].number());
    ROTSYNC_READ(r.error_mm, v["error_mm"].number());
    run.worst_blocks.push_back(r);
  }
  return {};
}

/// The filter a run describes: its "accdec_stages" (kind, time constant as run) if given,
/// else moving averages of "fir_s"; at "cycle_s". None if it records none or an invalid one.
Result<void> filter_from_json(const JsonAt& j, RunRecord& run) {
  if (!run.cycle_s) return {};
  smoothing::FilterConfig f;
  f.cycle_s = *run.cycle_s;
  f.stages.clear();
  std::size_t n = 0;
  ROTSYNC_READ(n, j["accdec_stages"].array_size());
  for (std::size_t i = 0; i < n; ++i) {
    const JsonAt s = j["accdec_stages"].at(i);
    ROTSYNC_TRY(s.object());
    std::string kind;
    smoothing::Stage stage;
    ROTSYNC_READ(kind, s["kind"].string_or("fir"));
    ROTSYNC_READ(stage.time_constant_s, s["time_constant_s"].number());
    // A const-acc stage ran as a moving average of its resolved time constant.
    stage.kind = kind == "exp"    ? smoothing::StageKind::Exponential
                 : kind == "bell" ? smoothing::StageKind::Bell
                                  : smoothing::StageKind::MovingAverage;
    f.stages.push_back(stage);
  }
  if (n == 0) {
    for (double t : run.fir_s) f.stages.push_back({smoothing::StageKind::MovingAverage, t});
  }
  if (!f.stages.empty() && smoothing::validate(f)) run.filter = f;
  return {};
}

Result<void> numbers_from_json(const JsonAt& j, RunRecord& r) {
  ROTSYNC_READ(r.max_abs_contour_error_mm, j["max_abs_contour_error_mm"].opt_number());
  ROTSYNC_READ(r.max_abs_contour_error_time_s, j["max_abs_contour_error_time_s"].opt_number());
  ROTSYNC_READ(r.max_contour_error_mm, j["max_contour_error_mm"].opt_number());
  ROTSYNC_READ(r.max_surface_error_mm, j["max_surface_error_mm"].opt_number());
  ROTSYNC_READ(r.plateau_before_mm, j["plateau_before_mm"].opt_number());
  ROTSYNC_READ(r.plateau_after_mm, j["plateau_after_mm"].opt_number());
  ROTSYNC_READ(r.step_mm, j["step_mm"].opt_number());
  if (j.has("predicted")) {
    ROTSYNC_TRY(j["predicted"].object());
    ROTSYNC_READ(r.predicted_step_mm, j["predicted"]["step_mm"].opt_number());
  }
  ROTSYNC_READ(r.motion_time_s, j["motion_time_s"].opt_number());
  ROTSYNC_READ(r.path_length_mm, j["path_length_mm"].opt_number());
  ROTSYNC_READ(r.max_abs_contour_error_line, j["max_abs_contour_error_line"].opt_integer());
  ROTSYNC_READ(r.max_abs_contour_error_block_number,
               j["max_abs_contour_error_block_number"].opt_integer());
  ROTSYNC_READ(r.motion_blocks, j["motion_blocks"].opt_integer());
  ROTSYNC_READ(r.lines, j["lines"].opt_integer());
  ROTSYNC_READ(r.rapid_cycles_excluded, j["rapid_cycles_excluded"].opt_integer());
  ROTSYNC_READ(r.cycles, j["cycles"].opt_integer());
  return {};
}

/// One run; `top` is the whole summary (a singularity run's feed, cycle and time constants).
Result<RunRecord> run_from_json(const JsonAt& j, const JsonAt& top) {
  ROTSYNC_TRY(j.object());
  RunRecord r;
  r.raw = &j.value();
  r.path = j.path();
  ROTSYNC_READ(r.scheme, j["scheme"].string_or(""));
  ROTSYNC_READ(r.source, j["source"].string_or(""));
  r.has_axis = j.has("axis");
  ROTSYNC_READ(r.axis, j["axis"].string_or("C"));
  ROTSYNC_READ(r.series_file, j["series_csv"].string_or(""));
  if (r.series_file.empty()) ROTSYNC_READ(r.series_file, j["series_npz"].string_or(""));
  ROTSYNC_READ(r.program, j["program"].string_or(""));
  ROTSYNC_READ(r.dialect, j["dialect"].string_or(""));
  ROTSYNC_READ(r.log_file, j["log_file"].string_or(""));
  ROTSYNC_READ(r.filter_name, j["filter"].string_or(""));
  ROTSYNC_READ(r.feed_mm_per_min, j["feed_mm_per_min"].opt_number());
  if (!r.feed_mm_per_min && top.has("test")) {
    ROTSYNC_TRY(top["test"].object());
    ROTSYNC_READ(r.feed_mm_per_min, top["test"]["feed_mm_per_min"].opt_number());
  }
  ROTSYNC_TRY(numbers_from_json(j, r));
  std::string primary;
  ROTSYNC_READ(primary, j["primary_axis"].string_or(""));
  if (!primary.empty()) ROTSYNC_READ(r.c_swing_deg, j[primary + "_swing_deg"].opt_number());
  const JsonAt& filter_of = j.has("cycle_s") ? j : top;
  ROTSYNC_READ(r.cycle_s, filter_of["cycle_s"].opt_number());
  ROTSYNC_READ(r.fir_s, (j.has("fir_s") ? j : top)["fir_s"].numbers());
  ROTSYNC_TRY(filter_from_json(j.has("accdec_stages") ? j : top, r));
  ROTSYNC_TRY(axis_loads_from_json(j["axis_loads"], r));
  ROTSYNC_TRY(violations_from_json(j, r));
  ROTSYNC_READ(r.warnings, j["warnings"].strings());
  return r;
}

}  // namespace

Result<RunsRecord> runs_from_json(nlohmann::json doc, const std::string& file) {
  RunsRecord out;
  out.doc = std::move(doc);
  out.file = file;
  const JsonAt top(out.doc, file);
  if (out.doc.is_object()) {
    ROTSYNC_READ(out.kind, top["kind"].string_or(""));
    if (!out.doc.contains("runs")) return top["runs"].wrong("an array of runs");
  } else if (!out.doc.is_array()) {
    return top.wrong("an array of runs or an object with \"runs\"");
  }
  const JsonAt list = out.doc.is_array() ? top : top["runs"];
  std::size_t n = 0;
  ROTSYNC_READ(n, list.array_size());
  for (std::size_t i = 0; i < n; ++i) {
    RunRecord r;
    ROTSYNC_READ(r, run_from_json(list.at(i), top));
    r.pointer = fmt::format("{}/{}", out.doc.is_array() ? "" : "/runs", i);
    out.runs.push_back(std::move(r));
  }
  return out;
}

Result<RunsRecord> read_runs(const std::filesystem::path& file) {
  nlohmann::json doc;
  ROTSYNC_READ(doc, read_result_json(file));
  return runs_from_json(std::move(doc), file.string());
}

Result<std::vector<SurfaceProfileRecord>> surface_from_json(const nlohmann::json& doc,
                                                            const std::string& file) {
  const JsonAt top(doc, file);
  if (!doc.is_array()) return top.wrong("an array of profiles");
  std::vector<SurfaceProfileRecord> out;
  for (std::size_t i = 0; i < doc.size(); ++i) {
    const JsonAt p = top.at(i);
    ROTSYNC_TRY(p.object());
    SurfaceProfileRecord r;
    ROTSYNC_READ(r.profile, p["profile"].integer());
    ROTSYNC_READ(r.points, p["points"].integer());
    ROTSYNC_READ(r.invalid_points, p["invalid_points"].integer());
    ROTSYNC_READ(r.blank_points, p["blank_points"].integer());
    ROTSYNC_READ(r.outliers_rejected, p["outliers_rejected"].integer());
    ROTSYNC_READ(r.y_mm, p["y_mm"].number());
    ROTSYNC_READ(r.straightness_ls_mm, p["straightness_ls_mm"].number());
    ROTSYNC_READ(r.straightness_mz_mm, p["straightness_mz_mm"].number());
    ROTSYNC_READ(r.reversal_x_mm, p["reversal_x_mm"].number());
    ROTSYNC_READ(r.transition_mm, p["transition_mm"].number());
    ROTSYNC_READ(r.step_mm, p["step_mm"].opt_number());
    ROTSYNC_READ(r.note, p["note"].string_or(""));
    ROTSYNC_READ(r.scan_file, p["scan_file"].string_or(""));
    ROTSYNC_READ(r.outliers, p["outliers"].string_or(""));
    out.push_back(std::move(r));
  }
  return out;
}

Result<IdentifyRecord> identify_from_json(const nlohmann::json& doc, const std::string& file) {
  const JsonAt top(doc, file);
  ROTSYNC_TRY(top.object());
  IdentifyRecord out;
  std::size_t n = 0;
  ROTSYNC_READ(n, top["tests"].array_size());
  for (std::size_t i = 0; i < n; ++i) {
    const JsonAt t = top["tests"].at(i);
    ROTSYNC_TRY(t.object());
    IdentifyTestRecord r;
    ROTSYNC_READ(r.feed_mm_per_min, t["feed_mm_per_min"].number());
    ROTSYNC_READ(r.omega_deg_per_min, t["omega_deg_per_min"].number());
    ROTSYNC_READ(r.step_mm, t["step_mm"].number());
    ROTSYNC_READ(r.variance_s2, t["variance_s2"].opt_number());
    ROTSYNC_READ(r.variance_u_s2, t["variance_u_s2"].opt_number());
    ROTSYNC_READ(r.fir1_s, t["fir1_s"].opt_number());
    ROTSYNC_READ(r.fir1_u_s, t["fir1_u_s"].opt_number());
    ROTSYNC_READ(r.fir2_each_s, t["fir2_each_s"].opt_number());
    ROTSYNC_READ(r.fir2_each_u_s, t["fir2_each_u_s"].opt_number());
    ROTSYNC_READ(r.accel_mm_per_s2, t["accel_if_one_const_acc_mm_per_s2"].opt_number());
    ROTSYNC_READ(r.accel_u_mm_per_s2, t["accel_if_one_const_acc_u_mm_per_s2"].opt_number());
    out.tests.push_back(r);
  }
  if (top.has("scaling")) {
    const JsonAt s = top["scaling"];
    ROTSYNC_TRY(s.object());
    ROTSYNC_READ(out.scaling_verdict, s["verdict"].string());
    ROTSYNC_READ(out.scaling_accel_mm_per_s2, s["accel_mm_per_s2"].opt_number());
    ROTSYNC_READ(out.scaling_accel_u_mm_per_s2, s["accel_u_mm_per_s2"].opt_number());
  }
  if (top.has("lag")) {
    const JsonAt l = top["lag"];
    ROTSYNC_TRY(l.object());
    ROTSYNC_READ(out.lag_model, l["model"].string());
    ROTSYNC_READ(out.lag_verdict, l["verdict"].string());
    ROTSYNC_READ(out.tau_s, l["tau_s"].opt_number());
    ROTSYNC_READ(out.tau_upper95_s, l["tau_upper95_s"].opt_number());
  }
  return out;
}

Result<void> check_tradeoff_json(const nlohmann::json& doc, const std::string& file) {
  const JsonAt top(doc, file);
  ROTSYNC_TRY(top.object());
  // tradeoff_rows reads these with defaults where absent: present, each must be of its type.
  const auto present = [](const JsonAt& j, const char* k) { return j.value().contains(k); };
  std::string s;
  ROTSYNC_READ(s, top["kind"].string());
  for (const char* k : {"machine", "program"}) {
    if (present(top, k)) ROTSYNC_READ(s, top[k].string());
  }
  [[maybe_unused]] std::size_t n = 0;  // read to check its type only
  ROTSYNC_READ(n, top["runs"].array_size());
  if (present(top, "test") && !top["test"].value().is_null()) {
    const JsonAt test = top["test"];
    ROTSYNC_TRY(test.object());
    if (present(test, "axis")) ROTSYNC_READ(s, test["axis"].string());
    [[maybe_unused]] double f = 0.0;  // read to check its type only
    if (present(test, "feed_mm_per_min")) ROTSYNC_READ(f, test["feed_mm_per_min"].number());
  }
  return {};
}

}  // namespace rotsync::report::detail
