// LinuxCNC's cubic stage with the trajectory period equal to the servo period: the spline
// way points (x[n-3] + 4 x[n-2] + x[n-1]) / 6 (cubic.c's wayPoint at interpolation time 0).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rotsync/smoothing/linuxcnc_cubic.hpp"

namespace rotsync::smoothing {
namespace {

TEST(LinuxcncCubic, StepResponseIsTheSplineWeights) {
  LinuxcncCubic c;
  c.reset(0.0);
  EXPECT_DOUBLE_EQ(c.push(1.0), 0.0);
  EXPECT_DOUBLE_EQ(c.push(1.0), 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(c.push(1.0), 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(c.push(1.0), 1.0);
}

TEST(LinuxcncCubic, RampIsDelayedByTwoCycles) {
  LinuxcncCubic c;
  c.reset(0.0);
  for (int n = 1; n < 50; ++n) {
    const double y = c.push(0.5 * n);
    if (n >= 3) EXPECT_NEAR(y, 0.5 * (n - 2), 1e-12) << n;
  }
}

// The block form (a queue of three slots before the block's points) against the way point
// written out from the whole sequence, over block sizes that split it anywhere.
TEST(LinuxcncCubic, BlockPushIsTheWayPointOfEachCycle) {
  std::vector<double> x(600);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.37 * i) * 50.0 + 0.01 * i;
  const double rest = -3.25;
  const auto at = [&](std::ptrdiff_t k) { return k < 0 ? rest : x[static_cast<std::size_t>(k)]; };
  for (const std::size_t block : {1, 2, 3, 5, 256}) {
    LinuxcncCubic c;
    c.reset(rest);
    std::vector<double> buf(block + 3), out(block);
    for (std::size_t b = 0; b < x.size(); b += block) {
      const std::size_t n = std::min(block, x.size() - b);
      std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(b), n, buf.begin() + 3);
      c.push(buf.data(), out.data(), n);
      for (std::size_t i = 0; i < n; ++i) {
        const auto k = static_cast<std::ptrdiff_t>(b + i);
        EXPECT_EQ(out[i], (at(k - 3) + 4.0 * at(k - 2) + at(k - 1)) / 6.0) << block << " " << k;
      }
    }
    EXPECT_EQ(c.push(0.0), (x[597] + 4.0 * x[598] + x[599]) / 6.0) << block;  // the queue kept
  }
}

}  // namespace
}  // namespace rotsync::smoothing
