// Kinematics against closed forms: the paper's Eq. 2 and LinuxCNC's xyzbc-trt-kins.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "property_args.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"

namespace rotsync::kinematics {
namespace {

Mat3 rz(double t) {
  Mat3 r;
  r << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  return r;
}
Mat3 ry(double t) {
  Mat3 r;
  r << std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t);
  return r;
}

TEST(Formulas, PaperEq2HoldsExactlyAtBZero) {
  // Eq. 2: rX = wX cosB cosC + wY cosB sinC, rY = -wX sinC + wY cosC, rZ = wZ + L cosB.
  Machine m = paper_machine();
  m.tool_length_mm = 42.0;
  std::mt19937_64 rng(test::property_args().seed);
  std::uniform_real_distribution<double> pos(-150.0, 150.0), ang(-k_pi, k_pi);
  for (int k = 0; k < test::property_args().count; ++k) {
    const Vec3 w(pos(rng), pos(rng), pos(rng));
    const double c = ang(rng);
    const Vec3 j = linear_for(m, w, 0.0, c);
    EXPECT_NEAR(j.x(), w.x() * std::cos(c) + w.y() * std::sin(c), 1e-9);
    EXPECT_NEAR(j.y(), -w.x() * std::sin(c) + w.y() * std::cos(c), 1e-9);
    EXPECT_NEAR(j.z(), w.z() + m.tool_length_mm, 1e-9);
  }
}

TEST(Formulas, PaperEq2OmitsTheSinBTermsAtNonZeroB) {
  // The full rotation Rot(-Y, B) Rot(-Z, C) adds -wZ sinB to rX and makes
  // rZ = (wX cosC + wY sinC) sinB + wZ cosB (+ L: the tool stays vertical on a table-table
  // machine). Eq. 2 keeps neither term; it is exact only when B = 0 (or wZ = 0 for rX).
  Machine m = paper_machine();
  const Vec3 w(30.0, -20.0, 15.0);
  const double b = deg_to_rad(25.0), c = deg_to_rad(-40.0);
  const Vec3 j = linear_for(m, w, b, c);
  const double u = w.x() * std::cos(c) + w.y() * std::sin(c);
  EXPECT_NEAR(j.x(), u * std::cos(b) - w.z() * std::sin(b), 1e-9);
  EXPECT_NEAR(j.y(), -w.x() * std::sin(c) + w.y() * std::cos(c), 1e-9);
  EXPECT_NEAR(j.z(), u * std::sin(b) + w.z() * std::cos(b), 1e-9);
  EXPECT_GT(std::abs(j.x() - u * std::cos(b)), 1.0);  // Eq. 2's rX is off by wZ sinB here
}

TEST(Formulas, LinuxcncXyzbcTrtWithOffsetsMatchesItsFormula) {
  // J = Ry(B)(Rz(C)(P - r) - d) + d + r and P = Rz(C)^T (Ry(B)^T (J - d - r) + d) + r
  // with r = rotation point, d = (x-offset, 0, z-offset) (tests/data/linuxcnc/README.md).
  const Machine m = *builtin_machine("linuxcnc-xyzbc-trt");
  const Vec3 r(10.0, 20.0, 30.0), d(40.0, 0.0, 60.0);
  std::mt19937_64 rng(test::property_args().seed + 5);
  std::uniform_real_distribution<double> pos(-150.0, 150.0), b_ang(-2.0, 2.0), c_ang(-k_pi, k_pi);
  for (int k = 0; k < test::property_args().count; ++k) {
    const Vec3 p(pos(rng), pos(rng), pos(rng));
    const double b = b_ang(rng), c = c_ang(rng);
    const Vec3 j_ref = ry(b) * (rz(c) * (p - r) - d) + d + r;
    EXPECT_LT((linear_for(m, p, b, c) - j_ref).norm(), 1e-9);
    Axes5 a;
    a.v = {j_ref.x(), j_ref.y(), j_ref.z(), b, c};
    const Vec3 p_back = rz(c).transpose() * (ry(b).transpose() * (j_ref - d - r) + d) + r;
    EXPECT_LT((forward_tip(m, a) - p_back).norm(), 1e-9);
    EXPECT_LT((p_back - p).norm(), 1e-9);
    // Tool orientation in the workpiece: Rz(C)^T Ry(B)^T z.
    const Vec3 v = rz(c).transpose() * ry(b).transpose() * Vec3::UnitZ();
    EXPECT_LT((forward(m, a).orientation - v).norm(), 1e-12);
  }
}

TEST(Formulas, LinuxcncAndPaperMachinesTurnTheTableInOppositeSenses) {
  // +C: LinuxCNC turns the workpiece counter-clockwise seen from +Z, the paper clockwise.
  const Machine lc = *builtin_machine("linuxcnc-xyzbc-trt-zero");
  const Machine pa = *builtin_machine("paper-bc");
  const Vec3 w(100.0, 0.0, 0.0);
  const double c = deg_to_rad(90.0);
  EXPECT_NEAR(linear_for(lc, w, 0.0, c).y(), 100.0, 1e-9);
  EXPECT_NEAR(linear_for(pa, w, 0.0, c).y(), -100.0, 1e-9);
}

TEST(Formulas, HeadHeadPivotMovesTheTipOnACircleAroundThePivot) {
  // bc-head-head: B pivot 150 mm above the gauge point, tool 100 mm: the tip is 250 mm
  // from the pivot; at B = 90° (about +Y) and C = 0 the tool points along -X... the tool
  // vector +Z turns to +X, so the tip (at -250 along it from the pivot) is at -250 X.
  const Machine m = *builtin_machine("bc-head-head");
  Axes5 a;
  a.v = {0.0, 0.0, 0.0, 0.0, deg_to_rad(90.0)};
  const Pose p = forward(m, a);
  EXPECT_LT((p.orientation - Vec3::UnitX()).norm(), 1e-12);
  EXPECT_LT((p.tip - Vec3(-250.0, 0.0, 150.0)).norm(), 1e-9);
}

}  // namespace
}  // namespace rotsync::kinematics
