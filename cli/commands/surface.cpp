// rotsync surface SCAN: straightness and step height of scanned profiles (Fig. 5-6).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "commands/commands.hpp"
#include "rotsync/analysis/surface.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/version.hpp"

namespace rotsync::cli {
namespace {

struct SurfaceOptions {
  std::string scan;
  std::string format = "points";
  std::string z_unit = "mm";
  std::string dx = "1";
  std::string x0 = "0";
  std::string reversal_x;
  std::string transition = "10";
  std::string out = "out";
  bool plots = false;
};

int run(const SurfaceOptions& o) {
  analysis::ScanOptions so;
  if (o.format == "rows") so.format = analysis::ScanFormat::Rows;
  else if (o.format != "points") {
    return report_error(Error{ErrorCode::InvalidArgument,
                              fmt::format("--format must be points or rows (got '{}')", o.format)});
  }
  if (o.z_unit == "um") so.z_unit_mm = 1e-3;
  else if (o.z_unit != "mm") {
    return report_error(Error{ErrorCode::InvalidArgument,
                              fmt::format("--z-unit must be mm or um (got '{}')", o.z_unit)});
  }
  auto dx = parse_number("--dx", o.dx, "a spacing in (0, 1e4] mm");
  if (!dx) return report_error(dx.error());
  if (!(*dx > 0 && *dx <= 1e4)) {
    return report_error(Error{ErrorCode::InvalidArgument, fmt::format("--dx must be in (0, 1e4] mm (got {})", *dx)});
  }
  so.dx_mm = *dx;
  auto x0 = parse_number("--x0", o.x0, "a position in mm");
  if (!x0) return report_error(x0.error());
  so.x0_mm = *x0;
  analysis::StepOptions st;
  auto tr = parse_number("--transition", o.transition, "a width in [0, 1e4] mm");
  if (!tr) return report_error(tr.error());
  if (!(*tr >= 0 && *tr <= 1e4)) {
    return report_error(Error{ErrorCode::InvalidArgument, fmt::format("--transition must be in [0, 1e4] mm (got {})", *tr)});
  }
  st.transition_mm = *tr;
  if (!o.reversal_x.empty()) {
    auto xr = parse_number("--reversal-x", o.reversal_x, "a position in mm");
    if (!xr) return report_error(xr.error());
    st.reversal_x_mm = *xr;
  }
  auto profiles = analysis::read_scan(o.scan, so);
  if (!profiles) return report_error(profiles.error());
  std::vector<analysis::ProfileResult> res;
  for (const auto& p : *profiles) {
    auto r = analysis::analyze_profile(p, st);
    if (!r) {
      Error e = r.error();
      e.where = SourcePos{o.scan, p.source_line, 1};
      return report_error(e);
    }
    res.push_back(*r);
  }
  const std::filesystem::path target(o.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed
  std::string csv = "profile,y_mm,points,straightness_ls_um,straightness_mz_um,reversal_x_mm,step_um,"
                    "slope_left_um_per_mm,slope_right_um_per_mm\n";
  nlohmann::json j = nlohmann::json::array();
  std::printf("%7s %9s %6s %10s %10s %10s\n", "profile", "y mm", "points", "LS um", "MZ um", "step um");
  for (std::size_t i = 0; i < res.size(); ++i) {
    const auto& r = res[i];
    auto um = [](const std::optional<double>& v) {
      return v ? fmt::format("{:.4f}", *v * 1e3) : std::string();
    };
    csv += fmt::format("{},{:.6g},{},{:.4f},{:.4f},{:.6g},{},{},{}\n", i + 1, r.y_mm, r.points,
                       r.straightness_ls_mm * 1e3, r.straightness_mz_mm * 1e3, r.reversal_x_mm,
                       um(r.step_mm), r.left ? um(r.left->slope) : "", r.right ? um(r.right->slope) : "");
    std::printf("%7zu %9.3f %6zu %10.4f %10.4f %10s\n", i + 1, r.y_mm, r.points,
                r.straightness_ls_mm * 1e3, r.straightness_mz_mm * 1e3,
                r.step_mm ? fmt::format("{:+.4f}", *r.step_mm * 1e3).c_str() : "-");
    nlohmann::json e;
    e["profile"] = i + 1;
    e["y_mm"] = r.y_mm;
    e["points"] = r.points;
    e["straightness_ls_mm"] = r.straightness_ls_mm;
    e["straightness_mz_mm"] = r.straightness_mz_mm;
    e["reversal_x_mm"] = r.reversal_x_mm;
    e["transition_mm"] = st.transition_mm;
    e["step_mm"] = r.step_mm ? nlohmann::json(*r.step_mm) : nlohmann::json(nullptr);
    if (!r.note.empty()) e["note"] = r.note;
    e["scan_file"] = o.scan;
    e["rotsync_version"] = std::string(k_version);
    j.push_back(e);
  }
  if (auto c = report::write_file_atomic(dir / "surface.csv", csv); !c) return report_error(c.error());
  if (auto c = report::write_file_atomic(dir / "surface_summary.json", j.dump(2) + "\n"); !c) {
    return report_error(c.error());
  }
  if (o.plots) {
    // Like Fig. 6: each profile (um) against x with the lines fitted either side.
    report::Figure fig;
    for (std::size_t i = 0; i < profiles->size() && i < 6; ++i) {
      const auto& p = (*profiles)[i];
      const auto& r = res[i];
      report::Panel panel;
      panel.title = fmt::format("Profile {} (y = {:.3f} mm): step {} um", i + 1, p.y_mm,
                                r.step_mm ? fmt::format("{:+.3f}", *r.step_mm * 1e3) : "-");
      panel.x_label = "x (mm)";
      // Tilt removed (the mean slope of the two fits), as the step is what matters.
      const double a = r.left && r.right ? 0.5 * (r.left->slope + r.right->slope) : 0.0;
      panel.y_label = "height z - tilt (um)";
      report::Curve c{"measured", p.x_mm, {}};
      for (std::size_t k = 0; k < p.z_mm.size(); ++k) c.y.push_back((p.z_mm[k] - a * p.x_mm[k]) * 1e3);
      panel.curves.push_back(c);
      const auto [mn, mx] = std::minmax_element(p.x_mm.begin(), p.x_mm.end());
      for (const auto& [line, lo, hi, name] :
           {std::tuple{r.left, *mn, r.reversal_x_mm, "fit left"},
            std::tuple{r.right, r.reversal_x_mm, *mx, "fit right"}}) {
        if (!line) continue;
        panel.curves.push_back(report::Curve{
            name, {lo, hi}, {(line->at(lo) - a * lo) * 1e3, (line->at(hi) - a * hi) * 1e3}});
      }
      fig.panels.push_back(panel);
    }
    if (auto w = report::write_figure(fig, dir / "fig_surface"); !w) return report_error(w.error());
  }
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  if (o.plots) std::printf("wrote %s.png and .svg\n", (target / "fig_surface").c_str());
  std::printf("heights along z; LS = least-squares straightness, MZ = minimum zone; "
              "step = right line - left line at x = reversal\nwrote %s and %s\n",
              (target / "surface.csv").c_str(), (target / "surface_summary.json").c_str());
  return k_exit_ok;
}

}  // namespace

void add_surface_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<SurfaceOptions>();
  CLI::App* sub = app.add_subcommand(
      "surface", "Straightness and step height of scanned profiles of the test piece (Fig. 5-6)");
  sub->add_option("SCAN", o->scan, "Scan file")->required();
  sub->add_option("--format", o->format, "points (rows 'x y z', a profile per y) or rows (a profile per line)")
      ->capture_default_str();
  sub->add_option("--z-unit", o->z_unit, "Unit of the heights: mm or um")->capture_default_str();
  sub->add_option("--dx", o->dx, "Spacing of the rows format, mm")->capture_default_str();
  sub->add_option("--x0", o->x0, "First x of the rows format, mm")->capture_default_str();
  sub->add_option("--reversal-x", o->reversal_x, "x of the reversal, mm (default: middle of each profile)");
  sub->add_option("--transition", o->transition, "Width left out around the reversal, mm")->capture_default_str();
  sub->add_option("--out", o->out, "Output directory")->capture_default_str();
  sub->add_flag("--plots", o->plots, "Also draw fig_surface.png/.svg (like Fig. 6)");
  sub->callback([o, &action] { action = [o] { return run(*o); }; });
}

}  // namespace rotsync::cli
