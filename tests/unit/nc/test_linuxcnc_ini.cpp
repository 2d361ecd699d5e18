// LinuxCNC INI files and LinuxCNC programs as the control model reads them.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/nc/linuxcnc_program.hpp"

namespace rotsync::nc {
namespace {

const std::filesystem::path k_dir = std::filesystem::path(ROTSYNC_SOURCE_DIR) / "tests" / "linuxcnc";

std::string minimal_ini(const std::string& extra_kins = "") {
  std::string s =
      "[EMCMOT]\nSERVO_PERIOD = 500000\n[TRAJ]\nCOORDINATES = XYZBC\nLINEAR_UNITS = mm\n"
      "MAX_LINEAR_VELOCITY = 100\n[KINS]\nKINEMATICS = xyzbc-trt-kins\n" +
      extra_kins;
  for (const char* a : {"X", "Y", "Z", "B", "C"}) {
    s += std::string("[AXIS_") + a + "]\nMAX_VELOCITY = 50\nMAX_ACCELERATION = 500\n";
  }
  return s + "[JOINT_2]\nHOME = 7\n";
}

TEST(LinuxcncIni, ReadsTheHarnessConfiguration) {
  auto c = read_linuxcnc_ini(k_dir / "xyzbc-trt.ini");
  ASSERT_TRUE(c) << c.error().to_string();
  EXPECT_DOUBLE_EQ(c->servo_period_s, 0.001);
  EXPECT_DOUBLE_EQ(c->max_linear_velocity, 200.0);
  EXPECT_TRUE(c->arc_blend_enable);
  EXPECT_EQ(c->kins, LinuxcncKins::XyzbcTrt);
  EXPECT_FALSE(c->axis[3].present);  // no A
  EXPECT_DOUBLE_EQ(c->axis[1].max_velocity, 150.0);
  EXPECT_DOUBLE_EQ(c->axis[2].max_acceleration, 600.0);
  EXPECT_DOUBLE_EQ(c->axis[5].max_velocity, 360.0);
  EXPECT_DOUBLE_EQ(c->joint_min[3], -120.0);
  ASSERT_EQ(c->tool_length.count(1), 1U);
  EXPECT_DOUBLE_EQ(c->tool_length.at(1), 50.0);
}

TEST(LinuxcncIni, KinematicsParametersAndIdentity) {
  auto c = parse_linuxcnc_ini(minimal_ini("X_ROT_POINT = 1.5\nZ_OFFSET = -2\n"), "m.ini", ".");
  ASSERT_TRUE(c) << c.error().to_string();
  EXPECT_DOUBLE_EQ(c->servo_period_s, 0.0005);
  EXPECT_DOUBLE_EQ(c->rot_point[0], 1.5);
  EXPECT_DOUBLE_EQ(c->z_offset, -2.0);
  EXPECT_DOUBLE_EQ(c->joint_home[2], 7.0);
  std::string ident = minimal_ini();
  ident.replace(ident.find("xyzbc-trt-kins"), 14, "xyzbc-trt-kins sparm=identityfirst");
  auto i = parse_linuxcnc_ini(ident, "m.ini", ".");
  ASSERT_TRUE(i);
  EXPECT_EQ(i->kins, LinuxcncKins::Identity);
  EXPECT_TRUE(i->switchable);
}

TEST(LinuxcncIni, ErrorsNameTheKeyAndLine) {
  std::string s = minimal_ini();
  s.replace(s.find("[AXIS_Y]\nMAX_VELOCITY = 50\n"), 27, "[AXIS_Y]\n");
  auto missing = parse_linuxcnc_ini(s, "m.ini", ".");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("[AXIS_Y]MAX_VELOCITY is missing"), std::string::npos)
      << missing.error().message;

  auto bad = parse_linuxcnc_ini("[EMCMOT]\nSERVO_PERIOD = fast\n", "m.ini", ".");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::Parse);
  EXPECT_EQ(bad.error().to_string(),
            "m.ini:2:1: error: [EMCMOT]SERVO_PERIOD must be a number (got 'fast')");

  std::string kins = minimal_ini();
  kins.replace(kins.find("xyzbc-trt-kins"), 14, "5axiskins");
  auto k = parse_linuxcnc_ini(kins, "m.ini", ".");
  ASSERT_FALSE(k);
  EXPECT_EQ(k.error().code, ErrorCode::Unsupported);
  EXPECT_NE(k.error().message.find("'5axiskins'"), std::string::npos);

  auto tbl = parse_linuxcnc_ini(minimal_ini() + "[EMCIO]\nTOOL_TABLE = nowhere.tbl\n", "m.ini", ".");
  ASSERT_FALSE(tbl);
  EXPECT_EQ(tbl.error().code, ErrorCode::Io);
}

LinuxcncConfig harness() { return *read_linuxcnc_ini(k_dir / "xyzbc-trt.ini"); }

TEST(LinuxcncProgramReader, ToolLengthOffsetIncrementalAndModes) {
  const std::string text =
      "G21 G90 G61\nT1 M6\nG43 H1\nG0 X1 Y2 Z3 B4 C5\nG91 G1 X1 F600\nG64 P0.01 G90\n"
      "G1 Z0\nG49\nG0 Z0\nM2\n";
  auto p = read_linuxcnc_program(text, "p.ngc", harness(), {});
  ASSERT_TRUE(p) << p.error().to_string();
  ASSERT_EQ(p->moves.size(), 4U);
  EXPECT_TRUE(p->moves[0].rapid);
  EXPECT_EQ(p->moves[0].line, 4);
  EXPECT_DOUBLE_EQ(p->moves[0].end[2], 53.0);  // Z3 + tool 1 (50 mm) in world coordinates
  EXPECT_DOUBLE_EQ(p->moves[0].end[5], 5.0);
  EXPECT_EQ(p->moves[0].term, LinuxcncTerm::Exact);  // G61 = exact path
  EXPECT_DOUBLE_EQ(p->moves[1].end[0], 2.0);
  EXPECT_DOUBLE_EQ(p->moves[1].feed, 10.0);  // mm/s
  EXPECT_DOUBLE_EQ(p->moves[1].end[2], 53.0);
  EXPECT_EQ(p->moves[2].term, LinuxcncTerm::Blend);
  EXPECT_DOUBLE_EQ(p->moves[2].tolerance_mm, 0.01);
  EXPECT_DOUBLE_EQ(p->moves[2].end[2], 50.0);
  EXPECT_DOUBLE_EQ(p->moves[3].end[2], 0.0);  // offset off again
  EXPECT_DOUBLE_EQ(p->moves[3].tool_offset_mm, 0.0);
}

TEST(LinuxcncProgramReader, WhatIsNotModelledIsAnErrorNamingTheLine) {
  const auto err = [](const std::string& text) {
    auto p = read_linuxcnc_program(text, "p.ngc", harness(), {});
    return p ? std::string("ok") : p.error().to_string();
  };
  EXPECT_EQ(err("G21\nG1 X1 F100\nG2 X2 Y1 R1\n"),
            "p.ngc:3:1: error: G2: an arc is not modelled by rotsync's LinuxCNC control");
  EXPECT_EQ(err("G0 X1\nG4 P1\n"),
            "p.ngc:2:1: error: G4: a dwell is not modelled by rotsync's LinuxCNC control");
  EXPECT_EQ(err("G0 X1\nM428\n"),
            "p.ngc:2:1: error: M428: switching kinematics after the first move is not "
            "modelled by rotsync's LinuxCNC control");
  EXPECT_EQ(err("G0 X1 A3\n"),
            "p.ngc:1:7: error: A3: an axis missing from [TRAJ]COORDINATES is not modelled by "
            "rotsync's LinuxCNC control");
  EXPECT_EQ(err("G1 X1\n"), "p.ngc:1:1: error: G1 without a feed (F) > 0");
  EXPECT_EQ(err("G43 H7\n"),
            "p.ngc:1:1: error: G43 with tool 7: it is not in the tool table of " +
                (k_dir / "xyzbc-trt.ini").string());
  auto tcp = read_linuxcnc_program("M428\nG0 X1\nM2\n", "p.ngc", harness(), {});
  ASSERT_TRUE(tcp);
  EXPECT_FALSE(tcp->tcp);
}

// LinuxCNC's stock remap subs (428remap.ngc, 429remap.ngc of the sample configurations) set
// switchkins type 1 with M428 and type 0 with M429; type 0 is the startup kinematics, the
// identity with sparm=identityfirst (the stock xyzbc-trt.ini), else xyzbc-trt-kins.
TEST(LinuxcncProgram, M428AndM429FollowTheSwitchkinsTypes) {
  const LinuxcncConfig plain = harness();
  ASSERT_TRUE(plain.switchable);
  ASSERT_EQ(plain.kins, LinuxcncKins::XyzbcTrt);
  auto read = [](const LinuxcncConfig& c, const char* text) {
    auto p = read_linuxcnc_program(text, "p.ngc", c, {});
    EXPECT_TRUE(p) << (p ? "" : p.error().to_string());
    return p ? p->tcp : false;
  };
  EXPECT_TRUE(read(plain, "G0 X1\nM2\n"));
  EXPECT_TRUE(read(plain, "M429\nG0 X1\nM2\n"));
  EXPECT_FALSE(read(plain, "M428\nG0 X1\nM2\n"));
  LinuxcncConfig first = plain;  // sparm=identityfirst
  first.kins = LinuxcncKins::Identity;
  EXPECT_FALSE(read(first, "G0 X1\nM2\n"));
  EXPECT_TRUE(read(first, "M428\nG0 X1\nM2\n"));
  EXPECT_FALSE(read(first, "M429\nG0 X1\nM2\n"));
  LinuxcncConfig triv = plain;  // trivkins: nothing to switch
  triv.kins = LinuxcncKins::Identity;
  triv.switchable = false;
  EXPECT_FALSE(read(triv, "G0 X1\nM2\n"));
  auto bad = read_linuxcnc_program("M428\nG0 X1\nM2\n", "p.ngc", triv, {});
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("without xyzbc-trt-kins"), std::string::npos);
}

}  // namespace
}  // namespace rotsync::nc
