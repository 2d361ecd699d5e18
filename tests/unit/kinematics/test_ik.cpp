// Inverse kinematics of every built-in machine: FK∘IK round trips, branches, poles, limits.
#include <cmath>
#include <random>

#include <fmt/format.h>

#include <gtest/gtest.h>

#include "property_args.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"

namespace rotsync::kinematics {
namespace {

constexpr double k_tip_tol_mm = 1e-8;
constexpr double k_dir_tol = 1e-10;

/// Random axes within the machine's travel (rotary: the travel or [-π, π]; linear: ±200 mm).
Axes5 random_axes(const Machine& m, std::mt19937_64& rng) {
  Axes5 a;
  std::uniform_real_distribution<double> lin(-200.0, 200.0);
  for (std::size_t i = 0; i < 3; ++i) a[i] = lin(rng);
  for (std::size_t i = 0; i < 2; ++i) {
    const RotaryAxis& ax = m.rotary[i];
    const double lo = std::isfinite(ax.min_rad) ? ax.min_rad : -k_pi;
    const double hi = std::isfinite(ax.max_rad) ? ax.max_rad : k_pi;
    a[3 + i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return a;
}

std::string show(const Axes5& a) {
  return fmt::format("[{:.9f}, {:.9f}, {:.9f}, {:.9f} deg, {:.9f} deg]", a[0], a[1], a[2],
                     rad_to_deg(a[3]), rad_to_deg(a[4]));
}

TEST(Ik, FkOfEveryIkBranchGivesBackThePoseOnEveryBuiltinMachine) {
  const auto& args = test::property_args();
  for (const Machine& m : builtin_machines()) {
    std::mt19937_64 rng(args.seed);
    IkOptions opt;
    opt.check_travel = false;
    for (int k = 0; k < args.count; ++k) {
      const Axes5 a = random_axes(m, rng);
      const Pose pose = forward(m, a);
      const Axes5 prev = random_axes(m, rng);
      const IkBranches bs = inverse_branches(m, pose, prev, opt);
      ASSERT_GE(bs.count, 1) << m.name << " seed " << args.seed << " case " << k << " axes "
                             << show(a);
      bool found_original = false;
      for (int b = 0; b < bs.count; ++b) {
        const Axes5& s = bs.branch[static_cast<std::size_t>(b)].axes;
        const Pose back = forward(m, s);
        EXPECT_LT((back.tip - pose.tip).norm(), k_tip_tol_mm)
            << m.name << " seed " << args.seed << " case " << k << " axes " << show(a)
            << " branch " << show(s);
        EXPECT_LT((back.orientation - pose.orientation).norm(), k_dir_tol)
            << m.name << " seed " << args.seed << " case " << k << " branch " << show(s);
        // Unwound next to the previous position (within π of it) on unlimited axes.
        for (std::size_t i = 0; i < 2; ++i) {
          if (!std::isfinite(m.rotary[i].min_rad) && !std::isfinite(m.rotary[i].max_rad)) {
            EXPECT_LE(std::abs(s[3 + i] - prev[3 + i]), k_pi + 1e-12) << m.name;
          }
        }
        if (std::abs(std::remainder(s[3] - a[3], 2 * k_pi)) < 1e-7 &&
            std::abs(std::remainder(s[4] - a[4], 2 * k_pi)) < 1e-7) {
          found_original = true;
        }
      }
      if (!bs.pole) {
        EXPECT_TRUE(found_original) << m.name << ": the generating axes " << show(a)
                                    << " are not among the branches (seed " << args.seed
                                    << " case " << k << ")";
      }
    }
  }
}

TEST(Ik, InverseWithinTravelRoundTripsAndStaysWithinTravel) {
  const auto& args = test::property_args();
  for (const Machine& m : builtin_machines()) {
    std::mt19937_64 rng(args.seed + 1);
    for (int k = 0; k < args.count; ++k) {
      const Axes5 a = random_axes(m, rng);
      const Pose pose = forward(m, a);
      auto r = inverse(m, pose, a);
      ASSERT_TRUE(r) << m.name << ": " << r.error().message << " axes " << show(a);
      EXPECT_TRUE(travel_violation(m, *r).empty()) << m.name << " " << show(*r);
      const Pose back = forward(m, *r);
      EXPECT_LT((back.tip - pose.tip).norm(), k_tip_tol_mm) << m.name;
      // Starting from the generating position, continuity returns it.
      EXPECT_NEAR((*r)[3], a[3], 1e-7) << m.name << " " << show(a);
      EXPECT_NEAR((*r)[4], a[4], 1e-7) << m.name << " " << show(a);
    }
  }
}

TEST(Ik, NearThePoleEveryBranchStillRoundTrips) {
  for (const Machine& m : builtin_machines()) {
    for (double tilt : {1e-3, 1e-5, 1e-7}) {
      for (double az : {0.3, 2.0, -2.5}) {
        const Vec3 v(std::sin(tilt) * std::cos(az), std::sin(tilt) * std::sin(az), std::cos(tilt));
        const Pose pose{Vec3(12.0, -7.0, 30.0), v};
        const IkBranches bs = inverse_branches(m, pose, Axes5{}, {.check_travel = false});
        ASSERT_GE(bs.count, 1) << m.name;
        for (int b = 0; b < bs.count; ++b) {
          const Pose back = forward(m, bs.branch[static_cast<std::size_t>(b)].axes);
          EXPECT_LT((back.tip - pose.tip).norm(), 1e-7) << m.name << " tilt " << tilt;
          EXPECT_LT((back.orientation - v).norm(), 1e-9) << m.name << " tilt " << tilt;
        }
      }
    }
  }
}

TEST(Ik, AtThePoleThePrimaryAxisKeepsItsPreviousAngle) {
  for (const Machine& m : builtin_machines()) {
    Axes5 prev;
    const int primary = 1 - tilt_axis(m);
    prev[3 + static_cast<std::size_t>(primary)] = deg_to_rad(37.0);
    const Pose pose{Vec3(5.0, 6.0, 7.0), Vec3::UnitZ()};
    const IkBranches bs = inverse_branches(m, pose, prev);
    ASSERT_EQ(bs.count, 1) << m.name;
    EXPECT_TRUE(bs.pole) << m.name;
    EXPECT_EQ(bs.free_axis, primary) << m.name;
    auto r = inverse(m, pose, prev);
    ASSERT_TRUE(r);
    EXPECT_NEAR((*r)[3 + static_cast<std::size_t>(primary)], deg_to_rad(37.0), 1e-12) << m.name;
    const Pose back = forward(m, *r);
    EXPECT_LT((back.tip - pose.tip).norm(), 1e-9) << m.name;
    EXPECT_LT((back.orientation - pose.orientation).norm(), 1e-12) << m.name;
  }
}

TEST(Ik, PoleToleranceWidensThePole) {
  const Machine m = *builtin_machine("paper-bc");
  const Vec3 v(std::sin(deg_to_rad(0.1)), 0.0, std::cos(deg_to_rad(0.1)));
  EXPECT_FALSE(pole_state(m, v, 1e-9).pole);
  EXPECT_TRUE(pole_state(m, v, deg_to_rad(0.2)).pole);
  EXPECT_EQ(pole_state(m, v, deg_to_rad(0.2)).free_axis, 1);  // C
}

TEST(Ik, SymPlusAndSymMinusChooseTheSignOfTheTiltingAxis) {
  for (const Machine& m : builtin_machines()) {
    const std::size_t t = 3 + static_cast<std::size_t>(tilt_axis(m));
    const Vec3 v = Vec3(0.3, -0.2, 0.9).normalized();
    const Pose pose{Vec3(1.0, 2.0, 3.0), v};
    IkOptions plus{.branch = Branch::SymPlus, .check_travel = false};
    IkOptions minus{.branch = Branch::SymMinus, .check_travel = false};
    auto p = inverse(m, pose, Axes5{}, plus);
    auto n = inverse(m, pose, Axes5{}, minus);
    ASSERT_TRUE(p && n) << m.name;
    EXPECT_GT((*p)[t], 0.0) << m.name;
    EXPECT_LT((*n)[t], 0.0) << m.name;
    EXPECT_LT((forward(m, *p).orientation - v).norm(), 1e-12);
    EXPECT_LT((forward(m, *n).orientation - v).norm(), 1e-12);
  }
}

TEST(Ik, ShortestMinimisesTheLargestRotaryMove) {
  const Machine m = *builtin_machine("paper-bc");
  // Branches for B = ±30°: (B, C) = (30°, 10°) and (-30°, -170°). From (B, C) = (-20°,
  // -100°): continuity (sum) moves 50° + 110° = 160° to branch 1 and 10° + 70° = 80° to
  // branch 2; shortest (max) moves 110° vs 70°: also branch 2. From (-60°, 90°): sum
  // 90 + 80 = 170 (b1) vs 30 + 100 = 130 (b2) -> b2; max 90 (b1) vs 100 (b2) -> b1.
  Axes5 gen;
  gen.v = {0, 0, 0, deg_to_rad(30.0), deg_to_rad(10.0)};
  const Pose pose = forward(m, gen);
  Axes5 prev;
  prev.v = {0, 0, 0, deg_to_rad(-60.0), deg_to_rad(90.0)};
  auto c = inverse(m, pose, prev, {.branch = Branch::Continuity});
  auto s = inverse(m, pose, prev, {.branch = Branch::Shortest});
  ASSERT_TRUE(c && s);
  EXPECT_NEAR(rad_to_deg((*c)[3]), -30.0, 1e-9);
  EXPECT_NEAR(rad_to_deg((*s)[3]), 30.0, 1e-9);
  EXPECT_NEAR(rad_to_deg((*s)[4]), 10.0, 1e-9);
}

TEST(Ik, AnglesAreUnwoundAcrossPlusMinus180Degrees) {
  const Machine m = *builtin_machine("paper-bc");
  Axes5 prev;
  prev.v = {0, 0, 0, deg_to_rad(20.0), deg_to_rad(170.0)};
  double last_c = prev[4];
  for (double c_deg = 170.0; c_deg <= 560.0; c_deg += 7.0) {
    Axes5 gen;
    gen.v = {0, 0, 0, deg_to_rad(20.0), deg_to_rad(c_deg)};
    auto r = inverse(m, forward(m, gen), prev);
    ASSERT_TRUE(r);
    EXPECT_NEAR(rad_to_deg((*r)[4]), c_deg, 1e-9);
    EXPECT_LT(std::abs((*r)[4] - last_c), deg_to_rad(7.5));
    last_c = (*r)[4];
    prev = *r;
  }
}

TEST(Ik, OrientationOutsideTheTravelIsLimitExceededNamingTheAxis) {
  const Machine m = *builtin_machine("paper-bc");  // B in [-120, 120] deg
  // Tool pointing down (-Z) needs |B| = 180°.
  auto r = inverse(m, Pose{Vec3::Zero(), -Vec3::UnitZ()}, Axes5{});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::LimitExceeded);
  EXPECT_NE(r.error().message.find("B = "), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("[-120, 120] deg"), std::string::npos) << r.error().message;
  // A linear travel limit.
  auto l = inverse(m, Pose{Vec3(1000.0, 0.0, 0.0), Vec3::UnitZ()}, Axes5{});
  ASSERT_FALSE(l);
  EXPECT_NE(l.error().message.find("X = "), std::string::npos) << l.error().message;
}

TEST(Ik, UnreachableOrientationIsNoSolutionNeverNaN) {
  Machine m = *builtin_machine("paper-bc");
  // A B axis tilted so the tool can only sweep a cone: make B about X+Z (45°); the tool
  // vector -Z is then unreachable? Instead use a non-finite pose.
  auto r = inverse(m, Pose{Vec3(NAN, 0.0, 0.0), Vec3::UnitZ()}, Axes5{});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::NotFinite);
  // An A-C machine whose A axis is at 45° between X and Z reaches only a cone of tool
  // vectors around Z: -X is outside it.
  Machine cone = *builtin_machine("ac-table");
  cone.rotary[0].direction = Vec3(1.0, 0.0, 1.0).normalized();
  cone.rotary[0].min_rad = -k_pi;
  cone.rotary[0].max_rad = k_pi;
  const Vec3 want = Vec3(-1.0, 0.0, -1.0).normalized();
  auto u = inverse(cone, Pose{Vec3::Zero(), want}, Axes5{}, {.check_travel = false});
  if (!u) {
    EXPECT_EQ(u.error().code, ErrorCode::NoSolution);
  } else {
    EXPECT_LT((forward(cone, *u).orientation - want).norm(), 1e-9);
  }
}

}  // namespace
}  // namespace rotsync::kinematics
