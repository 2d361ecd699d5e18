// LinuxCNC's trajectory planner against closed forms: the canonical layer's limits of a move
// (the slowest axis's time at its own limit), a trapezoid's duration and peak, the halved
// acceleration of parabolic blends, exact stops.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "rotsync/interp/linuxcnc_planner.hpp"

namespace rotsync::interp {
namespace {

nc::LinuxcncConfig harness() {
  auto c = nc::read_linuxcnc_ini(std::filesystem::path(ROTSYNC_SOURCE_DIR) / "tests" / "linuxcnc" /
                                 "xyzbc-trt.ini");
  EXPECT_TRUE(c);
  return *c;
}

/// The planner of program `text` on the harness's configuration (it keeps no reference to
/// either).
LinuxcncPlanner planner_of(const std::string& text) {
  const nc::LinuxcncConfig cfg = harness();
  auto p = nc::read_linuxcnc_program(text, "t.ngc", cfg, {});
  EXPECT_TRUE(p) << (p ? "" : p.error().to_string());
  auto planner = LinuxcncPlanner::create(*p, cfg);
  EXPECT_TRUE(planner);
  return std::move(*planner);
}

std::vector<LinuxcncCycle> run(const std::string& text) {
  LinuxcncPlanner planner = planner_of(text);
  std::vector<LinuxcncCycle> out;
  LinuxcncCycle c;
  while (planner.step(c)) out.push_back(c);
  return out;
}

TEST(LinuxcncPlanner, ExactStopMoveIsATrapezoidAtTheFeed) {
  // X 0 -> 50 at F1200 (20 mm/s), a = 1000 mm/s²: t = L/v + v/a = 2.52 s.
  const auto cyc = run("G61\nG1 X50 F1200\nM2\n");
  const double dt = 0.001;
  const double t = static_cast<double>(cyc.size()) * dt;
  EXPECT_NEAR(t, 50.0 / 20.0 + 20.0 / 1000.0, 2.5 * dt);
  double peak = 0.0;
  for (std::size_t i = 1; i < cyc.size(); ++i) {
    peak = std::max(peak, cyc[i].vel);
    EXPECT_LE(std::abs(cyc[i].vel - cyc[i - 1].vel), 1000.0 * dt + 1e-9) << i;
    EXPECT_GE(cyc[i].world[0], cyc[i - 1].world[0]);
  }
  EXPECT_DOUBLE_EQ(peak, 20.0);
  EXPECT_DOUBLE_EQ(cyc.back().world[0], 50.0);
  EXPECT_EQ(cyc.front().line, 2);
}

TEST(LinuxcncPlanner, RapidLimitsComeFromTheSlowestAxisIncludingRotary) {
  // X 200, Y 100, C 200 deg: speed = |XYZ| / max(200/200, 100/150, 200/360) = 223.6 mm/s,
  // capped by MAX_LINEAR_VELOCITY 200; acceleration |XYZ| / max(200/1000, 100/800,
  // 200/3600) = 1118 mm/s².
  const auto cyc = run("G61\nG0 X200 Y100 C200\nM2\n");
  const double acc = std::sqrt(50000.0) / (200.0 / 1000.0);
  EXPECT_NEAR(cyc[0].vel, acc * 0.001, 1e-9);
  double peak = 0.0;
  for (const auto& c : cyc) peak = std::max(peak, c.vel);
  EXPECT_DOUBLE_EQ(peak, 200.0);
  // C moves in proportion to the XYZ progress.
  for (const auto& c : cyc) EXPECT_NEAR(c.world[5], c.world[0], 1e-9);
  // With C slow enough to limit: C 90 deg -> tmax = 90/360 = 0.25 s, v = 22.36/0.25 (the
  // acceleration, 22.36 / (90/3600), lets it reach that speed within the move).
  const auto slow = run("G61\nG0 X20 Y10 C90\nM2\n");
  peak = 0.0;
  for (const auto& c : slow) peak = std::max(peak, c.vel);
  EXPECT_NEAR(peak, std::sqrt(500.0) / 0.25, 1e-9);
}

TEST(LinuxcncPlanner, RotaryOnlyFeedIsInDegreesPerMinute) {
  const auto cyc = run("G61\nG1 C90 F3600\nM2\n");
  double peak = 0.0;
  for (const auto& c : cyc) {
    peak = std::max(peak, c.vel);
    EXPECT_DOUBLE_EQ(c.world[0], 0.0);
  }
  EXPECT_DOUBLE_EQ(peak, 60.0);  // deg/s
  EXPECT_NEAR(static_cast<double>(cyc.size()) * 0.001, 90.0 / 60.0 + 60.0 / 3600.0, 0.0025);
}

TEST(LinuxcncPlanner, ParabolicBlendHalvesTheAccelerationAndDoesNotStop) {
  // Two collinear moves with C: G64 blends them; the first accelerates at half its limit
  // (1000/2), and while they overlap the sum of the two speeds stays at the feed (one
  // decelerates as the other accelerates, both at 500 mm/s²).
  const auto cyc = run("G64\nG1 X10 C10 F600\nG1 X20 C0\nM2\n");
  double max_dv = 0.0, min_v = 1e9;
  bool second = false;
  for (std::size_t i = 1; i < cyc.size(); ++i) {
    if (cyc[i].line == 2) max_dv = std::max(max_dv, std::abs(cyc[i].vel - cyc[i - 1].vel));
    second |= cyc[i].line == 3;
    if (cyc[i].world[0] > 1.0 && cyc[i].world[0] < 19.0) min_v = std::min(min_v, cyc[i].vel);
  }
  EXPECT_NEAR(max_dv, 0.5 * 1000.0 * 0.001, 1e-9);
  EXPECT_NEAR(min_v, 10.0, 0.5 * 1000.0 * 0.001 + 1e-9);
  EXPECT_TRUE(second);
  // Exact stop instead: the speed falls to 0 at X10 at full acceleration (1000 mm/s²).
  const auto stop = run("G61\nG1 X10 C10 F600\nG1 X20 C0\nM2\n");
  min_v = 1e9;
  max_dv = 0.0;
  for (std::size_t i = 1; i < stop.size(); ++i) {
    if (stop[i].world[0] > 1.0 && stop[i].world[0] < 19.0) min_v = std::min(min_v, stop[i].vel);
    max_dv = std::max(max_dv, std::abs(stop[i].vel - stop[i - 1].vel));
  }
  EXPECT_LT(min_v, 1000.0 * 0.001);
  EXPECT_NEAR(max_dv, 1000.0 * 0.001, 1e-9);
}

// The circle through three points (its centre and radius): for the blend arc's fit below.
std::array<double, 3> circumcircle(const LinuxcncCycle& a, const LinuxcncCycle& b,
                                   const LinuxcncCycle& c) {
  const double ax = a.world[0], ay = a.world[1], bx = b.world[0], by = b.world[1];
  const double cx = c.world[0], cy = c.world[1];
  const double d = 2.0 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
  const double a2 = ax * ax + ay * ay, b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  const double ux = (a2 * (by - cy) + b2 * (cy - ay) + c2 * (ay - by)) / d;
  const double uy = (a2 * (cx - bx) + b2 * (ax - cx) + c2 * (bx - ax)) / d;
  return {ux, uy, std::hypot(ax - ux, ay - uy)};
}

TEST(LinuxcncPlanner, ArcArcBlendIsACircleTangentToBothArcsWithinG64P) {
  // A 90 degree corner at (10, 0) between two XY arcs under G64 P0.05 (ARC_BLEND_ENABLE = 1):
  // G2 about (5, 0), radius 5, ends along -Y; G3 about (10, 5), radius 5, starts along +X.
  // LinuxCNC replaces the corner by a blend arc: the cycles off both programmed circles lie on
  // one circle of radius R, tangent to both (its centre r_i + R or |r_i - R| from theirs),
  // within P of the programmed path, run at the normal acceleration's speed sqrt(a_n R),
  // a_n = sqrt(3)/2 of the XY plane's 800 mm/s² (Y's). The arcs in different planes
  // (G18 after G17) get no blend arc: LinuxCNC blends them parabolically.
  const double tol = 0.05, r1 = 5.0, r2 = 5.0;
  const auto cyc = run("G64 P0.05\nG2 X10 Y0 I5 J0 F6000\nG3 X10 Y10 I0 J5\nM2\n");
  ASSERT_FALSE(cyc.empty());
  const auto off = [](const LinuxcncCycle& c, double x0, double y0, double r) {
    return std::abs(std::hypot(c.world[0] - x0, c.world[1] - y0) - r);
  };
  std::vector<LinuxcncCycle> blend;
  double worst = 0.0;
  for (const LinuxcncCycle& c : cyc) {
    const double o = std::min(off(c, 5.0, 0.0, r1), off(c, 10.0, 5.0, r2));
    worst = std::max(worst, o);
    if (o > 1e-7 && c.vel > 0.0) blend.push_back(c);
  }
  EXPECT_LE(worst, tol + 1e-9);
  ASSERT_GE(blend.size(), 5U);
  const std::array<double, 3> fit =
      circumcircle(blend.front(), blend[blend.size() / 2], blend.back());
  const double ux = fit[0], uy = fit[1], r = fit[2];
  for (const LinuxcncCycle& c : blend)
    EXPECT_NEAR(std::hypot(c.world[0] - ux, c.world[1] - uy), r, 1e-9);
  const auto tangent = [&](double x0, double y0, double ri) {
    const double d = std::hypot(ux - x0, uy - y0);
    return std::min(std::abs(d - (ri + r)), std::abs(d - std::abs(ri - r)));
  };
  EXPECT_LT(tangent(5.0, 0.0, r1), 1e-9);
  EXPECT_LT(tangent(10.0, 5.0, r2), 1e-9);
  EXPECT_NEAR(blend[blend.size() / 2].vel, std::sqrt(800.0 * std::sqrt(3.0) / 2.0 * r), 1e-6);

  const auto other = run("G64 P0.05\nG2 X10 Y0 I5 J0 F6000\nG18 G3 X20 Z-10 I10 K0\nM2\n");
  std::size_t both_planes = 0;  // a parabolic blend: both moves at once, off either plane
  for (const LinuxcncCycle& c : other) {
    if (std::abs(c.world[1]) > 1e-9 && std::abs(c.world[2]) > 1e-9) ++both_planes;
  }
  EXPECT_GT(both_planes, 0U);
}

TEST(LinuxcncPlanner, WarnsWhereTheFirstArcOfAQueueChangesItsAccelerationWhenItsSuccessorArrives) {
  // Random seed 438: after a stop (G4) an arc is the first move of a queue; it runs at half
  // its acceleration tangentially until the next move arrives and is then finalized (its
  // share of the normal acceleration). LinuxCNC's task sent the next move 2 cycles late in
  // that run (tests/data/linuxcnc-random/seed_438.csv, 0.023 mm off): warned, naming the arc.
  // The arc turns C (as seed 438's does), so no corner check reduces its acceleration.
  const nc::LinuxcncConfig cfg = harness();
  auto p = nc::read_linuxcnc_program(
      "G61\nG1 X1 F900\nG4 P0.05\nG2 X11 Y0 I5 J0 C10 F2800\nG1 X20\nM2\n", "t.ngc", cfg, {});
  ASSERT_TRUE(p);
  auto planner = LinuxcncPlanner::create(*p, cfg);
  ASSERT_TRUE(planner);
  bool arc_named = false;
  for (const auto& w : planner->warnings()) {
    arc_named = arc_named || w.message.find("line 4, the first move queued after a stop") == 0;
  }
  EXPECT_TRUE(arc_named);
}

TEST(LinuxcncPlanner, ArcBlendKeepsTheCornerWithinG64PWithoutStopping) {
  // ARC_BLEND_ENABLE = 1 (the harness INI): a blend arc replaces the corner at (30, 0); G64 P
  // is the largest distance from the programmed path LinuxCNC allows.
  const double tol = 0.05;
  const auto cyc = run("G64 P0.05\nG1 X30 F3000\nG1 X30 Y20\nM2\n");
  ASSERT_FALSE(cyc.empty());
  double worst = 0.0, nearest = 1e9, v_at_corner = 0.0;
  for (const LinuxcncCycle& c : cyc) {
    const double x = c.world[0], y = c.world[1];
    worst = std::max(worst, std::min(std::abs(y), std::abs(x - 30.0)));  // to the polyline
    const double d = std::hypot(x - 30.0, y);
    if (d < nearest) {
      nearest = d;
      v_at_corner = c.vel;
    }
  }
  EXPECT_LE(worst, tol + 1e-9);
  EXPECT_GT(worst, 0.1 * tol);  // the path does leave the corner
  // No stop: the arc's speed is its normal acceleration's limit sqrt(a_n R), a_n = sqrt(3)/2
  // of the XY plane's 800 mm/s² (Y's), R = the radius of a 90 degree arc whose middle lies P
  // from the corner: R (sqrt(2) - 1) = P.
  const double r = tol / (std::sqrt(2.0) - 1.0);
  EXPECT_NEAR(v_at_corner, std::sqrt(800.0 * std::sqrt(3.0) / 2.0 * r), 0.02);
  const LinuxcncCycle& end = cyc.back();
  EXPECT_NEAR(end.world[0], 30.0, 1e-9);
  EXPECT_NEAR(end.world[1], 20.0, 1e-9);
}

/// Runs `text` through a planner that takes every run of plain cruise `cruise` offers
/// (in pieces of at most `piece` cycles) and `step` otherwise; \return its cycles and how
/// many came from `cruise`.
std::pair<std::vector<LinuxcncCycle>, std::size_t> run_cruising(const std::string& text,
                                                                std::size_t piece) {
  LinuxcncPlanner planner = planner_of(text);
  std::vector<LinuxcncCycle> out;
  std::size_t cruised = 0;
  LinuxcncCycle c;
  std::vector<std::array<double, 6>> world(piece);
  std::vector<double> vel(piece);
  for (;;) {
    int line = -1;
    const std::size_t k = planner.cruise(piece, world.data(), vel.data(), line);
    if (k == 0) {
      if (!planner.step(c)) break;
      out.push_back(c);
      continue;
    }
    EXPECT_LE(k, piece);
    for (std::size_t i = 0; i < k; ++i) {
      // The tool offset of the segment cruising: that of the cycle before.
      out.push_back({world[i], vel[i], line, out.empty() ? 0.0 : out.back().tool_offset_mm});
    }
    cruised += k;
  }
  return {out, cruised};
}

TEST(LinuxcncPlanner, CruiseGivesTheCyclesOfStepBitForBit) {
  // step alone is the reference: lines, arcs, blends (G64, G64 P), rotary moves, a tool
  // length offset, dwells and stops, in pieces of 1, 7 and 256 cycles.
  const std::string text =
      "G21 G90 G17 G64\nG0 X0 Y0 Z0 B0 C0\nG1 X40 F3000\nG1 X80 Y10 F2400\nG1 C90 X100 F1800\n"
      "G64 P0.01\nG1 X120 Y12\nG1 X140 Y20\nG2 X160 Y20 I10 J0 F1500\nG3 X170 Y30 R10\n"
      "G61\nG1 Z-10 B20 F900\nG64\nG1 X100 Y-20 C-45 F2000\nG4 P0.1\nG0 X0 Y0 Z0 B0 C0\n"
      "T1 M6\nG43 H1\nG1 X30 F1200\nG49\nG1 X0 Y0\nM2\n";
  const auto reference = run(text);
  ASSERT_GT(reference.size(), 1000u);
  for (std::size_t piece : {1, 7, 256}) {
    const auto [cycles, cruised] = run_cruising(text, piece);
    ASSERT_EQ(cycles.size(), reference.size()) << piece;
    for (std::size_t i = 0; i < cycles.size(); ++i) {
      for (std::size_t k = 0; k < 6; ++k) {
        ASSERT_EQ(cycles[i].world[k], reference[i].world[k]) << "cycle " << i << " piece " << piece;
      }
      ASSERT_EQ(cycles[i].vel, reference[i].vel) << "cycle " << i;
      ASSERT_EQ(cycles[i].line, reference[i].line) << "cycle " << i;
      ASSERT_EQ(cycles[i].tool_offset_mm, reference[i].tool_offset_mm) << "cycle " << i;
    }
    // Most of the motion is cruise (the long moves at their feed).
    EXPECT_GT(static_cast<double>(cruised), 0.5 * static_cast<double>(reference.size())) << piece;
  }
}

}  // namespace
}  // namespace rotsync::interp
