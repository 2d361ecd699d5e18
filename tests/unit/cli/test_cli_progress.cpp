// Progress on stderr (docs/progress.md): off a terminal a few plain lines whose percentages
// and run counts never decrease, also with two runs in parallel; --quiet prints none; a short
// run without --progress prints none; every simulating command reports to the same display.
#include <gtest/gtest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test.hpp"

using rotsync::test::CliRun;
using rotsync::test::run_cli;

namespace {

struct Line {
  int percent = -1;
  int runs_done = -1, runs = -1;
};

/// The progress lines of `label` in `err` (and how many lines `err` has in all).
std::vector<Line> progress_lines(const std::string& err, const std::string& label) {
  std::vector<Line> out;
  const std::regex re("^rotsync " + label + R"(: +(\d+) % \((\d+)/(\d+) runs?\), .* elapsed.*$)");
  std::istringstream in(err);
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (!std::regex_match(l, m, re)) continue;
    out.push_back({std::stoi(m[1]), std::stoi(m[2]), std::stoi(m[3])});
  }
  return out;
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n' ? 1 : 0;
  return n;
}

void expect_monotonic_and_bounded(const CliRun& r, const std::string& label, int runs) {
  ASSERT_EQ(r.status, 0) << r.err;
  const auto lines = progress_lines(r.err, label);
  ASSERT_GE(lines.size(), 1u) << r.err;
  EXPECT_LE(lines.size(), 4u) << r.err;  // 25, 50, 75 and 100 % at most
  EXPECT_EQ(count_lines(r.err), static_cast<int>(lines.size())) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);  // no in-place updates off a terminal
  for (std::size_t i = 1; i < lines.size(); ++i) {
    EXPECT_GT(lines[i].percent, lines[i - 1].percent) << r.err;
    EXPECT_GE(lines[i].runs_done, lines[i - 1].runs_done) << r.err;
  }
  EXPECT_EQ(lines.back().percent, 100) << r.err;
  EXPECT_EQ(lines.back().runs_done, runs) << r.err;
  EXPECT_EQ(lines.back().runs, runs) << r.err;
}

}  // namespace

TEST(CliProgress, PlainLinesNeverDecreaseWithTwoJobs) {
  const auto d = ROTSYNC_TEST_DIR();
  // Six runs on two threads, each over 2 s of motion (thousands of reports).
  const CliRun r = run_cli("reversal --feed 3060,5000,9180 --series none --jobs 2 --progress --out " +
                           d.str("out"));
  expect_monotonic_and_bounded(r, "reversal", 6);
}

TEST(CliProgress, QuietPrintsNoneAndShortRunsPrintNone) {
  const auto d = ROTSYNC_TEST_DIR();
  const CliRun q = run_cli("reversal --feed 9180 --length 60 --series none --quiet --out " + d.str("q"));
  ASSERT_EQ(q.status, 0) << q.err;
  EXPECT_EQ(q.err, "");
  const CliRun s = run_cli("reversal --feed 9180 --length 60 --series none --out " + d.str("s"));
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(s.err, "");  // well under 2 s
  const CliRun both = run_cli("reversal --quiet --progress --out " + d.str("b"));
  EXPECT_EQ(both.status, 1);  // a usage error (docs/errors.md)
  EXPECT_NE(both.err.find("--progress"), std::string::npos) << both.err;
}

TEST(CliProgress, EverySimulatingCommandReports) {
  const auto d = ROTSYNC_TEST_DIR();
  expect_monotonic_and_bounded(
      run_cli("singularity --feed 1500 --length 20 --y 3 --transition 2 --series none "
              "--progress --out " + d.str("sing")),
      "singularity", 2);
  const CliRun g = run_cli("generate reversal --dialect fanuc --feed 5000 --length 60 -o " + d.str("rev.nc"));
  ASSERT_EQ(g.status, 0) << g.err;
  expect_monotonic_and_bounded(
      run_cli("simulate " + d.str("rev.nc") + " --series none --progress --out " + d.str("sim")),
      "simulate", 2);
  expect_monotonic_and_bounded(
      run_cli("sweep --feed 5000,9180 --length 60 --firs '0.032,0.008' --no-plots --jobs 2 "
              "--progress --out " + d.str("sweep")),
      "sweep", 4);
  expect_monotonic_and_bounded(
      run_cli("tradeoff --feed 5000 --length 60 --fir-scales 0.5,1 --no-plots --jobs 2 --progress --out " +
              d.str("trade")),
      "tradeoff", 7);  // two MCS scales, WCS, the four default planned pairs
  d.write("l.csv", "t,X,Y,Z,B,C,line\n0,0,0,0,0,0,1\n0.001,0,0,0,0,0,1\n");
  expect_monotonic_and_bounded(
      run_cli("analyze --preset linuxcnc --test reversal --feed 5000 --length 60 --simulate both "
              "--series none --progress --out " + d.str("an") + " " + d.str("l.csv")),
      "analyze", 2);
}

TEST(CliProgress, SweepTakesJobsAndStillTheDeprecatedThreads) {
  const auto d = ROTSYNC_TEST_DIR();
  const CliRun j = run_cli("sweep --feed 9180 --length 60 --firs '0.032,0.008' --no-plots --jobs 2 --out " +
                           d.str("j"));
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_NE(j.out.find("2 runs on 2 threads"), std::string::npos) << j.out;
  const CliRun t = run_cli("sweep --feed 9180 --length 60 --firs '0.032,0.008' --no-plots --threads 1 --out " +
                           d.str("t"));
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("2 runs on 1 threads"), std::string::npos) << t.out;
  EXPECT_NE(t.err.find("--threads is deprecated; use --jobs"), std::string::npos) << t.err;
  EXPECT_EQ(run_cli("sweep --jobs 0 --out " + d.str("bad")).status, 2);
  EXPECT_EQ(run_cli("sweep --jobs 2 --threads 2 --out " + d.str("bad")).status, 1);  // usage
}
