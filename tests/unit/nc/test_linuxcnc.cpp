// The generated LinuxCNC program against LinuxCNC itself: its interpreter (rs274 -g from
// Debian's linuxcnc-uspace) and its xyzbc-trt kinematics formula
// (tests/data/linuxcnc/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <unistd.h>

#include "cli_test.hpp"
#include "rotsync/nc/writer.hpp"
#include "rotsync/kinematics/path_ik.hpp"
#include "rotsync/testpiece/reversal.hpp"
#include "rotsync/testpiece/singularity.hpp"

namespace rotsync::nc {
namespace {

std::string rs274_binary() {
  for (const char* p : {"/usr/bin/rs274", "/usr/local/bin/rs274"}) {
    if (std::filesystem::exists(p)) return p;
  }
  return {};
}

/// Words X Y Z B C of every G1 block, written by us; modal values carried.
std::vector<std::array<double, 5>> feed_words(const std::string& program) {
  std::vector<std::array<double, 5>> out;
  std::array<double, 5> cur{};
  std::istringstream in(program);
  std::string line;
  bool feed = false;
  const std::regex word(R"(([XYZBCG])(-?[0-9.]+))");
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '(' || line[0] == '%') continue;
    bool motion = false;
    for (auto it = std::sregex_iterator(line.begin(), line.end(), word);
         it != std::sregex_iterator(); ++it) {
      const char L = (*it)[1].str()[0];
      const double v = std::stod((*it)[2].str());
      if (L == 'G') {
        if (v == 0) feed = false;
        if (v == 1) feed = true;
        continue;
      }
      const std::size_t k = std::string("XYZBC").find(L);
      cur[k] = v;
      motion = true;
    }
    if (motion && feed) out.push_back(cur);
  }
  return out;
}

testpiece::ReversalConfig test_config() {
  testpiece::ReversalConfig t;
  t.blocks_per_half = 5;
  t.feed_mm_min = 7120;
  return t;
}

TEST(NcLinuxcnc, WordsPutTheMachineWhereOurKinematicsPutsItByLinuxcncsFormula) {
  // xyzbc-trt-kins with all offsets 0: J = Ry(B)·Rz(C)·P (README), B C in LinuxCNC's sense.
  const kinematics::Machine m = kinematics::paper_machine();
  auto path = testpiece::reversal_path(test_config(), m);
  ASSERT_TRUE(path);
  auto text = write_program(*path, Dialect::Linuxcnc, WriteOptions{});
  ASSERT_TRUE(text);
  const auto words = feed_words(*text);
  ASSERT_EQ(words.size(), path->size() - 1);
  for (std::size_t i = 0; i < words.size(); ++i) {
    const auto& w = words[i];
    const double b = w[3] * k_pi / 180, c = w[4] * k_pi / 180;
    Mat3 rz, ry;
    rz << std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1;
    ry << std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b);
    const Vec3 j_linuxcnc = ry * rz * Vec3(w[0], w[1], w[2]);
    const PathPoint& p = path->points[i + 1];
    const Vec3 j_ours = kinematics::linear_for(m, p.tip, (*p.rotary)[0], (*p.rotary)[1]);
    EXPECT_LT((j_linuxcnc - j_ours).norm(), 1e-5) << "block " << i;  // 6 decimals written
  }
}

/// rs274 -g on a program: its exit status and output.
struct Rs274Run {
  int rc = -1;
  std::string log;
};
Rs274Run run_rs274(const std::string& rs274, const std::string& text, const std::string& tag) {
  const rotsync::test::TempDir dir("rs274_" + tag);
  dir.write("prog.ngc", text);
  Rs274Run r;
  r.rc = rotsync::test::run_shell("cd " + rotsync::test::shell_quote(dir.str()) + " && " +
                                  rotsync::test::shell_quote(rs274) +
                                  " -g prog.ngc > rs274.txt 2>&1 < /dev/null");
  r.log = rotsync::test::slurp(dir / "rs274.txt");
  return r;
}

/// STRAIGHT_FEED(x, y, z, a, b, c) end points of an rs274 log (4 decimals).
std::vector<std::array<double, 6>> straight_feeds(const std::string& log) {
  const std::regex feed(
      R"(STRAIGHT_FEED\(([-0-9.]+), ([-0-9.]+), ([-0-9.]+), ([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\))");
  std::vector<std::array<double, 6>> got;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), feed); it != std::sregex_iterator();
       ++it) {
    std::array<double, 6> v{};
    for (int k = 0; k < 6; ++k) v[static_cast<std::size_t>(k)] = std::stod((*it)[k + 1].str());
    got.push_back(v);
  }
  return got;
}

/// rs274's end points against our path: tip, and B C in LinuxCNC's sense (both negated on
/// the paper's machine), to rs274's 4 printed decimals of our 6 written ones.
void expect_feeds_are_ours(const std::vector<std::array<double, 6>>& got, const Path& path) {
  for (std::size_t i = 0; i < got.size(); ++i) {
    const PathPoint& p = path.points[i + 1];
    const std::array<double, 6> ours{p.tip.x(),
                                     p.tip.y(),
                                     p.tip.z(),
                                     0.0,
                                     -rad_to_deg((*p.rotary)[0]),
                                     -rad_to_deg((*p.rotary)[1])};
    for (std::size_t k = 0; k < 6; ++k) {
      EXPECT_NEAR(got[i][k], ours[k], 0.5e-4 + 0.5e-6 + 1e-9)
          << "STRAIGHT_FEED " << i << " component " << k;
    }
  }
}

TEST(NcLinuxcnc, Rs274AcceptsTheProgramAndItsStraightFeedEndPointsAreOurs) {
  const std::string rs274 = rs274_binary();
  if (rs274.empty()) GTEST_SKIP() << "rs274 (Debian package linuxcnc-uspace) is not installed";
  const kinematics::Machine m = kinematics::paper_machine();
  const testpiece::ReversalConfig t = test_config();
  auto path = testpiece::reversal_path(t, m);
  ASSERT_TRUE(path);
  WriteOptions w;
  w.work_offset = "G54";
  w.spindle_rpm = 1000;
  auto text = write_program(*path, Dialect::Linuxcnc, w);
  ASSERT_TRUE(text);
  const Rs274Run r = run_rs274(rs274, *text, "rev");
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_EQ(r.log.find("rror"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("PROGRAM_END"), std::string::npos) << r.log;
  const auto got = straight_feeds(r.log);
  ASSERT_EQ(got.size(), path->size() - 1) << r.log;
  expect_feeds_are_ours(got, *path);
}

TEST(NcLinuxcnc, Rs274ReadsTheSingularityTestInTheAnglesForm) {
  // The near-singularity test with rotary angles from our IK (the only form LinuxCNC
  // takes): rs274 accepts it and its feed end points are ours, C swinging by 90°.
  const std::string rs274 = rs274_binary();
  if (rs274.empty()) GTEST_SKIP() << "rs274 (Debian package linuxcnc-uspace) is not installed";
  const kinematics::Machine m = kinematics::paper_machine();
  auto path = testpiece::singularity_path(testpiece::SingularityConfig{}, 0.001);
  ASSERT_TRUE(path);
  auto solved = kinematics::with_rotary_angles(*path, m);
  ASSERT_TRUE(solved);
  auto text = write_program(*solved, Dialect::Linuxcnc, WriteOptions{});
  ASSERT_TRUE(text);
  const Rs274Run r = run_rs274(rs274, *text, "sing");
  ASSERT_EQ(r.rc, 0) << r.log;
  EXPECT_EQ(r.log.find("rror"), std::string::npos) << r.log;
  const auto got = straight_feeds(r.log);
  ASSERT_EQ(got.size(), solved->size() - 1) << r.log;
  expect_feeds_are_ours(got, *solved);
  double cmin = 1e9, cmax = -1e9;
  for (const auto& g : got) cmin = std::min(cmin, g[5]), cmax = std::max(cmax, g[5]);
  EXPECT_NEAR(cmax - cmin, 90.0, 0.5);
}

}  // namespace
}  // namespace rotsync::nc
