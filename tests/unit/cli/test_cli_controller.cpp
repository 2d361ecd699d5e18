// CLI contract of the controller-model options (--accdec, --axis-accdec, --servo) and of
// `rotsync identify`: results against closed forms, bad input -> one line, exit 2, no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_test.hpp"

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/smoothing/filter.hpp"

namespace fs = std::filesystem;

namespace {

using rotsync::test::CliRun;
using rotsync::test::run_cli;
using rotsync::test::TempDir;

nlohmann::json summary(const fs::path& d) {
  std::ifstream f(d / "summary.json");
  return nlohmann::json::parse(f);
}

TEST(CliController, ConstAccStepMatchesTheClosedFormOfTheResolvedChain) {
  const TempDir tmp_d("ca");
  const fs::path d = tmp_d / "out";
  const auto r = run_cli("reversal --feed 9180 --scheme mcs --accdec const-acc:1530+fir:0.032 --out " +
                         d.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = summary(d)[0];
  EXPECT_NEAR(j["accdec_stages"][0]["time_constant_s"].get<double>(), 0.1, 1e-12);  // 153/1530
  // Closed form for moving averages of 100 and 32 taps.
  const auto p = rotsync::analysis::predict_reversal(
      153.0, -rotsync::deg_to_rad(4500.0) / 60.0, 121.286,
      rotsync::smoothing::moving_average_chain({0.1, 0.032}, 0.001));
  EXPECT_NEAR(std::abs(j["step_mm"].get<double>()), std::abs(p.step_mm), 1e-6);
}

TEST(CliController, ServoAddsActualResultsAndFirStillWorks) {
  const TempDir tmp_d("servo");
  const fs::path d = tmp_d / "out";
  const auto r = run_cli("reversal --feed 9180 --scheme wcs --fir 0.1,0.064 --servo kv=30,ff=0.5 --out " +
                         d.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = summary(d)[0];
  ASSERT_TRUE(j.contains("actual"));
  EXPECT_GT(j["actual"]["max_abs_contour_error_mm"].get<double>(), 0.01);
  EXPECT_NEAR(j["max_abs_contour_error_mm"].get<double>(), 0.0, 1e-9);  // WCS command: exact
}

TEST(CliController, ServoWritesActualAxisColumnsWithTheRampFollowingError) {
  // G1 along X at 6000 mm/min (100 mm/s) with B = C = 0. With an ideal velocity loop, a
  // position gain Kv and velocity feedforward f_v, the axis lags the command on a ramp by
  // exactly (1 − f_v) v / Kv once the loop's transient has decayed (servo.hpp):
  // 0.5 · 100 / 25 = 2 mm. The move is along the path, so the actual tip stays on it.
  const TempDir tmp_d("servo_csv");
  const fs::path d = tmp_d / "out";
  fs::create_directories(d);
  const fs::path prog = d / "line.nc";
  std::ofstream(prog) << "G90 G21 G94\nG43.4 H1\nG0 X0 Y0 Z0 B0 C0\nG1 X200 F6000\nM30\n";
  const auto r = run_cli("simulate " + prog.string() + " --scheme mcs --fir 0.05 --servo kv=25,ff=0.5 --out " +
                         (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream csv(d / "out" / "simulate_line_mcs.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> names;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) names.push_back(line);
  auto col = [&](const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    EXPECT_NE(it, names.end()) << n;
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t t = col("t_s"), xc = col("X_cmd_mm"), xa = col("X_act_mm"),
                    ea = col("contour_error_act_mm"), ta = col("tip_act_x_mm");
  std::size_t checked = 0;
  for (std::string row; std::getline(csv, row);) {
    std::vector<double> v;
    for (std::stringstream ss(row); std::getline(ss, line, ',');) v.push_back(std::stod(line));
    ASSERT_EQ(v.size(), names.size());
    // Steady ramp: command at 100 mm/s from t = 0.05 s (one 50 ms FIR) until the end of
    // motion at 2 s; the loop's transient decays within 14/Kv = 0.56 s of the ramp's start.
    if (v[t] < 0.7 || v[t] > 1.9) continue;
    EXPECT_NEAR(v[xc] - v[xa], 0.5 * 100.0 / 25.0, 1e-5) << "t = " << v[t];
    EXPECT_NEAR(v[ta] - v[xa], 0.0, 1e-9);  // B = C = 0: the tip is at the linear axes
    EXPECT_NEAR(v[ea], 0.0, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 1000u);
}

TEST(CliController, SimulateReportsConstAccTimeConstantResolvedAtTheProgramsFeed) {
  // const-acc:1000 at the program's highest feed, 6000 mm/min = 100 mm/s: T = F / A = 0.1 s.
  const TempDir tmp_d("ca_sim");
  const fs::path d = tmp_d / "out";
  fs::create_directories(d);
  std::ofstream(d / "p.nc") << "G0 X0 Y0 Z0 B0 C0\nG1 X50 F3000\nG1 X100 F6000\nM30\n";
  const auto r = run_cli("simulate " + (d / "p.nc").string() +
                         " --scheme mcs --accdec const-acc:1000 --out " + (d / "out").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = summary(d / "out")[0];
  ASSERT_EQ(j["fir_s"].size(), 1u);
  EXPECT_NEAR(j["fir_s"][0].get<double>(), 0.1, 1e-12);
}

TEST(CliController, BadControllerOptionsFailWithOneLineAndWriteNothing) {
  for (const std::string bad :
       {"--accdec foo:1", "--accdec exp:-1", "--accdec const-acc:0", "--accdec fir:0.1 --fir 0.1",
        "--axis-accdec Q=exp:0.01", "--servo kv=-3", "--servo gain=3",
        "--accdec const-acc:1e6",  // F/A below the cycle at 9180 mm/min
        "--accdec before:acc=0,jerk=1"}) {
    const TempDir tmp_d("bad");
    const fs::path d = tmp_d / "out";
    const auto r = run_cli("reversal --feed 9180 " + bad + " --out " + d.string());
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.find("nan"), std::string::npos);
    EXPECT_FALSE(fs::exists(d / "summary.json")) << bad;
  }
}

TEST(CliController, IdentifyRecoversTheVarianceOfTheStepItIsGiven) {
  // Step of the paper's chain at F9180 (closed form), then identify it back.
  const auto f = rotsync::smoothing::paper_filter();
  const auto p = rotsync::analysis::predict_reversal(153.0, rotsync::deg_to_rad(4500.0) / 60.0,
                                                     121.286, f);
  const TempDir tmp_d("id");
  const fs::path d = tmp_d / "out";
  fs::create_directories(d);
  const auto r = run_cli("identify --step " + std::to_string(std::abs(p.step_mm)) +
                         " --feed 9180 --omega 4500 --x0 121.286 --step-u 0.001 --out " +
                         (d / "id.json").string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream in(d / "id.json");
  const auto j = nlohmann::json::parse(in);
  const double v = j["tests"][0]["variance_s2"].get<double>();
  const double u = j["tests"][0]["variance_u_s2"].get<double>();
  EXPECT_NEAR(v, rotsync::smoothing::chain_moments(f).variance_s2, 2 * u);
  EXPECT_TRUE(j["scaling"].is_null());
}

TEST(CliController, IdentifyFindsTheLagInTheTiltsOfASimulationWithOneAndNotWithout) {
  // exp:0.02 + fir:0.05 at three feeds: the plateaus tilt by ±(ωτ)³/3; the reversal summary
  // carries the tilts, identify fits τ from them. The paper's FIR chain has none.
  const TempDir tmp("idlag");
  const auto lag = run_cli("reversal --feed 3060,7120,9180 --accdec exp:0.02+fir:0.05 --scheme mcs "
                           "--series none --out " + tmp.str("lag"));
  ASSERT_EQ(lag.status, 0) << lag.err;
  auto r = run_cli("identify --summary " + (tmp / "lag" / "summary.json").string() + " --out " +
                   tmp.str("lag.json"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("model: symmetric+lag (evidence for a lag: decisive"), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(rotsync::test::slurp(tmp / "lag.json"));
  ASSERT_TRUE(j["lag"].is_object());
  EXPECT_EQ(j["lag"]["model"], "symmetric+lag");
  const double tau = j["lag"]["tau_s"].get<double>(), u = j["lag"]["tau_u_s"].get<double>();
  EXPECT_NEAR(tau, 0.02, 2 * u);
  EXPECT_LT(u, 1e-5);
  // The symmetric part: the 50-tap moving average and the exponential's hold (Δt²/6).
  const double vs = (50.0 * 50 - 1) / 12 * 1e-6 + 1e-6 / 6;
  for (const auto& t : j["tests"]) {
    EXPECT_NEAR(t["variance_symmetric_s2"].get<double>(), vs,
                2 * t["variance_symmetric_u_s2"].get<double>()) << t["feed_mm_per_min"];
  }
  const auto fir = run_cli("reversal --feed 3060,7120,9180 --scheme mcs --series none --out " +
                           tmp.str("fir"));
  ASSERT_EQ(fir.status, 0) << fir.err;
  r = run_cli("identify --summary " + (tmp / "fir" / "summary.json").string() + " --out " +
              tmp.str("fir.json"));
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(rotsync::test::slurp(tmp / "fir.json"));
  EXPECT_EQ(j["lag"]["model"], "symmetric");
  EXPECT_FALSE(j["lag"]["lag_supported"].get<bool>());
  EXPECT_TRUE(j["lag"]["tau_s"].is_null());
  EXPECT_LT(j["lag"]["tau_upper95_s"].get<double>(), 1e-3);  // any lag is below 1 ms
}

TEST(CliController, IdentifyTiltsNeedBothSidesAndTheirUncertainty) {
  const std::string base = "identify --step -0.16 --feed 9180 --omega 4500 ";  // after − before
  auto r = run_cli(base + "--tilt-before 6e-6 --tilt-after -6e-6");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--tilt-u"), std::string::npos) << r.err;
  r = run_cli(base + "--tilt-before 6e-6 --tilt-u 1e-6");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--tilt-after"), std::string::npos) << r.err;
  r = run_cli(base + "--tilt-before 6e-6 --tilt-after -6e-6 --tilt-u 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--tilt-u must be in (0, 1]"), std::string::npos) << r.err;
  r = run_cli(base + "--tilt-before 2 --tilt-after -6e-6 --tilt-u 1e-6");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--tilt-before/--tilt-after must be in [-1, 1]"), std::string::npos) << r.err;
  // The signature of exp:0.02 at F9180, 5.98e-6 mm/mm, measured to 1e-6: a lag of
  // 20 ms within its uncertainty (z = 8.5).
  r = run_cli(base + "--tilt-before 5.98e-6 --tilt-after -5.98e-6 --tilt-u 1e-6");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("model: symmetric+lag (evidence for a lag: decisive"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("tau = 20"), std::string::npos) << r.out;
}

TEST(CliController, IdentifyRejectsMismatchedListsAndBadJson) {
  auto r = run_cli("identify --step 0.1,0.2 --feed 9180,7120,3060 --omega 4500");
  EXPECT_EQ(r.status, 2) << r.err;
  const TempDir tmp_d("json");
  const fs::path d = tmp_d / "out";
  fs::create_directories(d);
  {
    std::ofstream f(d / "s.json");
    f << "[\n  {\"scheme\": \"mcs\",\n   oops}\n]\n";
  }
  r = run_cli("identify --summary " + (d / "s.json").string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("s.json:3:"), std::string::npos) << r.err;
}

}  // namespace
