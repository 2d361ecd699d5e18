// LinuxCNC's cubic stage with the trajectory period equal to the servo period: the spline
// way points (x[n-3] + 4 x[n-2] + x[n-1]) / 6 (cubic.c's wayPoint at interpolation time 0).
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace rotsync::smoothing
