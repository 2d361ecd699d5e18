#include "rotsync/report/analyze_report.hpp"

#include <fmt/format.h>

#include "rotsync/report/series.hpp"
#include "rotsync/version.hpp"

namespace rotsync::report {
namespace {

/// The largest |contour error| of a run against the nominal path: its value, time and place.
void put_max_error(nlohmann::json& j, const SimStats& st) {
  j["max_abs_contour_error_mm"] = st.max_abs_error_mm;
  j["max_abs_contour_error_time_s"] = st.max_abs_error_t_s;
  j["max_abs_contour_error_s_mm"] = st.max_abs_error_s_mm;
}

/// Where the log's record came from: the log file, its rows, its time of t = 0.
void put_log_origin(nlohmann::json& j, const AnalyzeReport& r) {
  j["source"] = "log";
  j["scheme"] = "log";
  j["log_file"] = r.log_file;
  j["log_rows"] = r.rows;
  j["t0_s"] = r.t0_s;
}

/// The log against a nominal path that is not a reversal test.
nlohmann::json log_record(const AnalyzeReport& r) {
  const SimStats& st = r.log_stats;
  nlohmann::json j;
  put_log_origin(j, r);
  j["feed_mm_per_min"] = r.nominal_feed_mm_min;
  put_max_error(j, st);
  j["max_abs_contour_error_line"] = st.max_abs_error_line;
  j["max_abs_contour_error_block_number"] = st.max_abs_error_block >= 0
                                                ? nlohmann::json(st.max_abs_error_block)
                                                : nlohmann::json(nullptr);
  j["log_rows_read"] = r.rows_read;
  j["log_layout"] = {{"format", r.layout_format}, {"notes", r.layout_notes}};
  j["log_warnings"] = r.log_warnings;
  j["log_rows_analysed"] = st.cycles;
  j["rows_kept"] = r.feed_moves_only ? "feed moves of the program" : "all rows";
  j["tool_length_mm"] = r.machine.tool_length_mm;
  j["nominal_length_mm"] = r.nominal_length_mm;
  j["machine"] = r.machine.name;
  if (const auto key = series_key(r.series_file); !key.empty()) j[std::string(key)] = r.series_file;
  j["rotsync_version"] = std::string(k_version);
  return j;
}

/// The reversal test's records, the log's first.
nlohmann::json reversal_records(const AnalyzeReport& r) {
  nlohmann::json runs = nlohmann::json::parse(reversal_summary_json(r.reversal));
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (i > 0) {
      runs[i]["source"] = "simulation";
      continue;
    }
    put_log_origin(runs[i], r);
    runs[i]["predicted"] = predicted_record(std::nullopt);
  }
  return runs;
}

nlohmann::json linuxcnc_record(const AnalyzeLinuxcncRun& m) {
  nlohmann::json j;
  j["source"] = "linuxcnc model";
  j["scheme"] = "linuxcnc";
  j["program"] = m.program;
  j["ini"] = m.ini;
  j["cycles"] = m.cycles;
  j["motion_time_s"] = m.motion_time_s;
  put_max_error(j, m.stats);
  j["max_abs_joint_difference_to_log_mm"] = m.joint_difference_mm;
  j["max_abs_joint_difference_to_log_deg"] = rad_to_deg(m.joint_difference_rad);
  j["compared_cycles"] = m.compared_cycles;
  j["series_csv"] = m.series_file;
  j["warnings"] = m.warnings;
  j["feed_mm_per_min"] = m.feed_mm_per_min;
  return j;
}

}  // namespace

std::string analyze_summary_json(const AnalyzeReport& r) {
  nlohmann::json summary =
      r.reversal.empty() ? nlohmann::json::array({log_record(r)}) : reversal_records(r);
  if (r.linuxcnc) summary.push_back(linuxcnc_record(*r.linuxcnc));
  return summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

std::string analyze_table(const AnalyzeReport& r) {
  std::string out;
  if (!r.reversal.empty()) {
    std::string table = reversal_table(r.reversal);
    // Row 1 is the log: "log" in its scheme column (the table writes the scheme's name).
    if (const std::size_t nl = table.find('\n'); nl != std::string::npos) {
      if (const std::size_t k = table.find("    mcs", nl); k != std::string::npos)
        table.replace(k, 7, "    log");
    }
    out =
        table + fmt::format("row 1: the log ({} rows, t0 = {:.6f} s); other rows: the simulation\n",
                            r.rows, r.t0_s);
  } else {
    const SimStats& st = r.log_stats;
    const std::string at_line =
        st.max_abs_error_line <= 0 ? std::string()
        : st.max_abs_error_block >= 0
            ? fmt::format(", line {} N{}", st.max_abs_error_line, st.max_abs_error_block)
            : fmt::format(", line {}", st.max_abs_error_line);
    out = fmt::format(
        "{} log rows ({} analysed), max |contour error| {:.6f} mm at t = {:.4f} s (s = {:.3f} "
        "mm{})\n",
        r.rows_read, st.cycles, st.max_abs_error_mm, st.max_abs_error_t_s, st.max_abs_error_s_mm,
        at_line);
  }
  if (r.linuxcnc) {
    const AnalyzeLinuxcncRun& m = *r.linuxcnc;
    out += fmt::format(
        "LinuxCNC model: max |contour error| {:.6f} mm; joints vs the log (aligned at motion "
        "start, {} cycles): max {:.3g} mm, {:.3g} deg\n",
        m.stats.max_abs_error_mm, m.compared_cycles, m.joint_difference_mm,
        rad_to_deg(m.joint_difference_rad));
  }
  return out;
}

nlohmann::json machine_parameters_json(const kinematics::Machine& m) {
  nlohmann::json j;
  j["name"] = m.name;
  j["description"] = m.description;
  j["tool_length_mm"] = m.tool_length_mm;
  for (const auto& r : m.rotary) {
    j["rotary"].push_back({{"name", std::string(1, r.name)},
                           {"mount", r.mount == kinematics::Mount::Table ? "table" : "head"},
                           {"direction", {r.direction.x(), r.direction.y(), r.direction.z()}},
                           {"centre_mm", {r.centre.x(), r.centre.y(), r.centre.z()}}});
  }
  return j;
}

}  // namespace rotsync::report
