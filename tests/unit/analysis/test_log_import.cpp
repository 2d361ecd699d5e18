// Logged axis data: column mapping, located parse errors, the real LinuxCNC log, round trip
// of a simulated run through a log with other units, signs and column order.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <utility>

#include "rotsync/analysis/log_import.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/run/analyze.hpp"

namespace rotsync::analysis {
namespace {

kinematics::Machine linuxcnc_machine() {
  // xyzbc-trt-kins, rotation points 0: J = Ry(B) Rz(C) P, i.e. B about +Y carrying C about +Z.
  kinematics::Machine m;
  m.name = "linuxcnc-xyzbc-trt-offsets";
  m.rotary[0] = kinematics::RotaryAxis{
      .name = 'B', .mount = kinematics::Mount::Table, .direction = Vec3::UnitY()};
  m.rotary[1] = kinematics::RotaryAxis{
      .name = 'C', .mount = kinematics::Mount::Table, .direction = Vec3::UnitZ()};
  return m;
}

std::string linuxcnc_log_path() {
  return std::string(ROTSYNC_SOURCE_DIR) + "/tests/data/linuxcnc/c_reversal.csv";
}

TEST(LogImport, ColumnSpecSetsUnitsSignScaleAndOffset) {
  const auto m = kinematics::paper_machine();
  auto map =
      apply_column_spec(linuxcnc_preset(m), "t=time:ms,X=-xe:um:scale=2:offset=1,C=#7:rad", m);
  ASSERT_TRUE(map) << map.error().to_string();
  auto log =
      parse_log("time xe Y Z B q7 c\n10 500 1 2 90 0 0.5\n20 250 1 2 90 0 0.25\n", "mem", *map);
  // q7 is field 6; #7 is field c.
  ASSERT_TRUE(log) << log.error().to_string();
  ASSERT_EQ(log->size(), 2u);
  EXPECT_DOUBLE_EQ((*log)[0].t_s, 0.010);
  EXPECT_DOUBLE_EQ((*log)[0].axes[0], -2.0 * 0.5 + 1e-3);  // offset 1 um
  EXPECT_DOUBLE_EQ((*log)[0].axes[3], k_pi / 2);
  EXPECT_DOUBLE_EQ((*log)[1].axes[4], 0.25);
  EXPECT_EQ((*log)[1].file_line, 3);
}

TEST(LogImport, FixedPeriodWithoutHeader) {
  const auto m = kinematics::paper_machine();
  auto map = apply_column_spec(linuxcnc_preset(m), "X=#1,Y=#2,Z=#3,B=#4,C=#5", m);
  ASSERT_TRUE(map);
  map->time.reset();
  map->line.reset();
  map->period_s = 0.002;
  auto log = parse_log("# comment\n1 2 3 4 5\n\n1 2 3 4 6\n", "mem", *map);
  ASSERT_TRUE(log) << log.error().to_string();
  EXPECT_DOUBLE_EQ((*log)[1].t_s, 0.002);
  EXPECT_DOUBLE_EQ((*log)[1].axes[4], deg_to_rad(6));
}

TEST(LogImport, ErrorsNameFileLineAndColumn) {
  const auto m = kinematics::paper_machine();
  const LogMapping map = linuxcnc_preset(m);
  struct Case {
    const char* text;
    int line, column;
    const char* what;
  } cases[] = {
      {"t,X,Y,Z,B\n0,1,2,3,4\n", 1, 1, "missing column 'C'"},
      {"t,X,Y,Z,B,C\n0,1,2,3,4,5\n0.1,1,2,3,4\n", 3, 12, "missing field"},
      {"t,X,Y,Z,B,C\n0,1,2,3,4,5\n0.1,1,2,3,4,5,6\n", 3, 15, "extra field"},
      {"t,X,Y,Z,B,C\n0,1,2,3,4,5\n0.1,1,2,abc,4,5\n", 3, 9, "'abc' is not a number"},
      {"t,X,Y,Z,B,C\n0,1,2,3,4,5\n0,1,2,3,4,5\n", 3, 1, "does not increase"},
      {"0 1 2 3 4 5\n", 1, 1, "no header line"},
      // Beyond 1e9 mm or rad once converted (the CSV-preset fuzzer's finding: a tip so far that
      // its squared distance to the path overflowed).
      {"t,X,Y,Z,B,C\n0,1,2,3,4,5\n0.1,1e300,2,3,4,5\n", 3, 5, "'1e300' is out of range"},
      {"t,X,Y,Z,B,C\n0,1,2,3,4,5\n0.1,1,2,3,1e12,5\n", 3, 11, "'1e12' is out of range"},
  };
  for (const Case& c : cases) {
    auto r = parse_log(c.text, "log.csv", map);
    ASSERT_FALSE(r) << c.text;
    EXPECT_EQ(r.error().code, ErrorCode::Parse);
    EXPECT_EQ(r.error().where.file, "log.csv");
    EXPECT_EQ(r.error().where.line, c.line) << c.text;
    EXPECT_EQ(r.error().where.column, c.column) << c.text;
    EXPECT_NE(r.error().message.find(c.what), std::string::npos) << r.error().message;
  }
}

TEST(LogImport, AxisValuesUpToTheLimitAreReadAndTipsBeyondTheirsAreRefused) {
  const auto m = kinematics::paper_machine();
  // 1e9 mm and 1e9 rad (in degrees: 1e9 * 180 / pi) are the largest values read.
  const std::string big_deg = fmt::format("{:.17g}", 1e9 * 180.0 / k_pi * (1.0 - 1e-15));
  auto log = parse_log("t,X,Y,Z,B,C\n0,0,0,0,0,0\n0.1,-1e9,0,0," + big_deg + ",0\n", "l.csv",
                       linuxcnc_preset(m));
  ASSERT_TRUE(log) << log.error().to_string();
  EXPECT_EQ((*log)[1].axes[0], -1e9);
  EXPECT_NEAR((*log)[1].axes[3], 1e9, 1.0);
  // analyze_log refuses records built without parse_log whose tip lies beyond 1e12 mm (their
  // squared distances would overflow), naming the record's file line.
  std::vector<PathPoint> pts(2);
  pts[1].tip = Vec3(10, 0, 0);
  for (auto& q : pts) q.feed_mm_s = 10.0;
  const auto line = make_path(pts);
  ASSERT_TRUE(line);
  std::vector<LogRecord> recs(2);
  recs[1].t_s = 0.1;
  recs[1].file_line = 7;
  recs[1].axes = {0.0, -1e300, 0.0, 0.0, 0.0};
  const auto st = analyze_log(recs, *line, m, LogAnalysisConfig{});
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().code, ErrorCode::InvalidArgument);
  EXPECT_EQ(st.error().message.rfind("log line 7: the tool tip lies 1e+300 mm from", 0), 0u)
      << st.error().message;
  // A constant beyond the limit is refused too.
  const auto c = apply_constant_spec(linuxcnc_preset(m), "X=2e9", m);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("|value| <= 1e+09 mm or rad"), std::string::npos)
      << c.error().message;
  EXPECT_TRUE(apply_constant_spec(linuxcnc_preset(m), "X=1e9,B=-90", m));
}

TEST(LogImport, BadColumnSpecNamesTheItemInTheLibrarysWords) {
  const auto m = kinematics::paper_machine();
  // The offending item (or its key), quoted; the CLI puts its --columns in front.
  for (const auto& [spec, named] : {std::pair{"Q=x", "unknown key 'Q'"},
                                    {"X", "'X' is not KEY=COLUMN"},
                                    {"X=x:deg", "'X=x:deg': unit 'deg' not allowed for X"},
                                    {"C=c:mm", "'C=c:mm': unit 'mm'"},
                                    {"t=t:kg", "'t=t:kg': unit 'kg'"},
                                    {"X=x:scale=0", "'X=x:scale=0': scale must be"},
                                    {"X=#0", "'X=#0': COLUMN must be"}}) {
    auto r = apply_column_spec(linuxcnc_preset(m), spec, m);
    ASSERT_FALSE(r) << spec;
    EXPECT_EQ(r.error().message.rfind(named, 0), 0u) << r.error().message;
    EXPECT_EQ(r.error().message.find("--"), std::string::npos) << r.error().message;
  }
  auto p = log_preset("halscope", m);
  ASSERT_FALSE(p);
  EXPECT_EQ(p.error().message, "unknown log preset 'halscope'; allowed: linuxcnc, csv");
}

TEST(LogImport, ValidateBoundsThePeriodAndTheRowsToSkipByField) {
  LogMapping map = linuxcnc_preset(kinematics::paper_machine());
  EXPECT_TRUE(validate(map));  // a time column: no period needed
  map.time.reset();
  for (double bad : {0.0, -0.001, 10.5, std::nan("")}) {
    map.period_s = bad;
    const auto v = validate(map);
    ASSERT_FALSE(v) << bad;
    EXPECT_EQ(v.error().field, "period_s");
    EXPECT_EQ(
        v.error().message.rfind("period_s must be in (0, 10] s without a time column (got ", 0), 0u)
        << v.error().message;
    const auto r = parse_log("0,0,0,0,0,0\n", "l.csv", map);  // checked before reading
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().field, "period_s");
  }
  map.period_s = 10.0;
  EXPECT_TRUE(validate(map));
  map.skip_rows = 1000001;
  const auto v = validate(map);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().field, "skip_rows");
  EXPECT_EQ(v.error().message, "skip_rows must be in [0, 1000000] (got 1000001)");
}

Result<Path> programmed_line() {
  // c_reversal.ngc: X -20 -> 0 -> 20 at Y10, Z0 in the workpiece frame.
  std::vector<PathPoint> p(3);
  p[0].tip = {-20, 10, 0};
  p[1].tip = {0, 10, 0};
  p[2].tip = {20, 10, 0};
  for (auto& q : p) q.feed_mm_s = 20.0;
  return make_path(p);
}

TEST(LinuxCncLog, PlannedJointsMapToTheProgrammedLineWithinPrintedPrecision) {
  const auto m = linuxcnc_machine();
  auto map = apply_column_spec(linuxcnc_preset(m), "X=Xc,Y=Yc,Z=Zc,B=Bc,C=Cc", m);
  ASSERT_TRUE(map);
  auto log = run::read_log(linuxcnc_log_path(), *map);
  ASSERT_TRUE(log) << log.error().to_string();
  auto world = apply_column_spec(linuxcnc_preset(m), "X=wx,Y=wy,Z=wz,B=wb,C=wc", m);
  auto wlog = run::read_log(linuxcnc_log_path(), *world);
  ASSERT_TRUE(wlog);
  auto line = programmed_line();
  ASSERT_TRUE(line);
  // 6 decimals: 5e-7 mm on X, Y and 5e-7 deg on C at a radius of at most 22.4 mm.
  const double printed = 5e-7 * std::sqrt(2.0) + deg_to_rad(5e-7) * 22.4;
  std::size_t on_line = 0;
  double worst = 0.0, worst_world = 0.0;
  LogAnalysisConfig cfg;
  std::size_t i = 0;
  auto st = analyze_log(*log, *line, m, cfg, [&](const Sample& s) {
    const LogRecord& w = (*wlog)[i++];
    const int pl = (*log)[s.index].program_line;
    // LinuxCNC's own planned world point (wx, wy, wz): FK of its IK.
    worst_world = std::max(worst_world, (s.tip - w.axes.linear()).norm());
    if (pl == 4 || pl == 5) {
      ++on_line;
      worst = std::max(worst, s.distance_mm);
    }
  });
  ASSERT_TRUE(st);
  EXPECT_GT(on_line, 2000u);
  EXPECT_LT(worst, printed);
  // Against LinuxCNC's world columns, which carry their own rounding of 5e-7 mm on X and Y.
  EXPECT_LT(worst_world, printed + 5e-7 * std::sqrt(2.0));
}

TEST(LinuxCncLog, CommandedJointsStayWithinTenMicronsOfTheLine) {
  // After LinuxCNC's per-joint cubic stage the tip leaves the line slightly (joint-space
  // interpolation of a rotating table); it must stay far below 10 um at F1200.
  const auto m = linuxcnc_machine();
  auto log = run::read_log(linuxcnc_log_path(), linuxcnc_preset(m));
  ASSERT_TRUE(log);
  std::vector<LogRecord> kept;
  for (const auto& r : *log)
    if (r.program_line == 4 || r.program_line == 5) kept.push_back(r);
  auto line = programmed_line();
  LogAnalysisConfig cfg;
  cfg.error_dir = Vec3::UnitY();
  auto st = analyze_log(kept, *line, m, cfg);
  ASSERT_TRUE(st);
  EXPECT_GT(st->max_abs_error_mm, 1e-6);  // above the printed precision: a real effect
  EXPECT_LT(st->max_abs_error_mm, 1e-2);
}

TEST(LogRoundTrip, SimulatedRunWrittenAsLogGivesTheSimulationSummary) {
  const auto m = kinematics::paper_machine();
  testpiece::ReversalConfig test;
  test.feed_mm_min = 9180;
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Mcs;
  // The log: columns reordered, time in ms, X in um with flipped sign and an offset,
  // C in rad, whitespace separated.
  std::string text = "# simulated encoder log\nc_rad  ms  z  y  x_um  b\n";
  auto summary = run_reversal(test, m, sim, [&](const Sample& s) {
    text += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", s.cmd[4], s.t_s * 1e3,
                        s.cmd[2], s.cmd[1], -(s.cmd[0] * 1e3) + 250.0, rad_to_deg(s.cmd[3]));
  });
  ASSERT_TRUE(summary);
  auto map = apply_column_spec(linuxcnc_preset(m),
                               "t=ms:ms,X=-x_um:um:offset=250,Y=y,Z=z,B=b:deg,C=c_rad:rad", m);
  ASSERT_TRUE(map) << map.error().to_string();
  map->line.reset();
  auto log = parse_log(text, "sim.log", *map);
  ASSERT_TRUE(log) << log.error().to_string();
  auto path = testpiece::reversal_path(test, m);
  ASSERT_TRUE(path);
  LogAnalysisConfig cfg;
  cfg.error_dir = testpiece::reversal_geometry('C')->error_dir;
  cfg.t0_s = motion_start_s(*log);
  EXPECT_NEAR(cfg.t0_s, 0.0, 1e-12);
  const SimConfig sc = reversal_sim_config(test, sim);
  ReversalAccumulator acc(test, sc.filter);
  auto st = analyze_log(*log, *path, m, cfg, [&](const Sample& s) { acc.add(s); });
  ASSERT_TRUE(st);
  const ReversalSummary got = acc.finish(*st);
  const double tol = 1e-9;
  EXPECT_NEAR(got.max_abs_error_mm, summary->max_abs_error_mm, tol);
  // The maximum lies on the flat plateau after the reversal, where its cycle is decided by
  // rounding (the log's FK and the simulation's vectorised trig differ in the last bits):
  // both times must lie in that steady window.
  const ReversalWindows w = reversal_windows(test, sc.filter);
  for (double t : {got.max_abs_error_t_s, summary->max_abs_error_t_s}) {
    EXPECT_GE(t, w.after_lo_s - 1e-9);
    EXPECT_LE(t, w.after_hi_s + 1e-9);
  }
  ASSERT_TRUE(got.step_mm && summary->step_mm);
  EXPECT_NEAR(*got.plateau_before_mm, *summary->plateau_before_mm, tol);
  EXPECT_NEAR(*got.plateau_after_mm, *summary->plateau_after_mm, tol);
  EXPECT_NEAR(*got.step_mm, *summary->step_mm, tol);
  // And the step is the real one: well above the tolerance.
  EXPECT_GT(std::abs(*summary->step_mm), 1e-3);
}

TEST(LogImport, MotionStartIsTheLastStillSample) {
  std::vector<LogRecord> log(4);
  for (int i = 0; i < 4; ++i) log[static_cast<std::size_t>(i)].t_s = 0.5 + i;
  log[2].axes[3] = 1e-3;
  log[3].axes[3] = 2e-3;
  EXPECT_DOUBLE_EQ(motion_start_s(log), 1.5);
}

}  // namespace
}  // namespace rotsync::analysis
