// rotsync analyze / surface from the command line: exit statuses, located errors, nothing
// written on bad input, the LinuxCNC log end to end.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test.hpp"

namespace {
namespace fs = std::filesystem;

using rotsync::test::slurp;

/// The CLI's exit status; its standard error is written to the file `err`.
int run(const std::string& args, const fs::path& err) {
  const rotsync::test::CliRun r = rotsync::test::run_cli(args);
  std::ofstream(err) << r.err;
  return r.status;
}

std::string linuxcnc_log() {
  return std::string(ROTSYNC_SOURCE_DIR) + "/tests/data/linuxcnc/c_reversal.csv";
}

TEST(AnalyzeCli, BadLogExitsTwoWithFileLineColumnAndWritesNothing) {
  const rotsync::test::TempDir tmp_d("bad");
  const fs::path d = tmp_d.path();
  fs::create_directories(d);
  std::ofstream(d / "log.csv") << "t,X,Y,Z,B,C\n0,1,2,3,4,5\n0.001,1,2,3,4,oops\n";
  const fs::path out = d / "out";
  EXPECT_EQ(run("analyze " + (d / "log.csv").string() + " --polyline '0,0,0;1,0,0' --out " + out.string(), d / "err"), 2);
  EXPECT_NE(slurp(d / "err").find("log.csv:3:15: error: 'oops' is not a number"), std::string::npos) << slurp(d / "err");
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("analyze " + (d / "log.csv").string() + " --program x.nc", d / "err"), 2);
  EXPECT_NE(slurp(d / "err").find("x.nc"), std::string::npos);  // a program that is not there
  EXPECT_EQ(run("analyze " + (d / "log.csv").string() + " --polyline '0,0,0;1,0,0' --columns X=x:deg", d / "err"), 2);
  EXPECT_NE(slurp(d / "err").find("--columns"), std::string::npos);
}

TEST(AnalyzeCli, LinuxCncLogLiesOnTheProgrammedLine) {
  const rotsync::test::TempDir tmp_d("lcnc");
  const fs::path d = tmp_d.path();
  ASSERT_EQ(run("analyze " + linuxcnc_log() + " --machine linuxcnc-xyzbc-trt-zero --polyline "
                "'-20,10,0;0,10,0;20,10,0' --error-dir 0,1,0 --lines 4-5 --columns "
                "X=Xc,Y=Yc,Z=Zc,B=Bc,C=Cc --feed 1200 --out " + d.string(), d / "err"), 0)
      << slurp(d / "err");
  const auto s = nlohmann::json::parse(slurp(d / "summary.json"));
  EXPECT_EQ(s[0]["log_rows"].get<int>(), 2040);
  EXPECT_LT(s[0]["max_abs_contour_error_mm"].get<double>(), 1e-6);
  fs::remove(d / "err");
}

TEST(AnalyzeCli, SimulatedSeriesReadBackAsLogGivesTheSimulationSummary) {
  const rotsync::test::TempDir tmp_d("roundtrip");
  const fs::path d = tmp_d.path();
  ASSERT_EQ(run("reversal --feed 7120 --scheme mcs --out " + (d / "sim").string(), d / "err"), 0);
  ASSERT_EQ(run("analyze " + (d / "sim" / "reversal_C_F7120_mcs.csv").string() +
                " --preset csv --test reversal --feed 7120 --out " + (d / "log").string(), d / "err"), 0)
      << slurp(d / "err");
  const auto sim = nlohmann::json::parse(slurp(d / "sim" / "summary.json"))[0];
  const auto log = nlohmann::json::parse(slurp(d / "log" / "summary.json"))[0];
  EXPECT_EQ(log["source"], "log");
  // The series prints axes with 9 decimals (mm, deg): 1e-9 deg at 121 mm is 2e-9 mm.
  for (const char* k : {"max_abs_contour_error_mm", "plateau_before_mm", "plateau_after_mm", "step_mm"}) {
    EXPECT_NEAR(log[k].get<double>(), sim[k].get<double>(), 1e-7) << k;
  }
  fs::remove(d / "err");
}

TEST(SurfaceCli, BadScanExitsTwoAndWritesNothing) {
  const rotsync::test::TempDir tmp_d("scan");
  const fs::path d = tmp_d.path();
  fs::create_directories(d);
  std::ofstream(d / "scan.txt") << "0 0 1\n1 0 2\n2 0 z\n";
  EXPECT_EQ(run("surface " + (d / "scan.txt").string() + " --out " + (d / "out").string(), d / "err"), 2);
  EXPECT_NE(slurp(d / "err").find("scan.txt:3:5:"), std::string::npos) << slurp(d / "err");
  EXPECT_FALSE(fs::exists(d / "out"));
}

}  // namespace

TEST(AnalyzeCli, ProgramAsNominalPathGivesTheReversalSummaryOfTheSimulation) {
  // A simulated run written as a log, compared with the NC program of the same test.
  const rotsync::test::TempDir tmp_d("program");
  const fs::path d = tmp_d.path();
  fs::create_directories(d);
  ASSERT_EQ(run("generate reversal --dialect fanuc --feed 9180 --blocks 3 -o " + (d / "rev.nc").string(),
                d / "err"), 0) << slurp(d / "err");
  ASSERT_EQ(run("reversal --feed 9180 --blocks 3 --scheme mcs --out " + (d / "sim").string(), d / "err"), 0);
  ASSERT_EQ(run("analyze " + (d / "sim" / "reversal_C_F9180_mcs.csv").string() + " --preset csv --program " +
                (d / "rev.nc").string() + " --out " + (d / "log").string(), d / "err"), 0)
      << slurp(d / "err");
  const auto sim = nlohmann::json::parse(slurp(d / "sim" / "summary.json"))[0];
  const auto log = nlohmann::json::parse(slurp(d / "log" / "summary.json"))[0];
  for (const char* k : {"max_abs_contour_error_mm", "plateau_before_mm", "plateau_after_mm", "step_mm"}) {
    EXPECT_NEAR(log[k].get<double>(), sim[k].get<double>(), 1e-6) << k;
  }
  fs::remove(d / "err");
}
