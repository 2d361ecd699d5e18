// run::sweep's other processes: the heat maps drawn by forked copies of the process are the
// files one process draws, and a copy that fails gives the error one process would; a run sent as
// JSON (a Dask worker's) comes back whole: the summary.json rows it makes are the original's, byte
// for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "cli_test.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/wire_json.hpp"
#include "rotsync/run/sweep.hpp"

namespace rotsync::run {
namespace {

SweepRequest two_runs(const std::filesystem::path& out) {
  SweepRequest r;
  r.spec.machines = {kinematics::paper_machine()};
  r.spec.filters = {smoothing::FilterConfig{}};
  testpiece::ReversalConfig slow, fast;
  slow.feed_mm_min = 3060.0;
  fast.feed_mm_min = 9180.0;
  r.spec.tests = {{slow, fast}};
  r.spec.schemes = {smoothing::Scheme::Mcs};
  r.spec.threads = 2;
  r.labels = {"default"};
  r.out = out;
  return r;
}

/// Three small heat maps, each at `file_base` k.
std::vector<report::SweepHeatMap> three_maps() {
  std::vector<report::SweepHeatMap> maps;
  for (int k = 0; k < 3; ++k) {
    report::HeatMap m;
    m.title = "map " + std::to_string(k);
    m.x_label = "feed", m.y_label = "filter", m.z_label = "error (um)";
    m.x_ticks = {"F1", "F2"}, m.y_ticks = {"a"};
    m.z = {{1.0 * k, -2.0}};
    maps.push_back({"map" + std::to_string(k), m});
  }
  return maps;
}

TEST(SweepHelpers, HeatMapsDrawnByCopiesOfTheProcessAreTheFilesOfOneProcess) {
  if (!report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const test::TempDir d("sweep_forked_maps");
  std::filesystem::create_directories(d / "one");
  std::filesystem::create_directories(d / "three");
  ASSERT_TRUE(report::warm_up_plots());  // what run::sweep does before the copies are made
  ASSERT_TRUE(draw_heatmaps(three_maps(), d / "one", 1));
  const auto got = draw_heatmaps(three_maps(), d / "three", 3);
  ASSERT_TRUE(got) << got.error().message;
  for (const char* f : {"map0.png", "map0.svg", "map1.png", "map1.svg", "map2.png", "map2.svg"}) {
    ASSERT_TRUE(std::filesystem::exists(d / "three" / f)) << f;
    EXPECT_EQ(test::slurp(d / "three" / f), test::slurp(d / "one" / f)) << f;
  }
}

TEST(SweepHelpers, ACopyThatFailsFailsTheDrawingWithTheErrorOneProcessGives) {
  if (!report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const test::TempDir d("sweep_forked_fails");
  auto maps = three_maps();
  maps[1].file_base = "no-such-dir/map1";  // map 1: the first copy's (k % 2 == 1)
  const auto serial = draw_heatmaps(maps, d.path(), 1);
  ASSERT_FALSE(serial);
  EXPECT_NE(serial.error().message.find("no-such-dir"), std::string::npos)
      << serial.error().message;
  const auto forked = draw_heatmaps(maps, d.path(), 2);
  ASSERT_FALSE(forked);
  EXPECT_EQ(forked.error().message, serial.error().message);
  EXPECT_EQ(forked.error().code, serial.error().code);
}

TEST(SweepRunJson, ARunSentAsJsonMakesTheSameRecords) {
  SweepRequest r = two_runs("unused");
  r.spec.schemes = {smoothing::Scheme::Mcs, smoothing::Scheme::Planned};  // a plan block too
  const auto jobs = sweep_jobs(r.spec);
  ASSERT_EQ(jobs.size(), 4u);
  std::vector<SweepRun> runs, back;
  for (const auto& job : {jobs[2], jobs[3]}) {
    auto got = run_sweep_job(r.spec, job);
    ASSERT_TRUE(got) << got.error().message;
    auto again = sweep_run_from_json(sweep_run_json(*got));
    ASSERT_TRUE(again) << again.error().message;
    EXPECT_EQ(again->feed, job.feed);
    EXPECT_EQ(again->scheme, job.scheme);
    EXPECT_EQ(again->summary.max_abs_error_mm, got->summary.max_abs_error_mm);
    EXPECT_EQ(again->summary.step_mm, got->summary.step_mm);
    EXPECT_EQ(again->loads.violations, got->loads.violations);
    EXPECT_EQ(again->loads.exceedances.size(), got->loads.exceedances.size());
    EXPECT_EQ(again->summary.plan.has_value(), job.scheme == 1);
    runs.push_back(*got);
    back.push_back(*again);
  }
  const auto a = sweep_table(r.spec, runs, r.labels, false, {});
  const auto b = sweep_table(r.spec, back, r.labels, false, {});
  ASSERT_TRUE(a && b);
  EXPECT_EQ(report::sweep_summary_json(*b), report::sweep_summary_json(*a));
  EXPECT_EQ(report::sweep_csv(*b), report::sweep_csv(*a));
}

TEST(SweepRunJson, NonFiniteNumbersAndBadTextAreHandled) {
  SweepRun run;
  run.summary.max_abs_error_t_s = std::nan("");
  run.loads.axis[0].limit_velocity = std::numeric_limits<double>::infinity();
  auto back = sweep_run_from_json(sweep_run_json(run));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_TRUE(std::isnan(back->summary.max_abs_error_t_s));
  EXPECT_EQ(back->loads.axis[0].limit_velocity, std::numeric_limits<double>::infinity());
  EXPECT_FALSE(sweep_run_from_json("{"));
  const auto no_summary = sweep_run_from_json(R"({"machine":0,"filter":0,"feed":0,"scheme":0})");
  ASSERT_FALSE(no_summary);
  EXPECT_NE(no_summary.error().message.find("reversal summary"), std::string::npos);
}

}  // namespace
}  // namespace rotsync::run
