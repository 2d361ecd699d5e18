// rotsync sweep: every combination in the table, steps equal to the closed form, the same
// table on one thread as on several, no progress output when stderr is not a terminal.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_test.hpp"

#include "rotsync/analysis/reversal.hpp"

namespace {
namespace fs = std::filesystem;

using rotsync::test::run_cli;
using rotsync::test::slurp;
using rotsync::test::TempDir;

TEST(SweepCli, TableCoversTheGridAndStepsMatchTheClosedForm) {
  const TempDir d("sweep");
  const std::string args = "sweep --feed 3060,9180 --firs '0.1,0.064;0.05' --scheme both --no-plots";
  const auto one = run_cli(args + " --jobs 1 --out " + d.str("a"));
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(one.err, "");  // a short run: no progress (docs/progress.md)
  const auto three = run_cli(args + " --jobs 3 --out " + d.str("b"));
  ASSERT_EQ(three.status, 0) << three.err;
  EXPECT_EQ(slurp(d / "a" / "sweep.csv"), slurp(d / "b" / "sweep.csv"));
  const auto runs = nlohmann::json::parse(slurp(d / "a" / "summary.json"));
  ASSERT_EQ(runs.size(), 2u * 2u * 2u);
  int mcs = 0;
  for (const auto& r : runs) {
    if (r["scheme"] != "mcs") continue;
    ++mcs;
    const std::string fir = r["fir_s"];
    const auto filter = fir == "0.05" ? rotsync::smoothing::moving_average_chain({0.05}, 0.001)
                                      : rotsync::smoothing::moving_average_chain({0.1, 0.064}, 0.001);
    const double F = r["feed_mm_per_min"].get<double>() / 60.0;
    const double w = rotsync::deg_to_rad(45.0) / (91.8 / F);
    const auto p = rotsync::analysis::predict_reversal(F, w, 121.286, filter);
    EXPECT_NEAR(r["step_mm"].get<double>(), p.step_mm, 1e-6) << fir << " F" << F;
  }
  EXPECT_EQ(mcs, 4);
}

TEST(SweepCli, InterruptedSweepLeavesNoPartialFiles) {
  // Four runs of ~6e6 cycles each on two threads take seconds; SIGTERM at several moments
  // (during the runs, and later while the table and heat maps are written) must leave no
  // temporary file, and every file that is there must be complete.
  for (const double delay_s : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0}) {
    const TempDir tmp("sweep_int");
    const fs::path d = tmp / "out";
    const int st = rotsync::test::run_shell(
        "timeout -s TERM " + std::to_string(delay_s) + " " + rotsync::test::cli() +
        " sweep --feed 10,20 --length 1000 --firs '0.1;0.05' --scheme mcs --jobs 2 --out " +
        d.string() + " >/dev/null 2>&1");
    if (delay_s == 0.5) {
      ASSERT_EQ(st, 124) << "the sweep finished before the signal: make it longer";
    }
    if (fs::exists(d)) {
      for (const auto& e : fs::recursive_directory_iterator(d)) {
        if (e.is_directory()) continue;
        EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << "left behind: " << e.path();
        if (e.path().filename() == "summary.json") {
          EXPECT_TRUE(nlohmann::json::accept(slurp(e.path()))) << e.path();
        }
      }
    }
    if (st != 124) break;  // the sweep completed: later signals change nothing
  }
}

}  // namespace
