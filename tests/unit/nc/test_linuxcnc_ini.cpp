// LinuxCNC INI files and LinuxCNC programs as the control model reads them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/nc/linuxcnc_program.hpp"

namespace rotsync::nc {
namespace {

const std::filesystem::path k_dir =
    std::filesystem::path(ROTSYNC_SOURCE_DIR) / "tests" / "linuxcnc";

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
}

// Issue 27: a `#INCLUDE file` line was skipped as a comment, so the included keys were
// silently missing. LinuxCNC's launcher (scripts/linuxcnc) expands #INCLUDE, one level, from
// the INI's folder, and goes on without a file it cannot read: so does rotsync, and a bad
// value names the included file's line.
TEST(LinuxcncIni, IncludeIsExpandedOneLevelFromTheIniFolder) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rotsync-ini-include-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::string base = minimal_ini();
  const auto cut = base.find("[AXIS_X]");
  const std::string axes = base.substr(cut);
  base = base.substr(0, cut);
  {
    std::ofstream(dir / "axes.inc") << "#INCLUDE nested.inc\n" << axes;
    std::ofstream(dir / "nested.inc") << "[TRAJ]\nMAX_LINEAR_VELOCITY = 1\n";
  }
  auto r = parse_linuxcnc_ini(base + "#INCLUDE axes.inc\n", "m.ini", dir);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_DOUBLE_EQ(r->axis[1].max_velocity, 50.0);
  EXPECT_DOUBLE_EQ(r->max_linear_velocity, 100.0);  // the nested #INCLUDE is a comment
  EXPECT_TRUE(r->warnings.empty());

  std::string bad_axes = axes;
  bad_axes.replace(bad_axes.find("MAX_VELOCITY = 50"), 17, "MAX_VELOCITY = fast");
  std::ofstream(dir / "bad.inc") << bad_axes;
  auto bad = parse_linuxcnc_ini(base + "#INCLUDE bad.inc\n", "m.ini", dir);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().to_string(), (dir / "bad.inc").string() +
                                         ":2:1: error: [AXIS_X]MAX_VELOCITY must be a number "
                                         "(got 'fast')");

  auto missing = parse_linuxcnc_ini(base + "#INCLUDE none.inc\n" + axes, "m.ini", dir);
  ASSERT_TRUE(missing) << missing.error().to_string();
  ASSERT_EQ(missing->warnings.size(), 1U);
  EXPECT_EQ(missing->warnings[0].where.line, 9);
  EXPECT_NE(missing->warnings[0].message.find("#INCLUDE none.inc"), std::string::npos);
  // A comment that merely starts with '#' is still a comment.
  EXPECT_TRUE(parse_linuxcnc_ini("# INCLUDEs none\n" + minimal_ini(), "m.ini", "."));
  std::filesystem::remove_all(dir);
}

// Issue 22: LinuxCNC starts without the tool table an INI names when it does not exist (its
// log is the same as with an empty table); rotsync warns, naming the INI line, and runs.
TEST(LinuxcncIni, MissingToolTableIsWarnedNotRefused) {
  auto tbl =
      parse_linuxcnc_ini(minimal_ini() + "[EMCIO]\nTOOL_TABLE = nowhere.tbl\n", "m.ini", ".");
  ASSERT_TRUE(tbl) << tbl.error().to_string();
  EXPECT_TRUE(tbl->tool_length.empty());
  ASSERT_EQ(tbl->warnings.size(), 1U);
  EXPECT_EQ(tbl->warnings[0].where.line, 27);
  EXPECT_NE(tbl->warnings[0].message.find("nowhere.tbl' does not exist"), std::string::npos)
      << tbl->warnings[0].message;
  auto dir = parse_linuxcnc_ini(minimal_ini() + "[EMCIO]\nTOOL_TABLE = .\n", "m.ini", k_dir);
  ASSERT_FALSE(dir);
  EXPECT_NE(dir.error().message.find("is a directory"), std::string::npos) << dir.error().message;
}

// Issue 27 (C3): values that made the model allocate gigabytes, run forever or print inf
// are refused naming the key, its range and the line.
TEST(LinuxcncIni, ValuesOutOfRangeNameTheKeyAndRange) {
  const auto err = [](const std::string& from, const std::string& to) {
    std::string s = minimal_ini("X_ROT_POINT = 0\n");
    s.replace(s.find(from), from.size(), to);
    auto c = parse_linuxcnc_ini(s, "m.ini", ".");
    return c ? std::string("ok") : c.error().to_string();
  };
  EXPECT_EQ(err("SERVO_PERIOD = 500000", "SERVO_PERIOD = 10"),
            "m.ini:2:1: error: [EMCMOT]SERVO_PERIOD must be in [10000, 1e+08] ns (got 10)");
  EXPECT_EQ(err("SERVO_PERIOD = 500000", "SERVO_PERIOD = 1e308"),
            "m.ini:2:1: error: [EMCMOT]SERVO_PERIOD must be in [10000, 1e+08] ns (got 1e308)");
  EXPECT_EQ(err("SERVO_PERIOD = 500000", "SERVO_PERIOD = 1e-320"),
            "m.ini:2:1: error: [EMCMOT]SERVO_PERIOD must be in [10000, 1e+08] ns (got 1e-320)");
  EXPECT_EQ(err("X_ROT_POINT = 0", "X_ROT_POINT = 1e308"),
            "m.ini:9:1: error: [KINS]X_ROT_POINT must be in [-100000, 100000] mm (got 1e308)");
  EXPECT_EQ(err("[AXIS_X]\nMAX_VELOCITY = 50", "[AXIS_X]\nMAX_VELOCITY = 1e-320"),
            "m.ini:11:1: error: [AXIS_X]MAX_VELOCITY must be in [0.001, 1e+06] mm/s (got 1e-320)");
  EXPECT_EQ(err("[AXIS_B]\nMAX_VELOCITY = 50\nMAX_ACCELERATION = 500",
                "[AXIS_B]\nMAX_VELOCITY = 50\nMAX_ACCELERATION = 1e-300"),
            "m.ini:21:1: error: [AXIS_B]MAX_ACCELERATION must be in [0.001, 1e+09] deg/s² (got "
            "1e-300)");
}

// Issue 22: LinuxCNC's stock xyzbc-trt configuration sets the kinematics parameters as HAL
// pins ([HAL]HALCMD: sets of a signal netted to the pin, setp of a pin), not in [KINS];
// rotsync's harness sets them in its HAL file from [KINS] values.
TEST(LinuxcncIni, KinematicsParametersFromTheHal) {
  const std::string hal =
      "[HAL]\nHALFILE = LIB:basic_sim.tcl\nHALCMD = net :tool-offset motion.tooloffset.z\n"
      "HALCMD = net :tool-offset xyzbc-trt-kins.tool-offset\n"
      "HALCMD = net  :x-offset     xyzbc-trt-kins.x-offset    xyzbc-trt-gui.x-offset\n"
      "HALCMD = sets :x-offset     -20\nHALCMD = setp xyzbc-trt-kins.z-rot-point 3.5\n";
  auto c = parse_linuxcnc_ini(minimal_ini() + hal, "m.ini", ".");
  ASSERT_TRUE(c) << c.error().to_string();
  EXPECT_DOUBLE_EQ(c->x_offset, -20.0);
  EXPECT_DOUBLE_EQ(c->rot_point[2], 3.5);
  EXPECT_DOUBLE_EQ(c->z_offset, 0.0);
  EXPECT_TRUE(c->kins_tool_offset);
  EXPECT_TRUE(c->warnings.empty());
  // No net from motion.tooloffset.z to the kinematics: they never see the tool length.
  auto lone = parse_linuxcnc_ini(minimal_ini() + "[HAL]\nHALCMD = sets :x 1\n", "m.ini", ".");
  ASSERT_TRUE(lone);
  EXPECT_FALSE(lone->kins_tool_offset);
  // [KINS] values the HAL does not set are rotsync's alone: LinuxCNC uses 0 (warned).
  auto kins = parse_linuxcnc_ini(minimal_ini("Z_OFFSET = 4\n") + hal, "m.ini", ".");
  ASSERT_TRUE(kins);
  ASSERT_EQ(kins->warnings.size(), 1U);
  EXPECT_NE(kins->warnings[0].message.find("LinuxCNC uses 0"), std::string::npos);
  auto harness = read_linuxcnc_ini(k_dir / "xyzbc-trt-stock.ini");
  ASSERT_TRUE(harness) << harness.error().to_string();
  EXPECT_DOUBLE_EQ(harness->x_offset, -20.0);
  EXPECT_DOUBLE_EQ(harness->z_offset, -15.0);
  EXPECT_DOUBLE_EQ(harness->rot_point[1], 5.0);
  auto bad = parse_linuxcnc_ini(
      minimal_ini() + "[HAL]\nHALCMD = setp xyzbc-trt-kins.x-offset 1e9\n", "m.ini", ".");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().to_string(),
            "m.ini:27:1: error: xyzbc-trt-kins.x-offset must be in [-100000, 100000] mm (got 1e9)");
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

// G2/G3 as rs274ngc hands them to emccanon's ARC_FEED: the centre from I J K (relative, or
// absolute under G90.1) or from R (the shorter arc for R > 0), in world coordinates (work
// offsets added), the plane's normal and the turn; expected values by construction.
TEST(LinuxcncProgramReader, ArcsGiveTheCentreNormalAndTurnsOfArcFeed) {
  const auto arcs = [](const std::string& text) {
    auto p = read_linuxcnc_program(text, "p.ngc", harness(), {});
    EXPECT_TRUE(p) << (p ? "" : p.error().to_string());
    std::vector<LinuxcncMove> out;
    if (p) {
      for (const auto& m : p->moves) {
        if (m.arc) out.push_back(m);
      }
    }
    return out;
  };
  const auto c = arcs(
      "G21 G90 G17 G10 L2 P1 X100 Y50\nG1 X10 Y0 F600\nG3 X0 Y10 I-10 J0\nG3 X10 Y0 R-10\n"
      "G2 X-10 Y0 I-10 P3\nG18 G2 X0 Z10 I10 K0\nG19 G3 Y10 Z0 J0 K-10\nG90.1 G17 G3 X10 Y0 I0 J0\n"
      "M2\n");
  ASSERT_EQ(c.size(), 6U);
  const auto expect = [](const LinuxcncMove& m, std::array<double, 3> centre,
                         std::array<double, 3> normal, int rotation) {
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(m.center[k], centre[k], 1e-12) << "line " << m.line << " axis " << k;
      EXPECT_EQ(m.normal[k], normal[k]) << "line " << m.line;
    }
    EXPECT_EQ(m.rotation, rotation) << "line " << m.line;
  };
  expect(c[0], {100.0, 50.0, 0.0}, {0.0, 0.0, 1.0}, 1);
  expect(c[1], {100.0, 50.0, 0.0}, {0.0, 0.0, 1.0}, 1);  // R < 0: the 270° arc's centre
  expect(c[2], {100.0, 50.0, 0.0}, {0.0, 0.0, 1.0}, -3);
  expect(c[3], {100.0, 50.0, 0.0}, {0.0, 1.0, 0.0}, -1);  // G18: I (X) and K (Z)
  expect(c[4], {100.0, 50.0, 0.0}, {1.0, 0.0, 0.0}, 1);   // G19: J (Y) and K (Z)
  expect(c[5], {100.0, 50.0, 0.0}, {0.0, 0.0, 1.0}, 1);   // G90.1: the centre absolute
}

TEST(LinuxcncProgramReader, WhatIsNotModelledIsAnErrorNamingTheLine) {
  const auto err = [](const std::string& text) {
    auto p = read_linuxcnc_program(text, "p.ngc", harness(), {});
    return p ? std::string("ok") : p.error().to_string();
  };
  EXPECT_EQ(err("G21\nG1 X1 F100\nG81 X2 Y1 R1 Z-1\n"),
            "p.ngc:3:1: error: G81: this G code is not modelled by rotsync's LinuxCNC control");
  // Arcs LinuxCNC's interpreter refuses (rs274ngc's checks, its default tolerances in mm).
  EXPECT_EQ(err("G1 X10 F100\nG3 X0 Y10.1 I-10\n"),
            "p.ngc:2:1: error: the radius to the arc's end (10.1000) differs from the radius to "
            "its start (10.0000) by more than LinuxCNC allows");
  EXPECT_EQ(err("G1 X10 F100\nG3 X0 Y10 I-10 K1\n"),
            "p.ngc:2:16: error: K in G17: the arc's centre is in the plane");
  EXPECT_EQ(err("G1 X10 F100\nG2 X-10 R9.9\n"),
            "p.ngc:2:9: error: R is too small to reach the end point");
  EXPECT_EQ(err("G1 X10 F100\nG2 X-10 I-10 P1.5\n"),
            "p.ngc:2:14: error: P of G2/G3 (turns) must be an integer in [1, 10000]");
  EXPECT_EQ(err("G1 X10 F100 I1\n"),
            "p.ngc:1:13: error: I, J, K and R are read with G2 or G3 only");
  EXPECT_EQ(err("G0 X1\nM428\n"),
            "p.ngc:2:1: error: M428: switching kinematics after the first move is not "
            "modelled by rotsync's LinuxCNC control");
  EXPECT_EQ(err("G0 X1 A3\n"),
            "p.ngc:1:7: error: A3: an axis missing from [TRAJ]COORDINATES is not modelled by "
            "rotsync's LinuxCNC control");
  EXPECT_EQ(err("G1 X1\n"), "p.ngc:1:1: error: G1 without a feed (F) > 0");
  EXPECT_EQ(err("G43 H7\n"), "p.ngc:1:1: error: G43 with tool 7: it is not in the tool table of " +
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

// Issue 27 (C3): a G code beyond any number LinuxCNC has was read as G0, tool numbers
// beyond int became tool -2147483648, a directory as a program exited 0.
TEST(LinuxcncProgramReader, HugeCodesAndToolNumbersAreRefusedLocated) {
  const auto err = [](const std::string& text) {
    auto p = read_linuxcnc_program(text, "p.ngc", harness(), {});
    return p ? std::string("ok") : p.error().to_string();
  };
  EXPECT_EQ(err("G0 X1\nG99999999999999999999 X2\n"),
            "p.ngc:2:1: error: G1e+20: this G code is not modelled by rotsync's LinuxCNC control");
  EXPECT_EQ(err("M99999999999\n"),
            "p.ngc:1:1: error: M1e+11: this M code is not modelled by rotsync's LinuxCNC control");
  EXPECT_EQ(err("G0 X1\nT3000000000 M6\n"),
            "p.ngc:2:1: error: T3e+09: a tool number must be an integer in [0, 1e+08]");
  EXPECT_EQ(err("G43 H-1\n"),
            "p.ngc:1:5: error: H-1: a tool number must be an integer in [0, 1e+08]");
  auto dir = read_linuxcnc_program_file(k_dir / "programs", harness(), {});
  ASSERT_FALSE(dir);
  EXPECT_EQ(dir.error().code, ErrorCode::Io);
  EXPECT_NE(dir.error().message.find("is a directory"), std::string::npos);
}

// Issue 22: LinuxCNC's task sends spindle, coolant, tool, dwell and offset commands only
// once motion has stopped, and the next move after them: that move starts a new queue, with
// the wait assumed (one servo cycle per motion command, iocontrol's cycle per IO command,
// the dwell's P), and a warning names the line.
TEST(LinuxcncProgramReader, QueueBustersStartANewQueueAndWarn) {
  const std::string text =
      "G21 G61\nG0 X1\nG1 X2 F600\nM3 S1000\nG1 X3\nG1 X4\nM8\nG1 X5\nG4 P0.5\nG1 X6\n"
      "G43 H1\nG1 X7\nG55\nG1 X8\nG55\nG1 X9\nM2\n";  // the second G55 changes nothing
  auto p = read_linuxcnc_program(text, "p.ngc", harness(), {});
  ASSERT_TRUE(p) << p.error().to_string();
  ASSERT_EQ(p->moves.size(), 9U);
  const std::vector<bool> starts = {true, false, true, false, true, true, true, true, false};
  const std::vector<double> waits = {0.0, 0.0, 0.002, 0.0, 0.1, 0.501, 0.001, 0.0, 0.0};
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(p->moves[i].queue_start, starts[i]) << i;
    EXPECT_NEAR(p->moves[i].wait_s, waits[i], 1e-12) << i;
  }
  std::vector<int> lines;
  for (const auto& d : p->warnings) lines.push_back(d.where.line);
  EXPECT_EQ(lines, (std::vector<int>{4, 7, 9, 11, 13}));
  EXPECT_NE(p->warnings[2].message.find("G4 P0.5"), std::string::npos);
}

// G10 L2/L20, G54-G59.3, G92/G92.1/G92.2/G92.3 and G10 L1/L10: world = program + work
// offset + G92 offset + tool length (in Z), worked out by hand for each move.
TEST(LinuxcncProgramReader, WorkOffsetsAndG92) {
  const std::string text =
      "G21 G90 G61\nG10 L2 P1 X5 Y3\nG54\nG1 X2 Y2 F600\n"  // world (7, 5, 0)
      "G10 L2 P2 X-5 Z1\nG55\nG1 X2 Y2\n"         // (-3, 2); Z unprogrammed stays at world 0
      "G92 X0 Y0\nG1 X3 Y1\n"                     // G92 = (-3 - (-5), 2 - 0) = (2, 2): (0, 3)
      "G92.2\nG1 X1\n"                            // off: X = 1 - 5 = -4
      "G92.3\nG1 Y0\n"                            // back on: Y = 0 + 0 + 2 = 2
      "G92.1\nG54\nG10 L20 P1 X1 Y1\nG1 X2 Y2\n"  // G54 = (-4 - 1, 2 - 1): (-3, 3)
      "G10 L1 P2 Z7\nT2 M6 G43\nG1 Z0\n"          // Z = 0 + 0 + 7 (tool 2 now 7 mm)
      "G10 L10 P2 Z1\nG43\nG1 Z0\n"               // length = 7 - 0 - 1 = 6: Z 6
      "M2\n";
  auto p = read_linuxcnc_program(text, "p.ngc", harness(), {});
  ASSERT_TRUE(p) << p.error().to_string();
  ASSERT_EQ(p->moves.size(), 8U);
  const std::vector<std::array<double, 3>> want = {{7, 5, 0},  {-3, 2, 0}, {0, 3, 0},  {-4, 3, 0},
                                                   {-4, 2, 0}, {-3, 3, 0}, {-3, 3, 7}, {-3, 3, 6}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    for (std::size_t k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(p->moves[i].end[k], want[i][k]) << i << k;
  }
}

// emccanon's naive CAM detector under G64 P (Q = P): straight feed moves whose corners lie
// within the tolerance of the line from the chain's start to its end become one move, named
// by the last line; a corner beyond it, a rotary move, a feed or mode change ends the chain.
TEST(LinuxcncProgram, NaiveCamJoinsNearlyCollinearMovesWithinG64Q) {
  // Corners 0.004 and 0.003 mm off the line (0,0)-(30,0): joined.
  auto p = read_linuxcnc_program("G64 P0.005\nG1 X10 Y0.004 F600\nG1 X20 Y0.003\nG1 X30 Y0\nM2\n",
                                 "p.ngc", harness(), {});
  ASSERT_TRUE(p) << p.error().to_string();
  ASSERT_EQ(p->moves.size(), 1U);
  EXPECT_EQ(p->moves[0].line, 4);
  EXPECT_DOUBLE_EQ(p->moves[0].end[0], 30.0);
  // 0.006 mm off: beyond P0.005, two moves; a feed change or a G64 word ends the chain too.
  for (const char* text : {"G64 P0.005\nG1 X10 Y0.006 F600\nG1 X20 Y0\nM2\n",
                           "G64 P0.005\nG1 X10 Y0.001 F600\nG1 X20 Y0 F700\nM2\n",
                           "G64 P0.005\nG1 X10 Y0.001 F600\nG64 P0.005\nG1 X20 Y0\nM2\n",
                           "G64 P0.005\nG1 X10 Y0.001 F600\nG1 X20 Y0 C1\nM2\n",
                           "G64\nG1 X10 Y0.001 F600\nG1 X20 Y0\nM2\n"}) {
    auto q = read_linuxcnc_program(text, "p.ngc", harness(), {});
    ASSERT_TRUE(q) << q.error().to_string();
    EXPECT_EQ(q->moves.size(), 2U) << text;
  }
}

// [RS274NGC]CENTER_ARC_RADIUS_TOLERANCE_MM: rs274ngc refuses an I J K arc whose end radius
// differs from its start radius by more than it (and by more than 0.1 % of the radius).
TEST(LinuxcncIni, CenterArcRadiusToleranceIsRead) {
  // Start (0,0), centre (1,0): r1 = 1; end (2.002,0): r2 = 1.002, 0.002 mm (0.2 %) off.
  const std::string prog = "G1 X0 Y0 F600\nG2 X2.002 Y0 I1 J0\nM2\n";
  auto tight = parse_linuxcnc_ini(
      minimal_ini() + "[RS274NGC]\nCENTER_ARC_RADIUS_TOLERANCE_MM = 0.001\n", "m.ini", ".");
  ASSERT_TRUE(tight) << tight.error().to_string();
  EXPECT_DOUBLE_EQ(tight->center_arc_radius_tolerance_mm, 0.001);
  EXPECT_FALSE(read_linuxcnc_program(prog, "p.ngc", *tight, {}));
  auto dflt = parse_linuxcnc_ini(minimal_ini(), "m.ini", ".");
  ASSERT_TRUE(dflt);
  EXPECT_NEAR(dflt->center_arc_radius_tolerance_mm, 0.02 * std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(read_linuxcnc_program(prog, "p.ngc", *dflt, {}));
  // beyond rs274ngc's limits [0.001, 0.0283]: refused naming the key
  auto bad = parse_linuxcnc_ini(
      minimal_ini() + "[RS274NGC]\nCENTER_ARC_RADIUS_TOLERANCE_MM = 0.1\n", "m.ini", ".");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().to_string().find("CENTER_ARC_RADIUS_TOLERANCE_MM"), std::string::npos);
}

}  // namespace
}  // namespace rotsync::nc
