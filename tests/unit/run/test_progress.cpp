// ProgressMeter: the remaining time against a synthetic clock (closed form t·(1−f)/f), shown
// only for runs predicted long, throttled, and never decreasing when runs report from two
// threads (a real sweep on two threads).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/run/parallel.hpp"
#include "rotsync/run/progress.hpp"
#include "rotsync/run/sweep.hpp"

namespace rotsync::run {
namespace {

struct Recorder final : ProgressObserver {
  std::vector<ProgressState> updates;
  std::vector<ProgressState> finishes;
  void update(const ProgressState& s) override { updates.push_back(s); }
  void finish(const ProgressState& s) override { finishes.push_back(s); }
};

TEST(Progress, RemainingTimeIsElapsedTimesRemainingOverDone) {
  EXPECT_FALSE(estimate_remaining_s(3.0, 0.0));
  EXPECT_DOUBLE_EQ(*estimate_remaining_s(10.0, 0.25), 30.0);
  EXPECT_DOUBLE_EQ(*estimate_remaining_s(10.0, 1.0), 0.0);
  EXPECT_FALSE(estimate_remaining_s(-1.0, 0.5));
}

TEST(Progress, EtaOnASyntheticClockAndWeightedRuns) {
  double t = 100.0;  // the clock's origin is arbitrary: the meter measures from its creation
  Recorder rec;
  ProgressOptions po;
  po.clock = [&] { return t; };
  po.interval_s = 0.0;
  // Runs 0, 1 weigh 1 each, run 2 weighs 2: 20 s of work at 0.1 of the whole per second.
  ProgressMeter meter({1.0, 1.0, 2.0}, &rec, po);
  t += 1.0;
  meter.update(0, 40, 100);  // 0.4 of run 0 = 0.1 of the whole after 1 s: predicted 10 s
  ASSERT_EQ(rec.updates.size(), 1u);
  EXPECT_DOUBLE_EQ(rec.updates[0].fraction, 0.1);
  EXPECT_DOUBLE_EQ(rec.updates[0].elapsed_s, 1.0);
  EXPECT_NEAR(*rec.updates[0].eta_s, 9.0, 1e-12);
  t += 4.0;
  meter.run_done(0);
  meter.update(2, 100, 200);  // (1 + 1) / 4
  ASSERT_EQ(rec.updates.size(), 3u);
  EXPECT_DOUBLE_EQ(rec.updates[2].fraction, 0.5);
  EXPECT_EQ(rec.updates[2].runs_done, 1u);
  EXPECT_EQ(rec.updates[2].runs, 3u);
  EXPECT_NEAR(*rec.updates[2].eta_s, 5.0, 1e-12);  // 5 s · 0.5 / 0.5
  meter.update(2, 50, 200);  // a second simulation of run 2 starting over: no step back
  EXPECT_DOUBLE_EQ(rec.updates.back().fraction, 0.5);
  meter.run_done(1);
  meter.run_done(2);
  meter.finish();
  meter.finish();  // once only
  ASSERT_EQ(rec.finishes.size(), 1u);
  EXPECT_DOUBLE_EQ(rec.finishes[0].fraction, 1.0);
  EXPECT_EQ(rec.finishes[0].runs_done, 3u);
  EXPECT_DOUBLE_EQ(*rec.finishes[0].eta_s, 0.0);
}

TEST(Progress, ShortRunsShowNothingAndUpdatesAreThrottled) {
  double t = 0.0;
  Recorder quick;
  ProgressOptions po;
  po.clock = [&] { return t; };
  {
    ProgressMeter meter({1.0}, &quick, po);
    for (int i = 1; i <= 100; ++i) {  // 1 s in all: below the 2 s threshold
      t += 0.01;
      meter.update(0, static_cast<std::size_t>(i), 100);
    }
    meter.finish();
    EXPECT_FALSE(meter.shown());
  }
  EXPECT_TRUE(quick.updates.empty());
  EXPECT_TRUE(quick.finishes.empty());

  Recorder slow;  // 10 s in all, 1000 reports: shown after the 0.5 s warm-up, 4 per second
  t = 0.0;
  ProgressMeter meter({1.0}, &slow, po);
  for (int i = 1; i <= 1000; ++i) {
    t += 0.01;
    meter.update(0, static_cast<std::size_t>(i), 1000);
  }
  meter.finish();
  EXPECT_TRUE(meter.shown());
  EXPECT_GE(slow.updates.size(), 30u);
  EXPECT_LE(slow.updates.size(), 41u);  // (10 − 0.5) s / 0.25 s + 1
  EXPECT_GE(slow.updates.front().elapsed_s, 0.5 - 1e-9);
  ASSERT_EQ(slow.finishes.size(), 1u);

  Recorder none;  // a weight of 0 everywhere counts the runs alike; a NaN weight counts 0
  po.show_after_s = 0.0;
  ProgressMeter alike({0.0, 0.0}, &none, po);
  alike.run_done(1);
  EXPECT_DOUBLE_EQ(alike.state().fraction, 0.5);
  ProgressMeter nan_w({std::nan(""), 1.0}, &none, po);
  nan_w.run_done(0);
  EXPECT_DOUBLE_EQ(nan_w.state().fraction, 0.0);
}

TEST(Progress, NeverDecreasesOverASweepOnTwoThreads) {
  SweepSpec spec;
  spec.machines = {kinematics::paper_machine()};
  spec.filters = {smoothing::paper_filter()};
  spec.schemes = {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs};
  spec.tests.resize(1);
  for (double f : {6000.0, 9180.0, 12000.0}) {
    testpiece::ReversalConfig t;
    t.feed_mm_min = f;
    spec.tests[0].push_back(t);
  }
  spec.threads = 2;
  const std::vector<double> w = sweep_weights(spec);
  ASSERT_EQ(w.size(), 6u);
  EXPECT_NEAR(w[0], 183.6 / 100.0, 1e-12);  // motion time of F6000: 183.6 mm at 100 mm/s
  Recorder rec;
  ProgressOptions po;
  po.show_after_s = 0.0;
  po.interval_s = 0.0;  // every report reaches the observer
  ProgressMeter meter(w, &rec, po);
  auto runs = run_sweep(spec, &meter);
  meter.finish();
  ASSERT_TRUE(runs) << runs.error().message;
  ASSERT_GT(rec.updates.size(), 30u);  // every 256 cycles of six runs of 0.9 .. 1.8 s motion
  for (std::size_t i = 1; i < rec.updates.size(); ++i) {
    EXPECT_GE(rec.updates[i].fraction, rec.updates[i - 1].fraction) << i;
    EXPECT_GE(rec.updates[i].runs_done, rec.updates[i - 1].runs_done) << i;
    EXPECT_GE(rec.updates[i].elapsed_s, rec.updates[i - 1].elapsed_s) << i;
  }
  ASSERT_EQ(rec.finishes.size(), 1u);
  EXPECT_DOUBLE_EQ(rec.finishes[0].fraction, 1.0);
  EXPECT_EQ(rec.finishes[0].runs_done, 6u);
}

}  // namespace
}  // namespace rotsync::run
