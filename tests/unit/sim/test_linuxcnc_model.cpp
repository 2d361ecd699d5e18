// The LinuxCNC control model: inverse kinematics of every planned point against
// xyzbc-trt-kins's formula J = Ry(B)(Rz(C)(P - r) - d) + d + r with d = (x-offset, 0,
// z-offset + tool offset), written out here; and the model against LinuxCNC logs sampled by
// the harness in tests/linuxcnc (tests/data/linuxcnc-harness/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "linuxcnc/compare.hpp"
#include "rotsync/sim/linuxcnc.hpp"

namespace rotsync::sim {
namespace {

namespace fs = std::filesystem;
const fs::path k_src = fs::path(ROTSYNC_SOURCE_DIR);

/// The test INI with rotation point (10, 20, 30), x-offset 40 and z-offset 60.
Result<nc::LinuxcncConfig> offset_config() {
  auto cfg = nc::read_linuxcnc_ini(k_src / "tests/linuxcnc/xyzbc-trt.ini");
  if (cfg) {
    cfg->rot_point = {10.0, 20.0, 30.0};
    cfg->x_offset = 40.0;
    cfg->z_offset = 60.0;
  }
  return cfg;
}

TEST(LinuxcncModel, InverseKinematicsIsXyzbcTrtKinsWithToolOffset) {
  auto cfg = offset_config();
  ASSERT_TRUE(cfg);
  auto home = linuxcnc_home_world(*cfg, std::nullopt, true);
  ASSERT_TRUE(home);
  // Joints at home are 0: the world point is the FK of 0, here the home of the formula.
  auto prog = nc::read_linuxcnc_program_file(k_src / "tests/linuxcnc/programs/tool_length.ngc",
                                             *cfg, *home);
  ASSERT_TRUE(prog) << prog.error().to_string();
  std::size_t checked = 0;
  auto r = simulate_linuxcnc(*prog, *cfg, std::nullopt, [&](const LinuxcncSample& s) {
    const double b = deg_to_rad(s.world[4]), c = deg_to_rad(s.world[5]);
    const double L = 50.0;  // G43 H1 (tool 1 of the tool table) before the first move
    const double px = s.world[0] - 10.0, py = s.world[1] - 20.0, pz = s.world[2] - 30.0;
    const double dx = 40.0, dz = 60.0 + L;
    const double ux = std::cos(c) * px - std::sin(c) * py - dx;
    const double uy = std::sin(c) * px + std::cos(c) * py;
    const double uz = pz - dz;
    const double jx = std::cos(b) * ux + std::sin(b) * uz + dx + 10.0;
    const double jy = uy + 20.0;
    const double jz = -std::sin(b) * ux + std::cos(b) * uz + dz + 30.0;
    if (s.line == 0) return;
    EXPECT_NEAR(s.coarse[0], jx, 1e-9);
    EXPECT_NEAR(s.coarse[1], jy, 1e-9);
    EXPECT_NEAR(s.coarse[2], jz, 1e-9);
    EXPECT_DOUBLE_EQ(s.coarse[3], s.world[4]);
    EXPECT_DOUBLE_EQ(s.coarse[4], s.world[5]);
    ++checked;
  });
  ASSERT_TRUE(r);
  EXPECT_GT(checked, 1000U);
}

// A pose held while tilted (a dwell, then the rest after the end) gives joint commands that do
// not change from one cycle to the next, across the model's blocks of cycles: the rotary
// axes' cos and sin are vectorised, and one angle must not round two ways.
TEST(LinuxcncModel, AHeldTiltGivesJointsThatDoNotChange) {
  auto cfg = offset_config();
  ASSERT_TRUE(cfg);
  auto home = linuxcnc_home_world(*cfg, std::nullopt, true);
  ASSERT_TRUE(home);
  const std::string text =
      "G21 G90 G94 G17 G40 G49 G61\nG1 X12.3 Y-45.6 Z7.8 B-31.7 C123.4 F3000\nG4 P0.7\n"
      "G1 X-20.1 B17.9 C-77.7\nM2\n";
  auto prog = nc::read_linuxcnc_program(text, "held.ngc", *cfg, *home);
  ASSERT_TRUE(prog) << prog.error().to_string();
  for (const std::size_t rest : {900, 901, 902, 903}) {  // the last block's length mod 4 varies
    std::vector<LinuxcncSample> v;
    auto r = simulate_linuxcnc(
        *prog, *cfg, std::nullopt, [&](const LinuxcncSample& s) { v.push_back(s); }, rest);
    ASSERT_TRUE(r) << r.error().to_string();
    std::size_t held = 0;
    for (std::size_t i = 4; i < v.size(); ++i) {
      bool same = true;  // the planned point held for five cycles: the cubic stage on it
      for (std::size_t k = i - 4; k < i; ++k) same = same && v[k].world == v[i].world;
      if (!same) continue;
      ++held;
      for (std::size_t j = 0; j < 5; ++j) {
        ASSERT_EQ(v[i].coarse[j], v[i - 1].coarse[j]) << rest << ": cycle " << i << " joint " << j;
        ASSERT_EQ(v[i].joint[j], v[i - 1].joint[j]) << rest << ": cycle " << i << " joint " << j;
      }
    }
    EXPECT_GT(held, 1400U);  // the dwell's 700 cycles and the rest, less the settling
    EXPECT_NE(v.back().world[4], 0.0);
    // The motion ends where the joints last change: before the rest, not at its end.
    EXPECT_LT(r->motion_time_s, static_cast<double>(v.size() - rest) * cfg->servo_period_s);
  }
}

TEST(LinuxcncModel, MatchesLinuxcncLogsOfTheHarness) {
  // Logs LinuxCNC 2.9 wrote for these programs (6 decimals): every joint within 1 µm /
  // 0.001°, motion time within 2 cycles (the live tests in tests/linuxcnc repeat this
  // against a running LinuxCNC).
  for (const char* p : {"c_reversal", "g64p_segmented"}) {
    const auto log =
        test::read_log_joints(k_src / "tests/data/linuxcnc-harness" / (std::string(p) + ".csv"));
    const auto model =
        test::model_joints(k_src / "tests/linuxcnc/xyzbc-trt.ini",
                           k_src / "tests/linuxcnc/programs" / (std::string(p) + ".ngc"));
    ASSERT_FALSE(log.empty()) << p;
    test::expect_matches(test::compare_joints(log, model), p);
  }
}

// Issue 22: what LinuxCNC users' programs have. The first move in G64 (LinuxCNC's default)
// runs alone for a cycle at half acceleration; spindle, coolant, tool, dwell and offset
// commands stop motion, and the next move starts a new queue (the model warns: LinuxCNC's
// task times these rests differently from run to run, so each piece of motion between them
// is aligned at its start); a tool length changed while B is tilted moves the joints when
// the next move starts; the stock configuration's kinematics parameters come from HAL pins;
// G2/G3 arcs are the planner's circles (normal acceleration limit, tangential share); arc
// blends between lines and arcs and between two arcs in one plane; long blended chains of
// 28-1200 short segments (arc blends, tangent segments, parabolic blends turning C).
TEST(LinuxcncModel, MatchesLinuxcncLogsOfUsersPrograms) {
  struct Case {
    const char* program;
    const char* ini;
    bool stops;            // queue busters: compared piece by piece
    std::size_t skip = 0;  // cycles of each piece's start not compared (a tilted tool change)
    double linear_mm = test::k_log_rounding_mm;  // issue 22's 1 um where noted
  };
  for (const Case& c :
       {Case{"first_move_g64", "xyzbc-trt.ini", false},
        Case{"stock_offsets", "xyzbc-trt-stock.ini", false},
        Case{"queue_busters", "xyzbc-trt.ini", true},
        Case{"tool_length_tilted", "xyzbc-trt.ini", true, 4},
        Case{"work_offsets", "xyzbc-trt.ini", true}, Case{"spindle_in_g64", "xyzbc-trt.ini", true},
        Case{"arcs_g61", "xyzbc-trt.ini", false}, Case{"arcs_g64_rotary", "xyzbc-trt.ini", false},
        Case{"arc_blend_corners", "xyzbc-trt.ini", false},
        Case{"arc_blend_g64p", "xyzbc-trt.ini", false},
        Case{"arc_blend_chords", "xyzbc-trt.ini", false},
        Case{"tangent_collinear", "xyzbc-trt.ini", false}, Case{"arcs_g64", "xyzbc-trt.ini", false},
        Case{"arc_blend_arcs", "xyzbc-trt.ini", false},
        Case{"arc_blend_arc_arc", "xyzbc-trt.ini", false},
        Case{"arc_blend_arc_arc_refused", "xyzbc-trt.ini", false},
        Case{"chain_28", "xyzbc-trt.ini", false}, Case{"chain_300_g64p", "xyzbc-trt.ini", false},
        Case{"chain_1200", "xyzbc-trt.ini", false},
        Case{"chain_300_rotary", "xyzbc-trt.ini", false},
        Case{"chain_2400_rotary", "xyzbc-trt.ini", false},
        // 3600 segments: from line 2155 on the speed drifts from LinuxCNC's by 1e-7 mm/s
        // (floating point), 4.3e-5 mm at worst by the end: within issue 22's 1 um.
        Case{"chain_3600", "xyzbc-trt.ini", false, 0, 1e-3}}) {
    const std::string p = c.program;
    const auto log = test::read_log_joints(k_src / "tests/data/linuxcnc-harness" / (p + ".csv"));
    const auto model = test::model_joints(k_src / "tests/linuxcnc" / c.ini,
                                          k_src / "tests/linuxcnc/programs" / (p + ".ngc"));
    ASSERT_FALSE(log.empty()) << p;
    if (c.stops) {
      test::expect_pieces_match(test::compare_pieces(log, model, c.skip), p);
    } else {
      test::expect_matches(test::compare_joints(log, model), p, c.linear_mm);
    }
  }
}

// G64 between lines and arcs (tangent and not, G64 P, a G18 arc) with ARC_BLEND_ENABLE = 0:
// parabolic blends, the circle's acceleration vector at its start bending the blend angle.
TEST(LinuxcncModel, MatchesLinuxcncOnArcsBlendedParabolically) {
  const auto log =
      test::read_log_joints(k_src / "tests/data/linuxcnc-harness/arcs_g64_no_arc_blend.csv");
  const auto model = test::model_joints(k_src / "tests/linuxcnc/xyzbc-trt.ini",
                                        k_src / "tests/linuxcnc/programs/arcs_g64.ngc",
                                        [](nc::LinuxcncConfig& c) { c.arc_blend_enable = false; });
  ASSERT_FALSE(log.empty());
  test::expect_matches(test::compare_joints(log, model), "arcs_g64");
}

// [TASK]CYCLE_TIME = 10 ms (every CYCLE_TIME of the INI 0.010, as the log was made): the task
// reacts to a queue buster a task cycle later. Each piece of motion is LinuxCNC's, and the
// rests are LinuxCNC's within a task cycle (with the 1 ms reaction they were 10 cycles short
// at every stop).
TEST(LinuxcncModel, TaskCycleTimeLengthensTheRestsAtQueueBusters) {
  const auto log = test::read_log_joints(k_src / "tests/data/linuxcnc-harness/task_cycle_10ms.csv");
  const auto model = test::model_joints(
      k_src / "tests/linuxcnc/xyzbc-trt.ini", k_src / "tests/linuxcnc/programs/task_cycle_10ms.ngc",
      [](nc::LinuxcncConfig& c) { c.task_cycle_s = c.io_cycle_s = 0.010; });
  ASSERT_FALSE(log.empty());
  const auto c = test::compare_pieces(log, model, 0);
  test::expect_pieces_match(c, "task_cycle_10ms");
  EXPECT_LE(c.worst_rest_diff, 10);
}

// Issue 22, the differential test's fixed seeds: random valid programs
// (tests/linuxcnc/random_program.py SEED) that LinuxCNC 2.9 ran, their logs kept in
// tests/data/linuxcnc-random/; piece by piece between the task's stops. A seed whose
// program has what the model warns it does not reproduce need not agree.
TEST(LinuxcncModel, MatchesLinuxcncOnRandomPrograms) {
  std::size_t seeds = 0, warned_seeds = 0;
  for (const auto& e : fs::directory_iterator(k_src / "tests/data/linuxcnc-random")) {
    if (e.path().extension() != ".csv") continue;
    const std::string stem = e.path().stem().string();
    const fs::path prog = k_src / "tests/linuxcnc/programs/random" / (stem + ".ngc");
    auto cfg = nc::read_linuxcnc_ini(k_src / "tests/linuxcnc/xyzbc-trt.ini");
    ASSERT_TRUE(cfg);
    auto home = linuxcnc_home_world(*cfg, std::nullopt, true);
    ASSERT_TRUE(home);
    auto p = nc::read_linuxcnc_program_file(prog, *cfg, *home);
    ASSERT_TRUE(p) << p.error().to_string();
    auto r = simulate_linuxcnc(*p, *cfg, std::nullopt, {});
    ASSERT_TRUE(r);
    const auto cmp =
        test::compare_pieces(test::read_log_joints(e.path()),
                             test::model_joints(k_src / "tests/linuxcnc/xyzbc-trt.ini", prog), 1);
    bool warned = false;  // what the model says it does not reproduce
    for (const auto& w : r->warnings)
      warned = warned || w.message.find("not model") != std::string::npos;
    const bool same = cmp.pieces_log == cmp.pieces_model && cmp.worst.max_linear_mm <= 1e-6 &&
                      cmp.worst.max_rotary_deg <= 1e-3 && cmp.worst_cycle_diff <= 2;
    if (warned) {
      std::printf("%s: warned; %.3g mm, %.3g deg off\n", stem.c_str(), cmp.worst.max_linear_mm,
                  cmp.worst.max_rotary_deg);
    } else {
      test::expect_pieces_match(cmp, stem);
    }
    seeds += same ? 1 : 0;
    warned_seeds += warned ? 1 : 0;
  }
  // 22 seeds kept (1-12 without arcs, 102 104 108 with arcs, 302 308 317 with arc blends
  // and chains of short moves, 401 with arcs among them, 501 508 with arc-arc blend arcs,
  // 438 whose first arc of a queue LinuxCNC's task gave its successor 2 cycles late):
  // 18 agree to the log's rounding; 11 are warned (the second
  // move of a queue changes the first's acceleration, and LinuxCNC's task decides when it
  // arrives), 3 of them differ. The rest before a piece (a cycle more or less from run to
  // run) is not compared: the cubic stage's joints there depend on its length.
  EXPECT_GE(seeds, 18U);
  EXPECT_LE(warned_seeds, 11U);
}

}  // namespace
}  // namespace rotsync::sim
