// The CLI's machine handling: rotsync machines, --machine FILE errors, singularity outputs.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test.hpp"

namespace {

using rotsync::test::CliRun;
using rotsync::test::run_cli;
using rotsync::test::TempDir;

TEST(CliMachines, ListsEveryBuiltinWithTypeAndAxes) {
  const CliRun o = run_cli("machines");
  ASSERT_EQ(o.status, 0) << o.err;
  for (const char* n : {"paper-bc", "linuxcnc-xyzbc-trt-offsets", "ac-table", "bc-head-head", "bc-head-table"}) {
    EXPECT_NE(o.out.find(n), std::string::npos) << n;
  }
  EXPECT_NE(o.out.find("head-head"), std::string::npos);
  EXPECT_NE(o.out.find("XYZAC"), std::string::npos);
}

TEST(CliMachines, BadMachineFileNamesFileLineColumnAndKeyAndWritesNothing) {
  const TempDir d("badmachine");
  const auto f = d / "m.toml";
  std::ofstream(f) << "name = \"m\"\ntype = \"table-table\"\n[[rotary]]\nname = \"B\"\n"
                      "mount = \"table\"\ndirection = \"+Q\"\n[[rotary]]\nname = \"C\"\n"
                      "mount = \"table\"\ndirection = \"+Z\"\n";
  const auto out = d / "out";
  const CliRun o = run_cli("singularity --machine " + f.string() + " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_NE(o.err.find(f.string() + ":6:13: error: key 'rotary[0].direction'"), std::string::npos)
      << o.err;
  EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
}

TEST(CliMachines, ShippedMachineFileWorksWithEverySimulatingCommand) {
  const TempDir d("filemachine");
  const std::string m = std::string(ROTSYNC_SOURCE_DIR) + "/machines/paper-bc.toml";
  const CliRun r = run_cli("reversal --feed 3060 --scheme mcs --machine " + m + " --out " + d.str("r"));
  EXPECT_EQ(r.status, 0) << r.err;
  const CliRun s = run_cli("singularity --length 10 --transition-blocks 32 --scheme mcs --machine " + m + " --out " + d.str("s"));
  EXPECT_EQ(s.status, 0) << s.err;
}

TEST(CliSingularity, SummaryHoldsTheSwingAndTheErrorPerScheme) {
  const TempDir d("singularity");
  const CliRun o = run_cli("singularity --length 10 --transition-blocks 32 --no-feed-limit --out " + d.str());
  ASSERT_EQ(o.status, 0) << o.err;
  std::ifstream in(d / "summary.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const auto& r : j["runs"]) {
    EXPECT_NEAR(r["C_swing_deg"].get<double>(), 90.0, 0.5);
    EXPECT_TRUE(r["max_contour_error_at"].contains("x_mm"));
    EXPECT_TRUE(r["axis_loads"].contains("C"));
    EXPECT_TRUE(std::filesystem::exists(d / r["series_csv"].get<std::string>()));
  }
  EXPECT_EQ(j["runs"][0]["scheme"], "mcs");
  EXPECT_GT(j["runs"][0]["max_contour_error_mm"].get<double>(), 1e-3);
  EXPECT_LT(j["runs"][1]["max_contour_error_mm"].get<double>(), 1e-6);
  EXPECT_FALSE(j["runs"][1].contains("feed_limit"));  // --no-feed-limit (searched by default)
}

TEST(CliSingularity, OutOfRangeOptionIsOneLineAndExitStatus2) {
  const CliRun o = run_cli("singularity --tilt 20 --out /nonexistent/never");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("--tilt must be in [1e-06, 10] deg"), std::string::npos) << o.err;
  const CliRun b = run_cli("singularity --branch up");
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("--branch"), std::string::npos) << b.err;
}

TEST(CliSingularity, TravelLimitIsAnErrorNamingTheTimeAndTheAxis) {
  // bc-head-head with B travel [0.5, 1] deg: the tool tilt of 0.1° needs |B| = 0.1°.
  const TempDir d("travel");
  const CliRun show = run_cli("machines --show bc-head-head");
  ASSERT_EQ(show.status, 0) << show.err;
  std::string text = show.out;
  const auto at = text.find("min_deg = -110");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 14, "min_deg = 0.5");
  const auto at2 = text.find("max_deg = 110");
  ASSERT_NE(at2, std::string::npos) << text;
  text.replace(at2, 13, "max_deg = 1");
  std::ofstream(d / "m.toml") << text;
  const CliRun o = run_cli("singularity --length 10 --transition-blocks 32 --scheme mcs --machine " + d.str("m.toml") +
                    " --out " + d.str("o"));
  EXPECT_EQ(o.status, 3) << o.err;
  EXPECT_NE(o.err.find("t = 0.000 s"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("B = "), std::string::npos) << o.err;
  EXPECT_EQ(o.err.find("nan"), std::string::npos) << o.err;
  EXPECT_FALSE(std::filesystem::exists(d / "o" / "summary.json"));
}

}  // namespace
