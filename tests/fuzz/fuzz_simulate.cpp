// Property fuzzer for the core pipeline: any valid path of up to 6 points with arbitrary tool
// orientations on the paper's machine simulates without crash or NaN, and the WCS scheme
// keeps the tool tip on the path (the property of §4.4) to 1e-6 mm.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <cstdio>

#include "rotsync/sim/simulation.hpp"

namespace {

struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  double unit() {  // a value in [0, 1)
    std::uint16_t v = 0;
    if (n >= 2) {
      std::memcpy(&v, p, 2);
      p += 2;
      n -= 2;
    }
    return v / 65536.0;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rotsync;
  Bytes b{data, size};
  const int npts = 2 + static_cast<int>(b.unit() * 5);
  std::vector<PathPoint> pts;
  for (int i = 0; i < npts; ++i) {
    PathPoint p;
    p.tip = Vec3(400 * b.unit() - 200, 400 * b.unit() - 200, 200 * b.unit() - 100);
    Vec3 o(2 * b.unit() - 1, 2 * b.unit() - 1, 2 * b.unit() - 1);
    if (o.norm() < 1e-3) o = Vec3::UnitZ();
    p.orientation = o.normalized();
    p.feed_mm_s = 1.0 + 300.0 * b.unit();
    pts.push_back(p);
  }
  auto path = make_path(pts);
  if (!path) return 0;
  double t = 0;
  for (std::size_t i = 1; i < path->size(); ++i) {
    t += (path->s_mm[i] - path->s_mm[i - 1]) / path->points[i].feed_mm_s;
  }
  if (t > 1.0) return 0;  // keep each execution short
  for (smoothing::Scheme s : {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs}) {
    SimConfig cfg;
    cfg.scheme = s;
    cfg.filter = smoothing::moving_average_chain({0.01 + 0.05 * b.unit(), 0.002}, 0.001);
    auto st = simulate(*path, kinematics::paper_machine(), cfg, [&](const Sample& x) {
      if (!std::isfinite(x.error_mm) || !x.tip.allFinite()) std::abort();
      if (s == smoothing::Scheme::Wcs && x.distance_mm > 1e-6) {
        std::fprintf(stderr, "WCS scheme off the path by %g mm at t = %g s\n", x.distance_mm, x.t_s);
        std::abort();
      }
    });
    if (!st) {
      // The paper's machine reaches every orientation: a failure is a bug.
      std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
      std::abort();
    }
  }
  return 0;
}
