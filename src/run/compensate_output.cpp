// What `rotsync compensate` writes: the program, summary.json (kind "compensate"), the
// printed table, the figure (the paper's Fig. 14b with the compensated curve overlaid).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/axis_loads_json.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/run/compensate.hpp"

namespace rotsync::run {
namespace {

nlohmann::json curve_json(const std::vector<double>& s, const std::vector<double>& e) {
  // At most ~2000 points that keep every local extreme.
  const std::vector<std::size_t> keep = report::decimation_indices(s, {&e}, 500);
  nlohmann::json j = {{"s_mm", nlohmann::json::array()}, {"error_mm", nlohmann::json::array()}};
  for (std::size_t i : keep) {
    j["s_mm"].push_back(s[i]);
    j["error_mm"].push_back(e[i]);
  }
  return j;
}

nlohmann::json opt(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

/// A quantity of the original program ("before") and of the compensated one ("after"), with
/// `more` keys of it.
nlohmann::json before_after(nlohmann::json before, nlohmann::json after,
                            nlohmann::json more = nlohmann::json::object()) {
  more["before"] = std::move(before);
  more["after"] = std::move(after);
  return more;
}

}  // namespace

std::string compensate_summary_json(const CompensateOutput& what, const CompensateRequest& req,
                                    const CompensateReport& rep) {
  nlohmann::json j;
  j["kind"] = "compensate";
  j["program"] = what.program;
  j["compensated_program"] = what.written;
  j["dialect"] = std::string(nc::to_string(rep.dialect));
  j["machine"] = what.machine;
  j["control"] = what.control;
  j["target"] = to_string(rep.target);
  j["settings"] = {{"block_ms", req.block_s * 1e3},
                   {"block_mm", opt(req.block_mm)},
                   {"rotary_tolerance_deg", rad_to_deg(req.rotary_tolerance_rad)},
                   {"decimals", req.decimals},
                   {"model_uncertainty", req.model_uncertainty},
                   {"robust", req.robust},
                   {"max_iterations", req.max_iterations},
                   {"regularisation", req.regularisation}};
  j["contour_error_mm"] = before_after(rep.error_before_mm, rep.error_after_mm,
                                       {{"worst_before", opt(rep.worst_before_mm)},
                                        {"worst_after", opt(rep.worst_after_mm)},
                                        {"models", rep.models},
                                        {"after_t_s", rep.error_after_t_s},
                                        {"after_s_mm", rep.error_after_s_mm},
                                        {"target", rep.target_error_mm}});
  j["motion_time_s"] = before_after(rep.motion_time_before_s, rep.motion_time_after_s,
                                    {{"filter_length", rep.filter_length_s}});
  j["blocks"] = before_after(
      rep.blocks_before, rep.blocks_after,
      {{"sections", rep.sections}, {"block_s", rep.block_s}, {"block_rate_hz", rep.block_rate_hz}});
  j["changes"] = {{"max_tip_change_mm", rep.max_change_mm},
                  {"max_tip_change_line", rep.max_change_line},
                  {"max_rotary_change_deg", rad_to_deg(rep.max_rotary_change_rad)},
                  {"rotary_blend_mm", rep.blend_mm},
                  {"rotary_blend_change_deg", rad_to_deg(rep.rotary_change_rad)}};
  j["cut_load_ratio"] = rep.cut_load_ratio;
  j["target_stretch"] = rep.target_stretch;
  j["axis_loads"] = before_after(report::axis_loads_json(rep.loads_before),
                                 report::axis_loads_json(rep.loads_after),
                                 {{"target", report::axis_loads_json(rep.loads_target)}});
  nlohmann::json its = nlohmann::json::array();
  for (const CompensateIteration& it : rep.iterations) {
    its.push_back({{"error_mm", it.error_mm}, {"joint_residual", it.joint_residual}});
  }
  j["iterations"] = its;
  j["curves"] =
      before_after(curve_json(rep.curve.s_before_mm, rep.curve.before_mm),
                   curve_json(rep.curve.s_after_mm, rep.curve.after_mm),
                   {{"worst_after", curve_json(rep.curve.s_worst_mm, rep.curve.worst_mm)}});
  return j.dump(2) + "\n";
}

std::string compensate_table(const CompensateOutput& what, const CompensateReport& rep) {
  auto um = [](double mm) { return fmt::format("{:.4f} mm", mm); };
  std::string t = fmt::format("{} -> {} ({}, target {}, {})\n", what.program, what.written,
                              nc::to_string(rep.dialect), to_string(rep.target), what.control);
  t += fmt::format("{:<28}{:>16}{:>16}\n", "", "original", "compensated");
  t += fmt::format("{:<28}{:>16}{:>16}\n", "contour error, nominal", um(rep.error_before_mm),
                   um(rep.error_after_mm));
  if (rep.worst_after_mm) {
    t += fmt::format("{:<28}{:>16}{:>16}\n",
                     fmt::format("contour error, worst of {}", rep.models - 1),
                     um(*rep.worst_before_mm), um(*rep.worst_after_mm));
  }
  t += fmt::format("{:<28}{:>16}{:>16}\n", "motion time",
                   fmt::format("{:.3f} s", rep.motion_time_before_s),
                   fmt::format("{:.3f} s", rep.motion_time_after_s));
  t += fmt::format("{:<28}{:>16}{:>16}\n", "motion blocks", rep.blocks_before, rep.blocks_after);
  t += fmt::format("{:<28}{:>16}{:>16}\n", "largest axis load / limit",
                   fmt::format(
                       "{:.0f} %", 100.0 *
                                       [&] {
                                         double r = 0.0;
                                         for (const auto& a : rep.loads_before.axis)
                                           r = std::max(r, a.worst_ratio());
                                         return r;
                                       }()),
                   fmt::format(
                       "{:.0f} %", 100.0 * [&] {
                         double r = 0.0;
                         for (const auto& a : rep.loads_after.axis)
                           r = std::max(r, a.worst_ratio());
                         return r;
                       }()));
  t += fmt::format("{:<28}{:>16}{:>16}\n", "  over the cuts", "",
                   fmt::format("{:.0f} %", 100.0 * rep.cut_load_ratio));
  t += fmt::format(
      "blocks of {:.3f} ms ({:.0f} blocks/s) in {} cut(s); largest change of a point "
      "{:.4f} mm (line {}), {:.4f} deg; rotary blend over {:.1f} mm ({:.3f} deg){}; {} "
      "full-model runs\n",
      rep.block_s * 1e3, rep.block_rate_hz, rep.sections, rep.max_change_mm, rep.max_change_line,
      rad_to_deg(rep.max_rotary_change_rad), rep.blend_mm, rad_to_deg(rep.rotary_change_rad),
      rep.target_stretch > 1.0
          ? fmt::format(", the target's chain x{:.3f} (axis limits)", rep.target_stretch)
          : std::string(),
      rep.iterations.size());
  for (const std::string& v : rep.loads_after.violations) t += "after: " + v + "\n";
  return t;
}

Result<bool> write_compensate_output(const std::filesystem::path& dir, const CompensateOutput& what,
                                     const CompensateRequest& req, const CompensateReport& rep) {
  ROTSYNC_TRY(report::write_file_atomic(dir / what.written, rep.text));
  ROTSYNC_TRY(
      report::write_file_atomic(dir / "summary.json", compensate_summary_json(what, req, rep)));
  if (!report::plots_available()) return false;
  auto to_um = [](std::vector<double> v) {
    for (double& x : v) x *= 1e3;
    return v;
  };
  report::Figure fig;
  report::Panel all{"Contour error along the path (the paper's Fig. 14b)",
                    "path length s, mm",
                    "contour error, um",
                    {}};
  all.curves.push_back({"original", rep.curve.s_before_mm, to_um(rep.curve.before_mm)});
  all.curves.push_back({"compensated", rep.curve.s_after_mm, to_um(rep.curve.after_mm)});
  fig.panels.push_back(all);
  report::Panel after{"Compensated program", "path length s, mm", "contour error, um", {}};
  after.curves.push_back({"nominal model", rep.curve.s_after_mm, to_um(rep.curve.after_mm)});
  if (!rep.curve.worst_mm.empty()) {
    after.curves.push_back(
        {"worst perturbed model", rep.curve.s_worst_mm, to_um(rep.curve.worst_mm)});
  }
  fig.panels.push_back(after);
  ROTSYNC_TRY(report::write_figure(fig, dir / "compensate"));
  return true;
}

}  // namespace rotsync::run
