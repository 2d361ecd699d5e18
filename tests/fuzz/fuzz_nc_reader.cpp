// Fuzzer of the NC program reader (nc/reader.hpp), two modes chosen by the first byte:
//
// - even: the rest is program text, read in a dialect chosen by the second byte. Properties:
//   no crash, no hang, no sanitizer report; an error names the file and a line >= 1 (a
//   column where one applies) and has a message; a program read has a finite path with
//   positive finite feeds and warnings that are located.
// - odd: the rest builds a path (tips, rotary angles, feeds, rapids, dwells) that our writer
//   writes for a dialect; reading it back gives the same path within the printed precision
//   (tip to 10^-decimals mm, angles to 10^-decimals deg, feed to 10^-3 mm/min, dwell to
//   10^-3 s), point by point.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "rotsync/nc/reader.hpp"
#include "rotsync/nc/writer.hpp"

namespace {

using namespace rotsync;

[[noreturn]] void die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "PROPERTY VIOLATED: %s\n%s\n", what, detail.c_str());
  std::abort();
}

constexpr nc::Dialect k_dialects[] = {nc::Dialect::Auto, nc::Dialect::Fanuc, nc::Dialect::Siemens,
                                      nc::Dialect::Heidenhain, nc::Dialect::Linuxcnc};

void arbitrary_text(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return;
  nc::ReadOptions ro;
  ro.dialect = k_dialects[data[0] % 5];
  ro.lenient = (data[0] / 5) % 2 == 1;
  // The budget of blocks run again through calls and repeats, 1e5 instead of 5e6: nested
  // repeats and calls reach the budget, and 5e6 blocks in error take seconds under the
  // sanitizers (the fuzzer's timeout is 10 s). The budget's own error is a unit test's
  // (test_subprograms.cpp).
  ro.max_repeated_blocks = 1e5;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto r = nc::read_program(text, "fuzz.nc", ro);
  if (!r) {
    const Error& e = r.error();
    if (e.message.empty()) die("error without a message", e.to_string());
    if (e.where.file != "fuzz.nc" || e.where.line < 1)
      die("error without a location", e.to_string());
    // Lines end at LF, CR LF or a lone CR, as the reader splits them.
    std::size_t ends = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
      ends += text[i] == '\n' || (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n'));
    }
    if (e.where.line > static_cast<int>(ends) + 1) {
      die("error located after the last line", e.to_string());
    }
    return;
  }
  const Path& p = r->path;
  if (p.size() < 2) die("program read with fewer than 2 points", "");
  for (std::size_t i = 0; i < p.size(); ++i) {
    const PathPoint& q = p.points[i];
    if (!q.tip.allFinite() || !q.orientation.allFinite())
      die("non-finite path point", std::to_string(i));
    if (i > 0 && !(q.feed_mm_s > 0.0 && std::isfinite(q.feed_mm_s)))
      die("bad feed", std::to_string(i));
    if (!(q.dwell_s >= 0.0 && std::isfinite(q.dwell_s))) die("bad dwell", std::to_string(i));
    if (!std::isfinite(p.s_mm[i]) || (i > 0 && p.s_mm[i] < p.s_mm[i - 1]))
      die("bad arc length", std::to_string(i));
  }
  for (const auto& w : r->warnings) {
    if (w.where.file != "fuzz.nc" || w.where.line < 1)
      die("warning without a location", w.to_string());
  }
}

struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  unsigned byte() {
    if (n == 0) return 0;
    --n;
    return *p++;
  }
  double unit() {  // [0, 1)
    const unsigned a = byte(), b = byte();
    return static_cast<double>((a << 8) | b) / 65536.0;
  }
};

double round_to(double v, int decimals) {
  const double k = std::pow(10.0, decimals);
  return std::round(v * k) / k;
}

void round_trip(const std::uint8_t* data, std::size_t size) {
  Bytes b{data, size};
  const nc::Dialect d = k_dialects[1 + b.byte() % 4];
  const int decimals = 3 + static_cast<int>(b.byte() % 7);
  const kinematics::Machine m = kinematics::paper_machine();
  const int npts = 2 + static_cast<int>(b.byte() % 12);
  std::vector<PathPoint> pts;
  for (int i = 0; i < npts; ++i) {
    PathPoint p;
    p.tip = Vec3(2000 * b.unit() - 1000, 2000 * b.unit() - 1000, 1000 * b.unit() - 500);
    // Rotary angles: B within ±120°, C within ±720° (unwound); rounded to the print precision
    // so that the property compares like with like.
    const double r1 = deg_to_rad(240 * b.unit() - 120), r2 = deg_to_rad(1440 * b.unit() - 720);
    p.rotary = std::array<double, 2>{r1, r2};
    Axes5 a;
    a.v = {0.0, 0.0, 0.0, r1, r2};
    p.orientation = kinematics::forward(m, a).orientation;
    p.feed_mm_s = mm_per_min_to_mm_per_s(1.0 + 20000.0 * b.unit());
    const unsigned flags = b.byte();
    p.motion = (i > 0 && flags % 5 == 0) ? Motion::Rapid : Motion::Feed;
    if (i > 0 && flags % 7 == 0) p.dwell_s = 0.001 * (1 + flags % 50);
    pts.push_back(p);
  }
  // A point equal (in print) to the one before is not a motion: the reader drops it.
  for (std::size_t i = 1; i < pts.size(); ++i) {
    bool same = true;
    for (int k = 0; k < 3; ++k)
      same = same && round_to(pts[i].tip[k], decimals) == round_to(pts[i - 1].tip[k], decimals);
    for (int k = 0; k < 2; ++k) {
      same = same && round_to(rad_to_deg((*pts[i].rotary)[k]), decimals) ==
                         round_to(rad_to_deg((*pts[i - 1].rotary)[k]), decimals);
    }
    if (same) return;
  }
  // The first point carries no dwell (the writer writes dwells after motion blocks only).
  pts.front().dwell_s = 0.0;
  auto path = make_path(pts);
  if (!path) die("make_path rejected a generated path", path.error().to_string());
  nc::WriteOptions wo;
  wo.machine = m;
  wo.decimals = decimals;
  wo.tool = 1;
  auto text = nc::write_program(*path, d, wo);
  if (!text) die("writer failed", text.error().to_string());
  nc::ReadOptions ro;
  ro.machine = m;
  auto prog = nc::read_program(*text, "rt.nc", ro);
  if (!prog) die("our own program does not read back", prog.error().to_string() + "\n" + *text);
  if (prog->dialect != d) die("dialect not detected", *text);
  const Path& q = prog->path;
  if (q.size() != path->size()) {
    die("point count differs",
        std::to_string(q.size()) + " vs " + std::to_string(path->size()) + "\n" + *text);
  }
  const double tol_mm = 0.5 * std::pow(10.0, -decimals) + 1e-9 * 1000;
  const double tol_rad = deg_to_rad(0.5 * std::pow(10.0, -decimals)) + 1e-12 * 1000;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const PathPoint& a = path->points[i];
    const PathPoint& r = q.points[i];
    const std::string at = "point " + std::to_string(i) + "\n" + *text;
    if ((a.tip - r.tip).cwiseAbs().maxCoeff() > tol_mm) die("tip differs", at);
    if (!r.rotary) die("no rotary angles read", at);
    for (int k = 0; k < 2; ++k) {
      if (std::abs((*a.rotary)[k] - (*r.rotary)[k]) > tol_rad) die("rotary angle differs", at);
    }
    if (i == 0) continue;
    if (a.motion != r.motion) die("motion differs", at);
    if (a.motion == Motion::Feed && (r.tip - q.points[i - 1].tip).norm() > 1e-6 &&
        std::abs(a.feed_mm_s - r.feed_mm_s) >
            mm_per_min_to_mm_per_s(0.0005) + 1e-12 * a.feed_mm_s) {
      die("feed differs", at);
    }
    if (std::abs(a.dwell_s - r.dwell_s) > 0.0005 + 1e-12) die("dwell differs", at);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  if (data[0] % 2 == 0) {
    arbitrary_text(data + 1, size - 1);
  } else {
    round_trip(data + 1, size - 1);
  }
  return 0;
}
