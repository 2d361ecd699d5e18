// `rotsync sweep` writes the same files whatever --jobs: the runs on threads, the heat maps
// drawn by helper processes (each SVG names its page group alike: report::render).
#include <gtest/gtest.h>

#include <string>

#include "cli_test.hpp"

namespace rotsync::test {
namespace {

TEST(CliSweepJobs, HeatMapsAndTablesAreTheSameOnOneAndTwoJobs) {
  const TempDir d("sweep_jobs");
  const std::string args = "sweep --feed 3060,9180 --firs '0.1,0.064;0.02,0.008' --quiet --out ";
  const CliRun one = run_cli(args + d.str("one") + " --jobs 1");
  ASSERT_EQ(one.status, 0) << one.err;
  const CliRun two = run_cli(args + d.str("two") + " --jobs 2");
  ASSERT_EQ(two.status, 0) << two.err;
  int compared = 0;
  for (const auto& e : fs::directory_iterator(d / "one")) {
    const fs::path other = d / "two" / e.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(slurp(e.path()), slurp(other)) << e.path().filename();
    ++compared;
  }
  EXPECT_EQ(files_in(d / "one"), files_in(d / "two"));
  // The marker, sweep.csv and summary.json, and with PLplot 4 heat maps as PNG and SVG.
  EXPECT_TRUE(compared == 3 || compared == 11) << compared;
}

}  // namespace
}  // namespace rotsync::test
