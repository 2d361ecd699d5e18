// The paper's machine: Eq. 6 (and Eq. 2 at B = 0) and FK∘IK round trips.
#include <gtest/gtest.h>

#include <random>

#include "rotsync/kinematics/machine.hpp"

using namespace rotsync;
using namespace rotsync::kinematics;

TEST(PaperMachine, LinearAxesFollowEq6AtBZero) {
  const Machine m = paper_machine();
  for (double c : {0.0, 0.3, 0.785398, -1.2, 3.0}) {
    const Vec3 w(121.286, -45.0, 3.0);
    const Vec3 r = linear_for(m, w, 0.0, c);
    EXPECT_NEAR(r.x(), w.x() * std::cos(c) + w.y() * std::sin(c), 1e-12);   // Eq. 6
    EXPECT_NEAR(r.y(), -w.x() * std::sin(c) + w.y() * std::cos(c), 1e-12);  // Eq. 6
    EXPECT_NEAR(r.z(), w.z() + m.tool_length_mm, 1e-12);                     // Eq. 2, B = 0
  }
}

TEST(PaperMachine, Eq2XAndYHoldForAnyBWhenWzIsZero) {
  // Eq. 2's rX, rY terms are exact for wZ = 0 (its rZ omits the sin B terms).
  const Machine m = paper_machine();
  const double b = 0.4, c = -0.7;
  const Vec3 w(50.0, 20.0, 0.0);
  const Vec3 r = linear_for(m, w, b, c);
  EXPECT_NEAR(r.x(), w.x() * std::cos(b) * std::cos(c) + w.y() * std::cos(b) * std::sin(c), 1e-12);
  EXPECT_NEAR(r.y(), -w.x() * std::sin(c) + w.y() * std::cos(c), 1e-12);
}

TEST(PaperMachine, ForwardOfInverseIsTheIdentityOnRandomPoses) {
  const Machine m = paper_machine();
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    Pose p;
    p.tip = Vec3(200 * u(rng), 200 * u(rng), 100 * u(rng));
    Vec3 o(u(rng), u(rng), std::abs(u(rng)) + 0.05);
    p.orientation = o.normalized();
    Axes5 prev;
    auto a = inverse(m, p, prev);
    ASSERT_TRUE(a) << a.error().message;
    const Pose q = forward(m, *a);
    ASSERT_LT((q.tip - p.tip).norm(), 1e-9);
    ASSERT_LT((q.orientation - p.orientation).norm(), 1e-12);
    // Every branch round-trips.
    const RotarySolutions rs = rotary_solutions(m, p.orientation);
    ASSERT_EQ(rs.count, 2);
    for (int k = 0; k < rs.count; ++k) {
      Axes5 ax;
      const auto& s = rs.sol[static_cast<std::size_t>(k)];
      const Vec3 lin = linear_for(m, p.tip, s[0], s[1]);
      ax.v = {lin.x(), lin.y(), lin.z(), s[0], s[1]};
      ASSERT_LT((forward(m, ax).orientation - p.orientation).norm(), 1e-12);
      ASSERT_LT((forward(m, ax).tip - p.tip).norm(), 1e-9);
    }
  }
}

TEST(PaperMachine, AtThePoleCKeepsItsPreviousAngle) {
  const Machine m = paper_machine();
  Axes5 prev;
  prev.v = {0, 0, 0, 0.0, 0.7};
  auto a = inverse(m, Pose{Vec3(10, 20, 0), Vec3::UnitZ()}, prev);
  ASSERT_TRUE(a);
  EXPECT_NEAR((*a)[4], 0.7, 1e-15);
  EXPECT_NEAR((*a)[3], 0.0, 1e-12);
}

TEST(PaperMachine, InverseUnwindsAcrossPlusMinus180) {
  const Machine m = paper_machine();
  Axes5 prev;
  prev.v = {0, 0, 0, 0.5, deg_to_rad(179.0)};
  // Orientation of B = 0.5, C = 181°: the solution must be 181°, not -179°.
  Axes5 target;
  target.v = {0, 0, 0, 0.5, deg_to_rad(181.0)};
  const Pose p = forward(m, target);
  auto a = inverse(m, p, prev);
  ASSERT_TRUE(a);
  EXPECT_NEAR((*a)[4], deg_to_rad(181.0), 1e-9);
}
