// The CLI's machine handling: rotsync machines, --machine FILE errors, singularity outputs.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

struct Out {
  int status = -1;
  std::string text;  // stdout + stderr
};

Out run(const std::string& args) {
  Out o;
  const std::string cmd = std::string(ROTSYNC_CLI_PATH) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) o.text.append(buf.data(), n);
  const int st = pclose(p);
  o.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

std::filesystem::path temp_dir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("rotsync_test_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(CliMachines, ListsEveryBuiltinWithTypeAndAxes) {
  const Out o = run("machines");
  ASSERT_EQ(o.status, 0) << o.text;
  for (const char* n : {"paper-bc", "linuxcnc-xyzbc-trt", "ac-table", "bc-head-head", "bc-head-table"}) {
    EXPECT_NE(o.text.find(n), std::string::npos) << n;
  }
  EXPECT_NE(o.text.find("head-head"), std::string::npos);
  EXPECT_NE(o.text.find("XYZAC"), std::string::npos);
}

TEST(CliMachines, BadMachineFileNamesFileLineColumnAndKeyAndWritesNothing) {
  const auto d = temp_dir("badmachine");
  const auto f = d / "m.toml";
  std::ofstream(f) << "name = \"m\"\ntype = \"table-table\"\n[[rotary]]\nname = \"B\"\n"
                      "mount = \"table\"\ndirection = \"+Q\"\n[[rotary]]\nname = \"C\"\n"
                      "mount = \"table\"\ndirection = \"+Z\"\n";
  const auto out = d / "out";
  const Out o = run("singularity --machine " + f.string() + " --out " + out.string());
  EXPECT_EQ(o.status, 2) << o.text;
  EXPECT_NE(o.text.find(f.string() + ":6:13: error: key 'rotary[0].direction'"), std::string::npos)
      << o.text;
  EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
  std::filesystem::remove_all(d);
}

TEST(CliMachines, ShippedMachineFileWorksWithEverySimulatingCommand) {
  const auto d = temp_dir("filemachine");
  const std::string m = std::string(ROTSYNC_SOURCE_DIR) + "/machines/paper-bc.toml";
  const Out r = run("reversal --feed 3060 --scheme mcs --machine " + m + " --out " + (d / "r").string());
  EXPECT_EQ(r.status, 0) << r.text;
  const Out s = run("singularity --length 10 --transition-blocks 32 --scheme mcs --machine " + m + " --out " + (d / "s").string());
  EXPECT_EQ(s.status, 0) << s.text;
  std::filesystem::remove_all(d);
}

TEST(CliSingularity, SummaryHoldsTheSwingAndTheErrorPerScheme) {
  const auto d = temp_dir("singularity");
  const Out o = run("singularity --length 10 --transition-blocks 32 --no-feed-limit --out " + d.string());
  ASSERT_EQ(o.status, 0) << o.text;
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
  std::filesystem::remove_all(d);
}

TEST(CliSingularity, OutOfRangeOptionIsOneLineAndExitStatus2) {
  const Out o = run("singularity --tilt 20 --out /nonexistent/never");
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.text.find("--tilt must be in [1e-06, 10] deg"), std::string::npos) << o.text;
  const Out b = run("singularity --branch up");
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.text.find("--branch"), std::string::npos) << b.text;
}

TEST(CliSingularity, TravelLimitIsAnErrorNamingTheTimeAndTheAxis) {
  // bc-head-head with B travel [0.5, 1] deg: the tool tilt of 0.1° needs |B| = 0.1°.
  const auto d = temp_dir("travel");
  const Out show = run("machines --show bc-head-head");
  ASSERT_EQ(show.status, 0);
  std::string text = show.text;
  const auto at = text.find("min_deg = -110");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 14, "min_deg = 0.5");
  const auto at2 = text.find("max_deg = 110");
  ASSERT_NE(at2, std::string::npos) << text;
  text.replace(at2, 13, "max_deg = 1");
  std::ofstream(d / "m.toml") << text;
  const Out o = run("singularity --length 10 --transition-blocks 32 --scheme mcs --machine " + (d / "m.toml").string() +
                    " --out " + (d / "o").string());
  EXPECT_EQ(o.status, 3) << o.text;
  EXPECT_NE(o.text.find("t = 0.000 s"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("B = "), std::string::npos) << o.text;
  EXPECT_EQ(o.text.find("nan"), std::string::npos) << o.text;
  EXPECT_FALSE(std::filesystem::exists(d / "o" / "summary.json"));
  std::filesystem::remove_all(d);
}

}  // namespace
