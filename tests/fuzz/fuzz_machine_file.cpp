// Fuzzer of the machine-file loader (kinematics/machine_file.hpp). Any bytes: no crash, no
// hang; an error has a message and names the file with a line >= 1. A machine that loads
// passes `validate`, writes back to TOML (`machine_to_toml`) that loads to the same machine,
// and its forward kinematics at a few axis positions is finite, with inverse kinematics
// recovering the orientation of every branch it returns.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "rotsync/kinematics/machine_file.hpp"

namespace {

using namespace rotsync;
using namespace rotsync::kinematics;

[[noreturn]] void die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "PROPERTY VIOLATED: %s\n%s\n", what, detail.c_str());
  std::abort();
}

bool same(const Machine& a, const Machine& b) {
  auto eq = [](double x, double y) {
    return x == y || std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y));
  };
  if (a.name != b.name || !eq(a.tool_length_mm, b.tool_length_mm)) return false;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto &p = a.linear[i], &q = b.linear[i];
    if (!eq(p.min_mm, q.min_mm) || !eq(p.max_mm, q.max_mm) ||
        !eq(p.max_velocity_mm_s, q.max_velocity_mm_s) || !eq(p.max_accel_mm_s2, q.max_accel_mm_s2) ||
        !eq(p.max_jerk_mm_s3, q.max_jerk_mm_s3)) {
      return false;
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const auto &p = a.rotary[i], &q = b.rotary[i];
    if (p.name != q.name || p.mount != q.mount || (p.direction - q.direction).norm() > 1e-12 ||
        (p.centre - q.centre).norm() > 1e-12 * std::max(1.0, p.centre.norm()) ||
        !eq(p.min_rad, q.min_rad) || !eq(p.max_rad, q.max_rad) ||
        !eq(p.max_velocity_rad_s, q.max_velocity_rad_s) ||
        !eq(p.max_accel_rad_s2, q.max_accel_rad_s2) || !eq(p.max_jerk_rad_s3, q.max_jerk_rad_s3)) {
      return false;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto m = parse_machine_toml(text, "fuzz.toml");
  if (!m) {
    const Error& e = m.error();
    if (e.message.empty()) die("error without a message", e.to_string());
    if (e.where.file != "fuzz.toml" || e.where.line < 1) die("error without a location", e.to_string());
    return 0;
  }
  if (auto v = validate(*m); !v) die("loaded machine does not validate", v.error().to_string());
  const std::string toml = machine_to_toml(*m);
  auto back = parse_machine_toml(toml, "back.toml");
  if (!back) die("machine_to_toml does not read back", back.error().to_string() + "\n" + toml);
  if (!same(*m, *back)) die("machine_to_toml reads back to another machine", toml);
  // FK at a few positions, IK of the orientation on every branch.
  for (double r1 : {0.0, 0.3, -1.1}) {
    for (double r2 : {0.0, 2.0, -2.9}) {
      Axes5 a;
      a.v = {10.0, -20.0, 5.0, r1, r2};
      const Pose p = forward(*m, a);
      if (!p.tip.allFinite() || !p.orientation.allFinite()) {
        die("forward kinematics not finite", toml);
      }
      IkOptions opt;
      opt.check_travel = false;
      const IkBranches br = inverse_branches(*m, p, a, opt);
      if (br.count < 1) die("IK finds no branch for an orientation FK produced", toml);
      for (int k = 0; k < br.count; ++k) {
        const Pose q = forward(*m, br.branch[static_cast<std::size_t>(k)].axes);
        if ((q.orientation - p.orientation).norm() > 1e-6 ||
            (q.tip - p.tip).norm() > 1e-6 * std::max(1.0, p.tip.norm())) {
          die("FK(IK(pose)) != pose", toml);
        }
      }
    }
  }
  return 0;
}
