// Fuzzer of the log importer (analysis/log_import.hpp). The first byte picks the mapping
// (LinuxCNC preset, rotsync CSV preset, #N columns with a time column, #N columns with a
// fixed period) and the delimiter; the rest is the log text. Properties: no crash, no hang;
// an error has a message and names the file with a line >= 1; rows read have finite values
// and strictly increasing time, file lines in order; comparing them with a nominal path
// gives finite statistics or an error (never NaN).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "rotsync/analysis/log_import.hpp"

namespace {

using namespace rotsync;
using namespace rotsync::analysis;

[[noreturn]] void die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "PROPERTY VIOLATED: %s\n%s\n", what, detail.c_str());
  std::abort();
}

const Path& nominal() {
  static const Path p = [] {
    std::vector<PathPoint> pts(3);
    pts[0].tip = Vec3(0, 0, 0);
    pts[1].tip = Vec3(10, 0, 0);
    pts[2].tip = Vec3(10, 10, 5);
    for (auto& q : pts) q.feed_mm_s = 10.0;
    return make_path(pts).value_or_throw();
  }();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const kinematics::Machine m = kinematics::paper_machine();
  const unsigned sel = data[0];
  LogMapping map;
  switch (sel % 4) {
    case 0: map = linuxcnc_preset(m); break;
    case 1: map = csv_preset(m); break;
    case 2: {
      auto r = apply_column_spec(linuxcnc_preset(m), "t=#1:ms,X=#2,Y=-#3:um,Z=#4,B=#5:rad,C=#6:deg:offset=1,line=#7", m);
      if (!r) die("column spec rejected", r.error().to_string());
      map = *r;
      map.line.reset();
      break;
    }
    default: {
      auto r = apply_column_spec(csv_preset(m), "X=#1,Y=#2,Z=#3,B=#4,C=#5", m);
      if (!r) die("column spec rejected", r.error().to_string());
      map = *r;
      map.time.reset();
      map.period_s = 0.001;
      break;
    }
  }
  const Delimiter delims[] = {Delimiter::Auto, Delimiter::Comma, Delimiter::Semicolon, Delimiter::Whitespace};
  const Delimiter delim = delims[(sel / 4) % 4];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto log = parse_log(text, "fuzz.csv", map, delim);
  if (!log) {
    const Error& e = log.error();
    if (e.message.empty()) die("error without a message", e.to_string());
    if (e.where.file != "fuzz.csv" || e.where.line < 1) die("error without a location", e.to_string());
    return 0;
  }
  int prev_line = 0;
  double prev_t = -INFINITY;
  for (const LogRecord& r : *log) {
    if (!std::isfinite(r.t_s) || !(r.t_s > prev_t)) die("time not finite or not increasing", std::to_string(r.file_line));
    for (std::size_t k = 0; k < 5; ++k) {
      if (!std::isfinite(r.axes[k])) die("axis value not finite", std::to_string(r.file_line));
    }
    if (r.file_line <= prev_line) die("file lines out of order", std::to_string(r.file_line));
    prev_line = r.file_line;
    prev_t = r.t_s;
  }
  LogAnalysisConfig cfg;
  cfg.t0_s = motion_start_s(*log);
  auto st = analyze_log(*log, nominal(), m, cfg, [&](const Sample& s) {
    if (!std::isfinite(s.error_mm) || !std::isfinite(s.distance_mm) || !s.tip.allFinite()) {
      die("non-finite sample", std::to_string(s.index));
    }
  });
  if (st && (!std::isfinite(st->max_abs_error_mm) || !std::isfinite(st->motion_time_s))) {
    die("non-finite statistics", "");
  }
  return 0;
}
