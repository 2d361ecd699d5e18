// PoleMonitor: passages through the pole, from reference axes fed cycle by cycle.
#include <gtest/gtest.h>

#include "rotsync/analysis/poles.hpp"
#include "rotsync/kinematics/catalog.hpp"

namespace rotsync::analysis {
namespace {

using kinematics::builtin_machine;

TEST(PoleMonitor, ReportsHoldAndSwingOnLeavingThePole) {
  const Machine m = *builtin_machine("paper-bc");
  PoleMonitor mon(m, 1e-9);
  Axes5 a;
  a.v = {0, 0, 0, deg_to_rad(-1.0), deg_to_rad(10.0)};
  mon.add(0.0, a);
  a[3] = 0.0;  // at the pole, C held at 10°
  mon.add(0.001, a);
  mon.add(0.002, a);
  a.v = {0, 0, 0, deg_to_rad(1.0), deg_to_rad(100.0)};  // leaves with C at 100°
  mon.add(0.003, a);
  const auto ev = mon.events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].axis, 1);
  EXPECT_TRUE(ev[0].left);
  EXPECT_DOUBLE_EQ(ev[0].enter_t_s, 0.001);
  EXPECT_DOUBLE_EQ(ev[0].leave_t_s, 0.003);
  EXPECT_NEAR(rad_to_deg(ev[0].held_rad), 10.0, 1e-12);
  EXPECT_NEAR(rad_to_deg(ev[0].swing_rad), 90.0, 1e-12);
}

}  // namespace
}  // namespace rotsync::analysis
