// The planned scheme through `simulate`, `singularity` and `sweep`: its "planned" block,
// the blend deviation against its closed form, the axes within their limits.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_test.hpp"
#include "unit/cli/limits_json.hpp"

namespace fs = std::filesystem;

namespace {

using rotsync::test::CliRun;
using rotsync::test::run_cli;
using rotsync::test::slurp;
using rotsync::test::TempDir;

bool within_limits(const nlohmann::json& loads) { return rotsync::test::within_limits(loads, 1e-6); }

TEST(CliPlanned, SimulateReportsTolerancesAndTheBlendDeviationOfItsClosedForm) {
  const TempDir d("planned_sim");
  // With tool centre point control (G43.4) the tip goes straight along X at 3000 mm/min
  // while C goes 0 -> 20 -> 0 deg: one rotary kink at X50 with a
  // slope change of 0.8 deg/mm. The blend of half-width a = 6·tol/0.8 mm (1.5 mm, inside
  // both segments) deviates by exactly the rotary tolerance at the vertex; the tip stays on
  // the line.
  const fs::path prog = d.write("k.nc", "G90 G21 G94\nG43.4 H1\nG0 X0 Y0 Z0 B0 C0\n"
                                        "G1 X50 C20 F3000\nG1 X100 C0\nM30\n");
  const CliRun r = run_cli("simulate " + prog.string() + " --scheme planned --tolerance 0.02 "
                           "--rotary-tolerance 0.2 --series none --out " + d.str("o"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(d / "o" / "summary.json"));
  ASSERT_EQ(j.size(), 1u);
  const auto& o = j[0];
  EXPECT_EQ(o["scheme"], "planned");
  ASSERT_TRUE(o.contains("planned")) << o.dump();
  const auto& p = o["planned"];
  EXPECT_DOUBLE_EQ(p["tolerance_mm"].get<double>(), 0.02);
  EXPECT_NEAR(p["rotary_tolerance_deg"].get<double>(), 0.2, 1e-12);
  EXPECT_NEAR(p["max_orientation_deviation_deg"].get<double>(), 0.2, 1e-9);
  EXPECT_LT(p["max_tip_deviation_mm"].get<double>(), 1e-12);
  EXPECT_TRUE(p["verified"].get<bool>());
  EXPECT_GE(o["motion_time_s"].get<double>(), 100.0 / 50.0);  // never above the feed
}

TEST(CliPlanned, SingularityPlannedStaysWithinEveryAxisLimit) {
  const TempDir d("planned_sing");
  const CliRun r = run_cli("singularity --scheme all --series none --out " + d.str("o"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(d / "o" / "summary.json"));
  int planned = 0;
  for (const auto& o : j["runs"]) {
    if (o["scheme"] == "wcs") EXPECT_FALSE(within_limits(o["axis_loads"]));  // C 2810 deg/s
    if (o["scheme"] != "planned") continue;
    ++planned;
    EXPECT_TRUE(within_limits(o["axis_loads"])) << o["axis_loads"].dump();
    ASSERT_TRUE(o.contains("planned"));
    EXPECT_TRUE(o["planned"]["verified"].get<bool>());
    EXPECT_LE(o["planned"]["max_tip_deviation_mm"].get<double>(), 0.01 * (1 + 1e-9));
    EXPECT_LE(o["planned"]["max_orientation_deviation_deg"].get<double>(), 0.1 * (1 + 1e-9));
  }
  EXPECT_EQ(planned, 1);
  EXPECT_NE(r.out.find("planned"), std::string::npos) << r.out;
}

TEST(CliPlanned, SweepPlannedRowsHaveNoReversalStep) {
  const TempDir d("planned_sweep");
  const CliRun r = run_cli("sweep --feed 3060,9180 --firs '0.1,0.064' --scheme all --no-plots "
                           "--out " + d.str("o"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(d / "o" / "summary.json"));
  int planned = 0, mcs = 0;
  for (const auto& o : j) {
    if (o["scheme"] == "mcs") {
      ++mcs;
      EXPECT_GT(std::abs(o["step_mm"].get<double>()), 0.01);  // the step planned removes
    }
    if (o["scheme"] != "planned") continue;
    ++planned;
    EXPECT_LT(o["max_abs_contour_error_mm"].get<double>(), 1e-6);
    if (!o["step_mm"].is_null()) EXPECT_LT(std::abs(o["step_mm"].get<double>()), 1e-6);
  }
  EXPECT_EQ(planned, 2);
  EXPECT_EQ(mcs, 2);
}

}  // namespace
