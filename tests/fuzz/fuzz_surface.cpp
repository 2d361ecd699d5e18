// Fuzzer of the surface-scan importer (report/scan.hpp) and profile analysis (analysis/surface.hpp).
// The first byte picks the format (x y z points, one profile per line, auto) and options; the rest is the
// scan text. Properties: no crash, no hang; an error has a message and names the file with
// a line >= 1; every profile read has finite coordinates; the analysis of each profile is an
// error or finite numbers with 0 <= minimum-zone straightness <= least-squares straightness.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rotsync/analysis/surface.hpp"
#include "rotsync/report/scan.hpp"

namespace {

using namespace rotsync;
using namespace rotsync::analysis;
using rotsync::report::ScanFormat;
using rotsync::report::ScanOptions;

[[noreturn]] void die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "PROPERTY VIOLATED: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned sel = data[0];
  ScanOptions opt;
  opt.format = (sel / 32) % 2 ? ScanFormat::Auto : sel % 2 ? ScanFormat::Rows : ScanFormat::Points;
  opt.z_unit_mm = (sel / 2) % 2 ? 1e-3 : 1.0;
  if ((sel / 64) % 2) opt.skip_rows = 1;
  opt.dx_mm = 0.05;
  StepOptions so;
  so.transition_mm = (sel / 4) % 2 ? 0.0 : 2.0;
  if ((sel / 8) % 2) so.reversal_x_mm = 1.0;
  if ((sel / 16) % 2) so.outlier_mad_k = 3.0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto scan = rotsync::report::parse_scan(text, "fuzz.txt", opt);
  if (!scan) {
    const Error& e = scan.error();
    if (e.message.empty()) die("error without a message", e.to_string());
    if (e.where.file != "fuzz.txt" || e.where.line < 1) die("error without a location", e.to_string());
    return 0;
  }
  for (const Profile& p : *scan) {
    if (p.x_mm.size() != p.z_mm.size()) die("x and z of different length", "");
    for (std::size_t i = 0; i < p.x_mm.size(); ++i) {
      if (!std::isfinite(p.x_mm[i]) || !std::isfinite(p.z_mm[i])) die("non-finite point", std::to_string(p.source_line));
    }
    auto r = analyze_profile(p, so);
    if (!r) continue;
    const double ls = r->straightness_ls_mm, mz = r->straightness_mz_mm;
    if (!std::isfinite(ls) || !std::isfinite(mz) || !std::isfinite(r->reversal_x_mm)) {
      die("non-finite straightness", std::to_string(p.source_line));
    }
    // Rounding: both widths are differences of values as large as the profile's z (and the
    // slope times x), so the comparison allows 1e-9 of that scale.
    double scale = 1.0;
    for (std::size_t i = 0; i < p.z_mm.size(); ++i) scale = std::max(scale, std::abs(p.z_mm[i]));
    if (mz < 0.0 || mz > ls * (1 + 1e-9) + 1e-9 * scale) {
      die("minimum zone wider than least squares", std::to_string(p.source_line));
    }
    if (r->step_mm && !std::isfinite(*r->step_mm)) die("non-finite step", std::to_string(p.source_line));
  }
  return 0;
}
