// The typed readers (from_json) of result_json.hpp: one per record kind.
#include <fmt/format.h>

#include <optional>
#include <string>
#include <type_traits>

#include "result_json.hpp"

namespace rotsync::report::detail {
namespace {

/// Each element of the array `list`, an object, read by `read(element, record)` into `out`.
template <class R, class Read>
Result<void> read_objects(const JsonAt& list, std::vector<R>& out, Read read) {
  std::size_t n = 0;
  ROTSYNC_READ(n, list.array_size());
  for (std::size_t i = 0; i < n; ++i) {
    const JsonAt v = list.at(i);
    ROTSYNC_TRY(v.object());
    R r;
    ROTSYNC_TRY(read(v, r));
    out.push_back(std::move(r));
  }
  return {};
}

/// A member of type M read from `j`: a finite number, an integer, a flag or a text (an
/// optional number: none where absent or null; an optional text is read as a text).
template <class M>
auto read_as(const JsonAt& j) {
  if constexpr (std::is_same_v<M, double>) {
    return j.number();
  } else if constexpr (std::is_same_v<M, std::optional<double>>) {
    return j.opt_number();
  } else if constexpr (std::is_same_v<M, long long>) {
    return j.integer();
  } else if constexpr (std::is_same_v<M, std::optional<long long>>) {
    return j.opt_integer();
  } else if constexpr (std::is_same_v<M, bool>) {
    return j.boolean();
  } else {
    static_assert(std::is_same_v<M, std::string> || std::is_same_v<M, std::optional<std::string>>,
                  "read_as: no reader for this member type");
    return j.string();
  }
}

/// Each `key, &R::member` of `fields` read from the object `o` into `r` (read_as), in order.
template <class R, class M, class... Fields>
Result<void> read_fields(const JsonAt& o, R& r, const char* key, M R::*member, Fields... fields) {
  ROTSYNC_READ(r.*member, read_as<M>(o[key]));
  if constexpr (sizeof...(Fields) == 0) {
    return {};
  } else {
    return read_fields(o, r, fields...);
  }
}

/// The object `key` of `o`, if there, read into `r` (read_fields).
template <class R, class... Fields>
Result<void> read_object_if(const JsonAt& o, const char* key, R& r, Fields... fields) {
  if (!o.has(key)) return {};
  ROTSYNC_TRY(o[key].object());
  return read_fields(o[key], r, fields...);
}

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

Result<void> violation_from_json(const JsonAt& v, LimitViolationRecord& r) {
  using V = LimitViolationRecord;
  return read_fields(v, r, "axis", &V::axis, "value", &V::value, "limit", &V::limit, "unit",
                     &V::unit, "time_s", &V::time_s, "line", &V::line, "rapid", &V::rapid);
}

Result<void> worst_block_from_json(const JsonAt& v, WorstBlockRecord& r) {
  using W = WorstBlockRecord;
  return read_fields(v, r, "line", &W::line, "block_number", &W::block_number, "time_s", &W::time_s,
                     "error_mm", &W::error_mm);
}

Result<void> violations_from_json(const JsonAt& j, RunRecord& run) {
  ROTSYNC_TRY(read_objects(j["limit_violations"], run.limit_violations, violation_from_json));
  return read_objects(j["worst_blocks"], run.worst_blocks, worst_block_from_json);
}

/// One stage of "accdec_stages": a const-acc stage ran as a moving average of its resolved
/// time constant.
Result<void> stage_from_json(const JsonAt& s, smoothing::Stage& stage) {
  std::string kind;
  ROTSYNC_READ(kind, s["kind"].string_or("fir"));
  ROTSYNC_READ(stage.time_constant_s, s["time_constant_s"].number());
  stage.kind = kind == "exp"    ? smoothing::StageKind::Exponential
               : kind == "bell" ? smoothing::StageKind::Bell
                                : smoothing::StageKind::MovingAverage;
  return {};
}

/// The filter a run describes: its "accdec_stages" (kind, time constant as run) if given,
/// else moving averages of "fir_s"; at "cycle_s". None if it records none or an invalid one.
Result<void> filter_from_json(const JsonAt& j, RunRecord& run) {
  if (!run.cycle_s) return {};
  smoothing::FilterConfig f;
  f.cycle_s = *run.cycle_s;
  f.stages.clear();
  ROTSYNC_TRY(read_objects(j["accdec_stages"], f.stages, stage_from_json));
  if (f.stages.empty()) {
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

Result<void> profile_from_json(const JsonAt& p, SurfaceProfileRecord& r) {
  using P = SurfaceProfileRecord;
  ROTSYNC_TRY(read_fields(p, r, "profile", &P::profile, "points", &P::points, "invalid_points",
                          &P::invalid_points, "blank_points", &P::blank_points, "outliers_rejected",
                          &P::outliers_rejected, "y_mm", &P::y_mm, "straightness_ls_mm",
                          &P::straightness_ls_mm, "straightness_mz_mm", &P::straightness_mz_mm,
                          "reversal_x_mm", &P::reversal_x_mm, "transition_mm", &P::transition_mm,
                          "step_mm", &P::step_mm));
  ROTSYNC_READ(r.note, p["note"].string_or(""));
  ROTSYNC_READ(r.scan_file, p["scan_file"].string_or(""));
  ROTSYNC_READ(r.outliers, p["outliers"].string_or(""));
  return {};
}

Result<void> identify_test_from_json(const JsonAt& t, IdentifyTestRecord& r) {
  using T = IdentifyTestRecord;
  return read_fields(t, r, "feed_mm_per_min", &T::feed_mm_per_min, "omega_deg_per_min",
                     &T::omega_deg_per_min, "step_mm", &T::step_mm, "variance_s2", &T::variance_s2,
                     "variance_u_s2", &T::variance_u_s2, "fir1_s", &T::fir1_s, "fir1_u_s",
                     &T::fir1_u_s, "fir2_each_s", &T::fir2_each_s, "fir2_each_u_s",
                     &T::fir2_each_u_s, "accel_if_one_const_acc_mm_per_s2", &T::accel_mm_per_s2,
                     "accel_if_one_const_acc_u_mm_per_s2", &T::accel_u_mm_per_s2);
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
  ROTSYNC_TRY(read_objects(top, out, profile_from_json));
  return out;
}

Result<IdentifyRecord> identify_from_json(const nlohmann::json& doc, const std::string& file) {
  const JsonAt top(doc, file);
  ROTSYNC_TRY(top.object());
  IdentifyRecord out;
  ROTSYNC_TRY(read_objects(top["tests"], out.tests, identify_test_from_json));
  using I = IdentifyRecord;
  ROTSYNC_TRY(read_object_if(top, "scaling", out, "verdict", &I::scaling_verdict, "accel_mm_per_s2",
                             &I::scaling_accel_mm_per_s2, "accel_u_mm_per_s2",
                             &I::scaling_accel_u_mm_per_s2));
  ROTSYNC_TRY(read_object_if(top, "lag", out, "model", &I::lag_model, "verdict", &I::lag_verdict,
                             "tau_s", &I::tau_s, "tau_upper95_s", &I::tau_upper95_s));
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
