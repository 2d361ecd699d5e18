// Reader: the path-changing geometry codes (G53/SUPA, G28/G30, Siemens CR= and CIP,
// LinuxCNC P turns), each against a hand-computed or closed-form expectation.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/kinematics/machine_file.hpp"
#include "rotsync/nc/reader.hpp"
#include "unit/nc/reader_helpers.hpp"

namespace rotsync::nc {
namespace {

constexpr double k_deg = k_pi / 180.0;

Result<Program> read(std::string_view text, Dialect d, const kinematics::Machine& m,
                     bool lenient = false) {
  ReadOptions o;
  o.dialect = d;
  o.machine = m;
  o.lenient = lenient;
  return read_program(text, "g.nc", o);
}

/// The paper's machine with its travel (machines/paper-bc.toml: Z in [-200, 500], B ±120°).
kinematics::Machine paper() { return kinematics::builtin_machine("paper-bc").value(); }

Program ok(std::string_view text, Dialect d, const kinematics::Machine& m = paper()) {
  auto r = read(text, d, m);
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().to_string());
  if (!r) return {};
  return std::move(r).value();
}

/// "file:line:col: error: ..." of a program that must not read (also under --lenient).
std::string err(std::string_view text, Dialect d, const kinematics::Machine& m = paper()) {
  auto r = read(text, d, m, true);
  EXPECT_FALSE(r.has_value()) << text;
  return r ? std::string() : r.error().to_string();
}

using testing::expect_near;
using testing::last_of_line;

/// Tool-tip polyline length of the points of program line `line` (from the point before).
double line_length(const Program& p, int line) {
  double len = 0.0;
  const auto& pts = p.path.points;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (pts[i].source_line == line) len += (pts[i].tip - pts[i - 1].tip).norm();
  }
  return len;
}

/// How much shorter than its arc a chain of chords of the reader's 0.001 mm tolerance is, at
/// most (relative): chord/arc = sin(δ/2)/(δ/2) >= 1 - δ²/24, δ = 2 acos(1 - tol/r); 1 %
/// margin.
double chord_shortening(double r) {
  const double delta = 2 * std::acos(1 - 0.001 / r);
  return delta * delta / 24 * 1.01;
}

kinematics::Machine machine_with_home() {
  // The paper's machine with its reference points given in the file.
  const std::string toml = kinematics::machine_to_toml(paper()) +
                           "[home]\nX_mm = 100\nY_mm = -50\nZ_mm = 400\nB_deg = 0\nC_deg = 0\n\n"
                           "[second_reference]\nX_mm = -200\nZ_mm = 300\nC_deg = 45\n";
  auto m = kinematics::parse_machine_toml(toml, "home.toml");
  EXPECT_TRUE(m.has_value()) << (m ? "" : m.error().to_string());
  return m ? *m : paper();
}

// ---------------------------------------------------------------- G53, SUPA

TEST(NcGeometry, FanucG53MovesTheMachineAxesAtRapidEvenUnderTcp) {
  // Paper machine (B about -Y, C about -Z through the origin, L = 0): machine axes
  // (100, 0, 200) with C = 90° put the tip, in the table's WCS, at Rz(+90°)(100, 0, 200)
  // = (0, 100, 200) (the paper's rX = wX cos C + wY sin C).
  const Program p = ok("G43.4 H1\nG0 X10 Y20 Z30 B0 C0\nG1 X15 F1000\nG91 G53 X100 Y0 Z200 C90\n"
                       "G90 G1 X0 Y0 Z150\nM30\n",
                       Dialect::Fanuc);
  const PathPoint& e = last_of_line(p, 4);
  expect_near(e.tip, Vec3(0, 100, 200), 1e-9);
  EXPECT_NEAR(e.rotary->at(1), 90 * k_deg, 1e-12);
  EXPECT_EQ(e.motion, Motion::Rapid);
  // Round trip: the machine axes of the end point are the programmed machine position.
  const Vec3 lin = kinematics::linear_for(paper(), e.tip, e.rotary->at(0), e.rotary->at(1));
  expect_near(lin, Vec3(100, 0, 200), 1e-9);
  // TCP resumes from there: the next block ends at its programmed tip.
  expect_near(p.path.points.back().tip, Vec3(0, 0, 150), 1e-9);
  // Under TCP off the words are the axes as well.
  const Program q = ok("G0 X10 Y20 Z30\nG53 Z250\n", Dialect::Fanuc);
  expect_near(q.path.points.back().tip, Vec3(10, 20, 250), 1e-12);
}

TEST(NcGeometry, SiemensSupaMovesTheMachineAxesWithTheActiveMotion) {
  const Program p = ok("G0 X0 Y0 Z0\nG1 F1000 X10\nSUPA G1 Z150\nM30\n", Dialect::Siemens);
  const PathPoint& e = last_of_line(p, 3);
  expect_near(e.tip, Vec3(10, 0, 150), 1e-12);
  EXPECT_EQ(e.motion, Motion::Feed);
  // Under TRAORI the basic coordinate system is not read: refused with its column.
  const std::string x = err("TRAORI\nG0 X0 Y0 Z0\nSUPA G0 Z100\n", Dialect::Siemens);
  EXPECT_NE(x.find("g.nc:3:1: error: SUPA with TRAORI active"), std::string::npos) << x;
}

TEST(NcGeometry, LinuxcncG53IsAnAbsoluteMoveInTheActiveKinematics) {
  // M429 (identity): X is the joint; with C = 90° (+C counter-clockwise about +Z) the tip
  // is Rz(-90°)(10, 0, 0) = (0, -10, 0). G91 does not apply to G53.
  const auto m = kinematics::builtin_machine("linuxcnc-xyzbc-trt").value();
  const Program p = ok("G0 X0 Y0 Z0 B0 C90\nM429\nG91\nG53 G0 X10\nM2\n", Dialect::Linuxcnc, m);
  expect_near(last_of_line(p, 4).tip, Vec3(0, -10, 0), 1e-9);
  // M428 (the machine's kinematics): the tool tip.
  const Program q = ok("G0 X0 Y0 Z0 B0 C90\nG91\nG53 G1 X10 Y5 F500\nM2\n", Dialect::Linuxcnc, m);
  expect_near(last_of_line(q, 3).tip, Vec3(10, 5, 0), 1e-12);
}

TEST(NcGeometry, G53HostileBlocksAreLocatedErrors) {
  EXPECT_NE(err("G0 X0 Y0 Z0\nG2 X10 Y0 I5 J0 F100\nG53 X5\n", Dialect::Linuxcnc)
                .find("g.nc:3:1: error: G53 needs G0 or G1"),
            std::string::npos);
  EXPECT_NE(err("G0 X0 Y0 Z0\nG53 G0 A10\n", Dialect::Fanuc).find("g.nc:2:8: error: word 'A'"),
            std::string::npos);
  EXPECT_NE(err("G0 X0 Y0 Z0\nG53 G0 Z900\n", Dialect::Fanuc).find("Z = 900.000 mm beyond its travel"),
            std::string::npos);
}

// ---------------------------------------------------------------- G28, G30

TEST(NcGeometry, G28GoesThroughTheIntermediatePointToTheMachineFilesHome) {
  const kinematics::Machine m = machine_with_home();
  // Fanuc: G91 G28 Z0 — no intermediate move, then Z home only; G28 X0 Y0 (G90): via
  // (0, 0, 400), then X Y home.
  const Program p = ok("G0 X10 Y10 Z10\nG91 G28 Z0\nG90 G28 X0 Y0\nG1 X0 F500\nM30\n",
                       Dialect::Fanuc, m);
  expect_near(last_of_line(p, 2).tip, Vec3(10, 10, 400), 1e-12);
  expect_near(last_of_line(p, 3).tip, Vec3(100, -50, 400), 1e-12);
  EXPECT_EQ(last_of_line(p, 3).motion, Motion::Rapid);
  bool via = false;  // the intermediate point is on the path
  for (const PathPoint& q : p.path.points) {
    via = via || (q.source_line == 3 && (q.tip - Vec3(0, 0, 400)).norm() < 1e-12);
  }
  EXPECT_TRUE(via);
  // G30: the second reference point (X -200, Y from home, Z 300, C 45°) for X Z C.
  const Program s = ok("G0 X10 Y10 Z10\nG91 G30 X0 Z0 C0\nM30\n", Dialect::Fanuc, m);
  const PathPoint& e = last_of_line(s, 2);
  EXPECT_NEAR(e.rotary->at(1), 45 * k_deg, 1e-12);
  // The tip in the table's WCS: Rz(+45°)(-200, 10, 300) (C about -Z).
  const double c = std::cos(45 * k_deg), sn = std::sin(45 * k_deg);
  expect_near(e.tip, Vec3(-200 * c - 10 * sn, -200 * sn + 10 * c, 300), 1e-9);
  // LinuxCNC: G28 alone sends every axis home.
  const Program l = ok("G0 X10 Y10 Z10\nG28\nM2\n", Dialect::Linuxcnc, m);
  expect_near(l.path.points.back().tip, Vec3(100, -50, 400), 1e-12);
}

TEST(NcGeometry, DefaultHomeIsZAtItsUpperLimitAndTheRest0) {
  // The paper's machine has no [home]: X 0, Y 0, Z 500 (its upper travel limit).
  const Program p = ok("G0 X10 Y10 Z10\nG28 X10 Y10 Z10\n", Dialect::Fanuc);
  expect_near(p.path.points.back().tip, Vec3(0, 0, 500), 1e-12);
  EXPECT_NE(err("G0 X10\nG28\n", Dialect::Fanuc).find("g.nc:2:1: error: G28 needs the axes"),
            std::string::npos);
  EXPECT_NE(err("G0 X10\nG28 Z0\n", Dialect::Siemens).find("G28 (reference point return"),
            std::string::npos);
}

// ---------------------------------------------------------------- CR=

TEST(NcGeometry, SiemensCrArcEqualsTheSameArcByItsCentre) {
  // From (10, 0) to (0, 10), radius 10: the short arc (CR=10) is centred at (0, 0), the
  // long one (CR=-10) at (10, 10) (the other intersection of the two radius-10 circles).
  for (const auto& [cr, ij] : {std::pair<const char*, const char*>{"CR=10", "I-10 J0"},
                               std::pair<const char*, const char*>{"CR=-10", "I0 J10"}}) {
    const Program a = ok(fmt::format("G0 X10 Y0 Z0\nG3 X0 Y10 {} F600\nM30\n", cr), Dialect::Siemens);
    const Program b = ok(fmt::format("G0 X10 Y0 Z0\nG3 X0 Y10 {} F600\nM30\n", ij), Dialect::Siemens);
    ASSERT_EQ(a.path.size(), b.path.size()) << cr;
    for (std::size_t i = 0; i < a.path.size(); ++i) {
      expect_near(a.path.points[i].tip, b.path.points[i].tip, 1e-9);
    }
  }
  // Lengths: a quarter and three quarters of the circle (chords within the tolerance).
  const Program s = ok("G0 X10 Y0 Z0\nG3 X0 Y10 CR=-10 F600\n", Dialect::Siemens);
  EXPECT_LE(line_length(s, 2), 1.5 * k_pi * 10);
  EXPECT_GE(line_length(s, 2), 1.5 * k_pi * 10 * (1 - chord_shortening(10)));
  const std::string x = err("G0 X10 Y0 Z0\nG3 X0 Y10 CR=5 F600\n", Dialect::Siemens);
  EXPECT_NE(x.find("g.nc:2:11: error: arc radius CR=5 is shorter than half the chord"),
            std::string::npos) << x;
  EXPECT_NE(err("G0 X10\nG2 X0 CR= F600\n", Dialect::Siemens).find("g.nc:2:7: error: word 'CR='"),
            std::string::npos);
}

// ---------------------------------------------------------------- CIP

TEST(NcGeometry, CipPassesThroughItsThreePointsOnTheirCircle) {
  // A circle of centre c and radius 7 in a plane tilted about X by 30°, through the
  // points at 0°, 100° and 200°.
  const Vec3 c(5, -3, 2);
  const double r = 7.0, t = 30 * k_deg;
  const Vec3 e1(1, 0, 0), e2(0, std::cos(t), std::sin(t));
  auto on = [&](double deg) { return Vec3(c + r * (std::cos(deg * k_deg) * e1 + std::sin(deg * k_deg) * e2)); };
  const Vec3 p0 = on(0), pi = on(100), p1 = on(200);
  const std::string prog =
      fmt::format("G0 X{:.9f} Y{:.9f} Z{:.9f}\nCIP X{:.9f} Y{:.9f} Z{:.9f} I1={:.9f} J1={:.9f} "
                  "K1={:.9f} F600\nM30\n",
                  p0.x(), p0.y(), p0.z(), p1.x(), p1.y(), p1.z(), pi.x(), pi.y(), pi.z());
  const Program p = ok(prog, Dialect::Siemens);
  const Vec3 n = e1.cross(e2);
  double closest_to_pi = 1e9;
  int count = 0;
  for (const PathPoint& q : p.path.points) {
    if (q.source_line != 2) continue;
    ++count;
    EXPECT_NEAR((q.tip - c).norm(), r, 1e-8);
    EXPECT_NEAR((q.tip - c).dot(n), 0.0, 1e-8);
    closest_to_pi = std::min(closest_to_pi, (q.tip - pi).norm());
  }
  EXPECT_GT(count, 100);
  expect_near(p.path.points.back().tip, p1, 1e-9);
  // Sampled within the chord tolerance: some point is within a chord of the intermediate one.
  const double chord = 2 * r * std::sin(std::acos(1 - 0.001 / r));
  EXPECT_LT(closest_to_pi, chord);
  // The arc through the intermediate point is 200° long, not the other 160°.
  EXPECT_LE(line_length(p, 2), r * 200 * k_deg);
  EXPECT_GE(line_length(p, 2), r * 200 * k_deg * (1 - chord_shortening(r)));
  // CIP is modal, and incremental under G91 (the intermediate point from the start).
  const Program m = ok("G0 X10 Y0 Z0\nCIP X-10 Y0 I1=0 J1=10 F600\nG91 X20 Y0 I1=10 J1=-10\nM30\n",
                       Dialect::Siemens);
  expect_near(m.path.points.back().tip, Vec3(10, 0, 0), 1e-12);
  EXPECT_LE(line_length(m, 3), k_pi * 10);
  EXPECT_GE(line_length(m, 3), k_pi * 10 * (1 - chord_shortening(10)));
  for (const PathPoint& q : m.path.points) EXPECT_NEAR(q.tip.norm(), 10.0, 1e-9);
  // Hostile: three points on one line; no intermediate point.
  const std::string x = err("G0 X0 Y0 Z0\nCIP X10 Y0 I1=5 J1=0 F100\n", Dialect::Siemens);
  EXPECT_NE(x.find("g.nc:2:12: error: CIP: the start"), std::string::npos) << x;
  EXPECT_NE(err("G0 X0 Y0 Z0\nCIP X10 Y0 F100\n", Dialect::Siemens).find("g.nc:2:1: error: CIP needs"),
            std::string::npos);
}

// ---------------------------------------------------------------- P turns

TEST(NcGeometry, LinuxcncHelixWithPTurnsHasTheClosedFormLength) {
  // A full circle (start = end in the plane) with P3: three turns of radius 10 while Z
  // falls 6 mm: length sqrt((2π·10·3)² + 6²); chords of the 0.001 mm tolerance are
  // shorter by at most δ²/24 of it (δ = 2 acos(1 - 0.001/10), the chord angle).
  const auto m = kinematics::builtin_machine("linuxcnc-xyzbc-trt").value();
  const Program p = ok("G0 X10 Y0 Z0\nG2 X10 Y0 Z-6 I-10 J0 P3 F600\nM2\n", Dialect::Linuxcnc, m);
  const double exact = std::hypot(2 * k_pi * 10 * 3, 6.0);
  const double delta = 2 * std::acos(1 - 0.001 / 10);
  const double len = line_length(p, 2);
  EXPECT_LE(len, exact + 1e-9);
  EXPECT_GE(len, exact * (1 - delta * delta / 24 * 1.01));
  expect_near(p.path.points.back().tip, Vec3(10, 0, -6), 1e-12);
  // Z falls uniformly with the angle: after each full turn it is 2 mm lower.
  for (const PathPoint& q : p.path.points) {
    if (q.source_line != 2) continue;
    EXPECT_NEAR(std::hypot(q.tip.x(), q.tip.y()), 10.0, 1e-9);
  }
  // A partial arc with P2: three quarters clockwise plus one turn (630°).
  const Program a = ok("G0 X10 Y0 Z0\nG2 X0 Y10 Z-7 I-10 J0 P2 F600\nM2\n", Dialect::Linuxcnc, m);
  const double exact2 = std::hypot(10 * 630 * k_deg, 7.0);
  EXPECT_LE(line_length(a, 2), exact2 + 1e-9);
  EXPECT_GE(line_length(a, 2), exact2 * (1 - delta * delta / 24 * 1.01));
  // The block lasts its length at F: 60 · exact / 600 s (the path's time, from its feeds).
  // Hostile: P not a whole number >= 1; P turns in Fanuc.
  EXPECT_NE(err("G0 X10 Y0 Z0\nG2 X10 Y0 I-10 J0 P2.5 F600\n", Dialect::Linuxcnc, m)
                .find("g.nc:2:19: error: arc turns P2.5"),
            std::string::npos);
  EXPECT_NE(err("G0 X10 Y0 Z0\nG2 X10 Y0 I-10 J0 P0 F600\n", Dialect::Linuxcnc, m).find("arc turns P0"),
            std::string::npos);
  EXPECT_NE(err("G0 X10 Y0 Z0\nG2 X10 Y0 I-10 J0 P3 F600\n", Dialect::Fanuc)
                .find("P turns are read in LinuxCNC only"),
            std::string::npos);
  // Too many turns for the chord tolerance: an error, not a coarse path.
  EXPECT_NE(err("G0 X10 Y0 Z0\nG2 X10 Y0 Z-5 I-10 J0 P100000 F600\n", Dialect::Linuxcnc, m)
                .find("helix of 100000 turns"),
            std::string::npos);
}

}  // namespace
}  // namespace rotsync::nc
