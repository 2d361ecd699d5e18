// A run longer than SimConfig::max_cycles is refused before it starts; the count it is
// compared with is the motion time L / F over the cycle (plus the settling standstill).
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync {
namespace {

Path straight_line(double length_mm, double feed_mm_s) {
  PathPoint a, b;
  a.tip = Vec3(0.0, 0.0, 0.0);
  b.tip = Vec3(length_mm, 0.0, 0.0);
  a.orientation = b.orientation = Vec3(0.0, 0.0, 1.0);
  a.feed_mm_s = b.feed_mm_s = feed_mm_s;
  return make_path({a, b}).value_or_throw();
}

TEST(RunLength, RunLongerThanMaxCyclesIsRefusedNamingTheCount) {
  const Path p = straight_line(100.0, 10.0);  // 10 s of motion = 1e4 cycles at 1 ms
  SimConfig cfg;
  cfg.max_cycles = 5000.0;
  std::size_t seen = 0;
  const auto r = simulate(p, kinematics::paper_machine(), cfg, [&](const Sample&) { ++seen; });
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  // In the library's words: the field, never a CLI flag.
  EXPECT_EQ(r.error().field, "max_cycles");
  EXPECT_NE(r.error().message.find("max_cycles"), std::string::npos) << r.error().message;
  EXPECT_EQ(r.error().message.find("--"), std::string::npos) << r.error().message;
  // "the run needs N cycles": N = 1e4 of motion plus the filters' standstill (< 1000).
  const std::string& m = r.error().message;
  const auto at = m.find("needs ");
  ASSERT_NE(at, std::string::npos) << m;
  const double n = std::stod(m.substr(at + 6));
  EXPECT_GE(n, 1e4) << m;
  EXPECT_LT(n, 1.1e4) << m;
  EXPECT_EQ(seen, 0u);  // refused before the first cycle
}

TEST(RunLength, RunWithinMaxCyclesRunsAndStaysWithinIt) {
  const Path p = straight_line(100.0, 10.0);
  SimConfig cfg;
  cfg.max_cycles = 11000.0;  // 1e4 cycles of motion + the filters' settling (< 1000)
  const auto r = simulate(p, kinematics::paper_machine(), cfg);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_GE(static_cast<double>(r->cycles), 1e4);
  EXPECT_LE(static_cast<double>(r->cycles), cfg.max_cycles);
}

TEST(RunLength, MaxCyclesOutsideItsRangeIsAnError) {
  const Path p = straight_line(1.0, 10.0);
  for (double bad : {0.0, -1.0, 2e12, std::nan("")}) {
    SimConfig cfg;
    cfg.max_cycles = bad;
    const auto r = simulate(p, kinematics::paper_machine(), cfg);
    ASSERT_FALSE(r) << bad;
    EXPECT_NE(r.error().message.find("max_cycles must be in [1, 1e12]"), std::string::npos);
    EXPECT_EQ(r.error().field, "max_cycles");
  }
}

}  // namespace
}  // namespace rotsync
