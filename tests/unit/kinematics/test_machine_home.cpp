// Machine reference points ([home], [second_reference]): defaults, read, written back,
// and out-of-travel values refused with their location.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine_file.hpp"

namespace rotsync::kinematics {
namespace {

constexpr double k_deg = k_pi / 180.0;

TEST(MachineHome, DefaultIsZAtItsUpperLimitEverythingElseAtZeroWithinTravel) {
  const Machine p = builtin_machine("paper-bc").value();  // Z travel [-200, 500]
  const Axes5 h = reference_point(p, 0);
  EXPECT_EQ(h.v, (std::array<double, 5>{0, 0, 500, 0, 0}));
  EXPECT_EQ(reference_point(p, 1).v, h.v);  // the second reference defaults to home
  Machine m = p;
  m.linear[0].min_mm = 10;    // 0 outside the travel: clamped to 10
  m.linear[2].max_mm = std::numeric_limits<double>::infinity();  // no upper limit: 0
  m.rotary[0].min_rad = 5 * k_deg;
  const Axes5 c = reference_point(m, 0);
  EXPECT_EQ(c.v, (std::array<double, 5>{10, 0, 0, 5 * k_deg, 0}));
}

TEST(MachineHome, ReadFromTheFileAndWrittenBack) {
  const std::string base = machine_to_toml(builtin_machine("paper-bc").value());
  auto m = parse_machine_toml(base + "[home]\nX_mm = 100\nZ_mm = 400\nC_deg = -30\n"
                                     "[second_reference]\nY_mm = 20\n",
                              "h.toml");
  ASSERT_TRUE(m) << m.error().to_string();
  ASSERT_TRUE(m->reference[0]);
  EXPECT_EQ(m->reference[0]->v, (std::array<double, 5>{100, 0, 400, 0, -30 * k_deg}));
  // The second reference starts from home for the axes it leaves out.
  EXPECT_EQ(m->reference[1]->v, (std::array<double, 5>{100, 20, 400, 0, -30 * k_deg}));
  auto back = parse_machine_toml(machine_to_toml(*m), "b.toml");
  ASSERT_TRUE(back) << back.error().to_string();
  for (int k = 0; k < 2; ++k) {
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_NEAR((*back->reference[k])[i], (*m->reference[k])[i], 1e-14);
    }
  }
}

TEST(MachineHome, OutOfTravelOrUnknownKeysAreLocatedErrors) {
  const std::string base = machine_to_toml(builtin_machine("paper-bc").value());
  const int lines = static_cast<int>(std::count(base.begin(), base.end(), '\n'));
  auto a = parse_machine_toml(base + "[home]\nZ_mm = 600\n", "h.toml");
  ASSERT_FALSE(a);
  EXPECT_EQ(a.error().where.line, lines + 1);
  EXPECT_NE(a.error().message.find("key 'home': puts axis Z = 600.000 mm beyond its travel"),
            std::string::npos)
      << a.error().message;
  auto b = parse_machine_toml(base + "[home]\nA_deg = 0\n", "h.toml");
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().message.find("key 'home.A_deg': unknown key (allowed here: X_mm, Y_mm, Z_mm, B_deg, C_deg)"),
            std::string::npos)
      << b.error().message;
  auto c = parse_machine_toml(base + "[second_reference]\nB_deg = 130\n", "h.toml");
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("B = 130.000 deg beyond its travel"), std::string::npos);
  // validate() checks a machine built in code as well.
  Machine m = builtin_machine("paper-bc").value();
  Axes5 bad;
  bad.v = {0, 0, -300, 0, 0};
  m.reference[0] = bad;
  auto v = validate(m);
  ASSERT_FALSE(v);
  EXPECT_NE(v.error().message.find("home position puts axis Z"), std::string::npos);
}

}  // namespace
}  // namespace rotsync::kinematics
