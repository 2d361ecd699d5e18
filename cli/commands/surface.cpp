// rotsync surface SCAN: straightness and step height of scanned profiles (Fig. 5-6).
#include "rotsync/analysis/surface.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <utility>

#include "commands/commands.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/scan.hpp"
#include "rotsync/report/surface_report.hpp"

namespace rotsync::cli {
namespace {

struct SurfaceOptions {
  std::string scan;
  std::string format = "auto";
  std::string z_unit = "mm";
  std::optional<double> pitch;  ///< mm
  double x0 = 0;                ///< mm
  std::optional<int> skip_rows;
  std::string separator = "auto";
  std::string decimal = "auto";
  std::string invalid = "default";
  double y_tol = 0.05;  ///< mm
  std::string outliers = "none";
  std::optional<double> reversal_x;  ///< mm
  double transition = 10;            ///< mm
  std::string out = "out";
  bool plots = false;
};

Error bad(std::string msg) { return Error{ErrorCode::InvalidArgument, std::move(msg)}; }

/// The reader's options (their ranges are the reader's, named by field in its errors).
Result<report::ScanOptions> scan_options(const SurfaceOptions& o) {
  report::ScanOptions so;
  using report::ScanFormat, report::ScanSeparator;
  auto format = parse_choice(
      "--format", o.format,
      {ScanFormat::Auto, ScanFormat::Points, ScanFormat::Xz, ScanFormat::Column, ScanFormat::Rows});
  if (!format) return Unexpected{format.error()};
  so.format = *format;
  auto separator =
      parse_choice("--separator", o.separator,
                   {ScanSeparator::Auto, ScanSeparator::Comma, ScanSeparator::Semicolon,
                    ScanSeparator::Tab, ScanSeparator::Whitespace});
  if (!separator) return Unexpected{separator.error()};
  so.separator = *separator;
  if (o.decimal != "auto" && o.decimal != "point" && o.decimal != "comma") {
    return Unexpected{
        bad(fmt::format("--decimal must be auto, point or comma (got '{}')", o.decimal))};
  }
  if (o.decimal != "auto") so.decimal_comma = o.decimal == "comma";
  if (o.z_unit == "um")
    so.z_unit_mm = 1e-3;
  else if (o.z_unit != "mm")
    return Unexpected{bad(fmt::format("--z-unit must be mm or um (got '{}')", o.z_unit))};
  if (o.pitch) so.dx_mm = *o.pitch;
  so.x0_mm = o.x0;
  so.skip_rows = o.skip_rows;
  if (o.invalid == "none")
    so.invalid.clear();
  else if (o.invalid != "default") {
    auto v = parse_number_list("--invalid", o.invalid,
                               "numbers (raw values of no reading), 'default' or 'none'");
    if (!v) return Unexpected{v.error()};
    so.invalid = *v;
  }
  so.y_tolerance_mm = o.y_tol;
  return so;
}

/// The step analysis's options, validated.
Result<analysis::StepOptions> step_options(const SurfaceOptions& o) {
  analysis::StepOptions st;
  if (o.outliers.rfind("mad:", 0) == 0) {
    auto k = parse_number("--outliers", o.outliers.substr(4), "mad:K, K a number");
    if (!k) return Unexpected{k.error()};
    st.outlier_mad_k = *k;
  } else if (o.outliers != "none") {
    return Unexpected{bad(fmt::format("--outliers must be none or mad:K (got '{}')", o.outliers))};
  }
  st.transition_mm = o.transition;
  st.reversal_x_mm = o.reversal_x;
  ROTSYNC_TRY(analysis::validate(st));
  return st;
}

int run(const SurfaceOptions& o) {
  auto so = scan_options(o);
  if (!so) return report_error(so.error());
  auto st = step_options(o);  // before reading
  if (!st) return report_error(st.error());
  auto scan = report::read_scan_data(o.scan, *so);
  if (!scan) return report_error(scan.error());
  if (!o.pitch &&
      (scan->format == report::ScanFormat::Column || scan->format == report::ScanFormat::Rows)) {
    return report_error(
        bad(fmt::format("{}: the scan has the {} layout (z values only); give their x spacing with "
                        "--pitch MM (and --x0 for the first x)",
                        o.scan, report::to_string(scan->format))));
  }
  report::SurfaceReport rep{o.scan, std::move(*scan), {}, o.outliers, st->transition_mm};
  for (const auto& p : rep.scan.profiles) {
    auto r = analysis::analyze_profile(p, *st);
    if (!r) {
      Error e = r.error();
      e.where = SourcePos{o.scan, p.source_line, 1};
      return report_error(e);
    }
    rep.results.push_back(*r);
  }
  std::size_t rejected = 0;
  for (const auto& r : rep.results) rejected += r.outlier_x_mm.size();
  const report::ScanData& sd = rep.scan;
  std::printf(
      "read %s: layout %s%s, separator %s%s, %d header line%s, %zu data rows, %zu points kept; "
      "dropped %zu invalid-marker and %zu NaN/blank values\n",
      o.scan.c_str(), report::to_string(sd.format),
      so->format == report::ScanFormat::Auto ? " (auto)" : "", report::to_string(sd.separator),
      sd.decimal_comma ? ", decimal comma" : "", sd.header_lines, sd.header_lines == 1 ? "" : "s",
      sd.rows, sd.points, sd.invalid_points, sd.blank_points);
  std::printf("outliers: %s%s\n", o.outliers.c_str(),
              st->outlier_mad_k
                  ? fmt::format(", {} point{} rejected", rejected, rejected == 1 ? "" : "s").c_str()
                  : "");
  const std::filesystem::path target(o.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed
  std::fputs(report::surface_table(rep).c_str(), stdout);
  const std::pair<const char*, std::string> files[] = {
      {"surface.csv", report::surface_csv(rep)},
      {"surface_summary.json", report::surface_summary_json(rep)}};
  for (const auto& [name, text] : files) {
    if (auto c = report::write_file_atomic(dir / name, text); !c) return report_error(c.error());
  }
  if (o.plots) {
    if (auto w = report::write_figure(report::surface_figure(rep), dir / "fig_surface"); !w) {
      return report_error(w.error());
    }
  }
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  if (o.plots) std::printf("wrote %s.png and .svg\n", (target / "fig_surface").c_str());
  std::printf(
      "heights along z; LS = least-squares straightness, MZ = minimum zone; "
      "step = right line - left line at x = reversal\nwrote %s and %s\n",
      (target / "surface.csv").c_str(), (target / "surface_summary.json").c_str());
  return k_exit_ok;
}

void declare(CLI::App& sub, SurfaceOptions& o) {
  sub.description("Straightness and step height of scanned profiles of the test piece (Fig. 5-6)");
  sub.add_option("SCAN", o.scan, "Scan file")->type_name("FILE")->required();
  add_text(sub, "--format", o.format,
           "auto (from the first data line: 3 fields points, 2 xz, 1 column, more rows), points "
           "(rows 'x y z', a profile per y), xz (rows 'x z'), column (one z per row) or rows (a "
           "profile per line)",
           "NAME");
  add_text(sub, "--z-unit", o.z_unit, "Unit of the heights: mm or um", "UNIT");
  add_number(sub, "--pitch,--dx", o.pitch,
             "x spacing of the column and rows layouts, mm, in (0, 1e4] (required for them)", "MM");
  add_number(sub, "--x0", o.x0, "First x of the column and rows layouts, mm", "MM");
  add_whole(sub, "--skip-rows", o.skip_rows,
            "Header lines to skip, 0 .. 1e6 (default: auto-detected)", "N");
  add_text(sub, "--separator", o.separator, "auto, comma, semicolon, tab or whitespace", "NAME");
  add_text(sub, "--decimal", o.decimal,
           "Decimal mark: auto (comma with a semicolon separator), point or comma", "NAME");
  add_text(sub, "--invalid", o.invalid,
           "Raw values meaning no reading, comma-separated; 'default' (+-99999.9999, +-999999) or "
           "'none'",
           "LIST");
  add_number(sub, "--y-tol", o.y_tol,
             "Points layout: rows within this in y are one profile, mm, in [0, 1e4]", "MM");
  add_text(sub, "--outliers", o.outliers,
           "none or mad:K (reject |r - median| > K*1.4826*MAD, K in [1, 100])", "none|mad:K");
  add_number(sub, "--reversal-x", o.reversal_x,
             "x of the reversal, mm (default: middle of each profile)", "MM");
  add_number(sub, "--transition", o.transition,
             "Width left out around the reversal, mm, in [0, 1e4]", "MM");
  add_text(sub, "--out", o.out, "Output directory", "DIR");
  sub.add_flag("--plots", o.plots, "Also draw fig_surface.png/.svg (like Fig. 6)");
}

}  // namespace

void add_surface_command(CLI::App& app, Action& action) {
  add_command(app, action, "surface", run, declare);
}

}  // namespace rotsync::cli
