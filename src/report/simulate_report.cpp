#include "rotsync/report/simulate_report.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "json_text.hpp"
#include "rotsync/named.hpp"
#include "rotsync/report/axis_loads_json.hpp"
#include "rotsync/report/reversal_report.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/version.hpp"

namespace rotsync::report {

namespace {

using Quantity = analysis::LimitExceedance::Quantity;
constexpr Named<Quantity> k_quantities[] = {{Quantity::Velocity, "velocity"},
                                            {Quantity::Accel, "accel"},
                                            {Quantity::Jerk, "jerk"},
                                            {Quantity::Travel, "travel"}};

std::string_view quantity_name(Quantity q) { return name_of(k_quantities, q, "velocity"); }

std::string_view limit_unit(analysis::LimitExceedance::Quantity q, bool rotary) {
  using Q = analysis::LimitExceedance::Quantity;
  switch (q) {
    case Q::Velocity:
      return rotary ? "deg/s" : "mm/s";
    case Q::Accel:
      return rotary ? "deg/s^2" : "mm/s^2";
    case Q::Jerk:
      return rotary ? "deg/s^3" : "mm/s^3";
    case Q::Travel:
      return rotary ? "deg" : "mm";
  }
  return "";
}

/// The run's own record: the reversal test's, the near-singularity test's or the generic one.
nlohmann::json run_record(const SimulateReport& r, const SimulateRun& run) {
  nlohmann::json j;
  if (run.reversal) {
    ReversalRun rr;
    rr.test = *r.reversal_test;
    rr.scheme = run.scheme;
    rr.filter = r.run_filter;
    rr.machine = r.machine;
    rr.summary = *run.reversal;
    rr.series_file = run.series_file;
    j = nlohmann::json::parse(reversal_summary_json({rr}))[0];
    j["reversal_test"] = true;
  } else if (run.singularity && r.singularity_test) {
    SingularityReport one = *r.singularity_test;  // this run only
    one.runs = {{run.scheme, *run.singularity, run.series_file}};
    const auto full = nlohmann::json::parse(singularity_summary_json(one));
    j = full["runs"][0];
    j["reversal_test"] = false;
    j["singularity_test"] = full["test"];
    j["cycle_s"] = full["cycle_s"];
    j["fir_s"] = full["fir_s"];
    j["machine"] = r.machine;
    j["rotsync_version"] = std::string(k_version);
  } else {
    j["scheme"] = std::string(to_string(run.scheme));
    j["max_abs_contour_error_mm"] = run.stats.max_abs_error_mm;
    j["max_abs_contour_error_time_s"] = run.stats.max_abs_error_t_s;
    j["reversal_test"] = false;
    j["cycle_s"] = r.filter.cycle_s;
    j["fir_s"] = smoothing::effective_time_constants(r.run_filter);
    j["machine"] = r.machine;
    if (const auto key = series_key(run.series_file); !key.empty())
      j[std::string(key)] = run.series_file;
    j["rotsync_version"] = std::string(k_version);
  }
  return j;
}

/// Every exceedance of an axis limit: [{axis, quantity, value, limit, unit, time_s, line,
/// rapid}], rotary axes in degrees.
nlohmann::json limit_violations_json(const analysis::AxisLoads& loads) {
  nlohmann::json out = nlohmann::json::array();
  for (const analysis::LimitExceedance& e : loads.exceedances) {
    const analysis::AxisLoad& a = loads.axis[e.axis];
    const double k = a.rotary ? rad_to_deg(1.0) : 1.0;
    out.push_back({{"axis", a.name},
                   {"quantity", quantity_name(e.quantity)},
                   {"value", e.value * k},
                   {"limit", e.limit * k},
                   {"unit", limit_unit(e.quantity, a.rotary)},
                   {"time_s", e.t_s},
                   {"line", e.line},
                   {"rapid", e.rapid}});
  }
  return out;
}

nlohmann::json worst_blocks_json(const std::vector<analysis::BlockError>& blocks) {
  nlohmann::json out = nlohmann::json::array();
  for (const analysis::BlockError& b : blocks) {
    out.push_back({{"line", b.line},
                   {"block_number",
                    b.block_number >= 0 ? nlohmann::json(b.block_number) : nlohmann::json(nullptr)},
                   {"time_s", b.t_s},
                   {"error_mm", b.error_mm}});
  }
  return out;
}

std::string at_line(int line, int block_number) {
  return block_number >= 0 ? fmt::format("{} N{}", line, block_number) : fmt::format("{}", line);
}

/// The worst blocks and the exceeded limits of one run, as indented tables.
std::string run_details(const SimulateRun& run) {
  std::string out;
  const std::string scheme(to_string(run.scheme));
  if (!run.worst_blocks.empty()) {
    out += fmt::format("worst blocks ({}):\n{:>14} {:>10} {:>12}\n", scheme, "line", "at t s",
                       "|e| mm");
    for (const analysis::BlockError& b : run.worst_blocks) {
      out += fmt::format("{:>14} {:>10.3f} {:>12.6f}\n", at_line(b.line, b.block_number), b.t_s,
                         b.error_mm);
    }
  }
  const auto& ex = run.loads.exceedances;
  if (ex.empty()) {
    out += fmt::format("axis limits ({}): within\n", scheme);
    return out;
  }
  out += fmt::format(
      "axis limits ({}): {} exceeded\n{:>6} {:>9} {:>12} {:>12} {:<8} {:>10} "
      "{:>7} {}\n",
      scheme, ex.size(), "axis", "quantity", "value", "limit", "unit", "at t s", "line", "move");
  for (std::size_t i = 0; i < ex.size() && i < k_printed_violations; ++i) {
    const analysis::LimitExceedance& e = ex[i];
    const analysis::AxisLoad& a = run.loads.axis[e.axis];
    const double k = a.rotary ? rad_to_deg(1.0) : 1.0;
    out += fmt::format("{:>6} {:>9} {:>12.6g} {:>12.6g} {:<8} {:>10.3f} {:>7} {}\n", a.name,
                       quantity_name(e.quantity), e.value * k, e.limit * k,
                       limit_unit(e.quantity, a.rotary), e.t_s, e.line, e.rapid ? "rapid" : "feed");
  }
  if (ex.size() > k_printed_violations) {
    out += fmt::format("{:>6} ... and {} more (summary.json: limit_violations)\n", "",
                       ex.size() - k_printed_violations);
  }
  return out;
}

}  // namespace

SingularityReport simulate_singularity(const SimulateReport& r) {
  SingularityReport s;
  if (r.singularity_test) s = *r.singularity_test;
  s.runs.clear();
  for (const auto& run : r.runs) {
    if (!run.reversal && run.singularity && r.singularity_test) {
      s.runs.push_back({run.scheme, *run.singularity, run.series_file});
    }
  }
  return s;
}

std::string simulate_summary_json(const SimulateReport& r) {
  nlohmann::json warnings = nlohmann::json::array();
  for (const auto& w : r.warnings) warnings.push_back(w);
  nlohmann::json modes = nlohmann::json::array();
  for (const auto& [line, code] : r.modes) modes.push_back({{"line", line}, {"code", code}});
  // The program's fields, the same in every run's record.
  const nlohmann::json program = {{"program", r.program},
                                  {"dialect", r.dialect},
                                  {"lines", r.lines},
                                  {"motion_blocks", r.motion_blocks},
                                  {"path_points", r.path_points},
                                  {"path_length_mm", r.path_length_mm},
                                  {"warnings", warnings},
                                  {"rapid_rate_mm_per_min", r.rapid_rate_mm_min},
                                  {"program_modes", modes}};
  nlohmann::json arr = nlohmann::json::array();
  for (const SimulateRun& run : r.runs) {
    nlohmann::json j = run_record(r, run);
    const SimStats& st = run.stats;
    if (st.plan && !j.contains("planned")) {  // tolerances used, deviations
      j["planned"] = plan_stats_json(*st.plan);
    }
    j["max_abs_contour_error_s_mm"] = st.max_abs_error_s_mm;
    // Where in the program: the line (and N number) of the block nearest to the tool there.
    j["max_abs_contour_error_line"] = st.max_abs_error_line;
    j["max_abs_contour_error_block_number"] = st.max_abs_error_block >= 0
                                                  ? nlohmann::json(st.max_abs_error_block)
                                                  : nlohmann::json(nullptr);
    if (st.max_abs_error_act_mm) {  // with a servo: the actual (servo) positions too
      j["max_abs_contour_error_actual_mm"] = *st.max_abs_error_act_mm;
      j["max_abs_contour_error_actual_time_s"] = st.max_abs_error_act_t_s.value_or(0.0);
    }
    j["contour_error"] = run.reversal      ? "signed, along the test's error direction (Eq. 16)"
                         : run.singularity ? "distance of the tool (ball centre) to the programmed "
                                             "path; surface error: its component along the "
                                             "surface normal"
                                           : "distance of the tool tip to the programmed path";
    j.update(program);
    j["motion_time_s"] = st.motion_time_s;
    j["cycles"] = st.cycles;
    j["rapid_cycles_excluded"] = st.rapid_cycles;
    j["axis_loads"] = axis_loads_json(run.loads);
    j["limit_violations"] = limit_violations_json(run.loads);
    j["worst_blocks"] = worst_blocks_json(run.worst_blocks);
    arr.push_back(std::move(j));
  }
  return detail::json_text(arr, 2) + "\n";
}

std::string simulate_table(const SimulateReport& r) {
  std::string table =
      fmt::format("{:>6} {:>12} {:>10} {:>10} {:>10} {:>10} {:>8} {:>10}\n", "scheme", "max|e| mm",
                  "at t s", "before mm", "after mm", "step mm", "at line", "motion s");
  auto opt = [](const std::optional<double>& v) {
    return v ? fmt::format("{:+.6f}", *v) : std::string("-");
  };
  for (const SimulateRun& run : r.runs) {
    const SimStats& st = run.stats;
    table += fmt::format("{:>6} {:>12.6f} {:>10.3f} {:>10} {:>10} {:>10} {:>8} {:>10.3f}\n",
                         to_string(run.scheme), st.max_abs_error_mm, st.max_abs_error_t_s,
                         run.reversal ? opt(run.reversal->plateau_before_mm) : "-",
                         run.reversal ? opt(run.reversal->plateau_after_mm) : "-",
                         run.reversal ? opt(run.reversal->step_mm) : "-",
                         at_line(st.max_abs_error_line, st.max_abs_error_block), st.motion_time_s);
  }
  for (const SimulateRun& run : r.runs) table += run_details(run);
  return table;
}

}  // namespace rotsync::report
