// Simulator: the cycle-by-cycle `step` yields the very samples the offline `run` (and so
// `simulate`, checked against an independent pipeline in test_pipeline.cpp) hands to its
// sink, for every scheme and with a servo, and `run_blocks` hands over the same samples in
// blocks of at most 256 (the progress observer after each); the cycle count is known before
// the first cycle.
#include <gtest/gtest.h>

#include <span>
#include <string>
#include <vector>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/sim/simulator.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync {
namespace {

void expect_same(const Sample& a, const Sample& b, bool servo) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_EQ(a.t_s, b.t_s);
  EXPECT_EQ(a.s_ref_mm, b.s_ref_mm);
  EXPECT_EQ(a.ref.v, b.ref.v);
  EXPECT_EQ(a.cmd.v, b.cmd.v);
  EXPECT_EQ(a.tip, b.tip);
  EXPECT_EQ(a.error_mm, b.error_mm);
  EXPECT_EQ(a.distance_mm, b.distance_mm);
  EXPECT_EQ(a.near_segment, b.near_segment);
  if (servo) {
    EXPECT_EQ(a.act.v, b.act.v);
    EXPECT_EQ(a.error_act_mm, b.error_act_mm);
  }
}

void expect_step_equals_run(SimConfig sim, const std::string& what) {
  SCOPED_TRACE(what);
  const kinematics::Machine m = kinematics::paper_machine();
  testpiece::ReversalConfig t;
  t.blocks_per_half = 20;
  sim = analysis::reversal_sim_config(t, sim);
  const Path path = testpiece::reversal_path(t, m).value_or_throw();

  std::vector<Sample> sunk;
  auto offline = simulate(path, m, sim, [&](const Sample& s) { sunk.push_back(s); });
  ASSERT_TRUE(offline) << offline.error().message;

  auto stepper = Simulator::create(path, m, sim);
  ASSERT_TRUE(stepper) << stepper.error().message;
  const std::size_t predicted = stepper->cycle_count();
  std::vector<Sample> stepped;
  Sample s;
  for (;;) {
    auto more = stepper->step(s);
    ASSERT_TRUE(more) << more.error().message;
    if (!*more) break;
    stepped.push_back(s);
  }
  // The end stays the end.
  auto again = stepper->step(s);
  ASSERT_TRUE(again);
  EXPECT_FALSE(*again);

  // The block sink: consecutive blocks of 1..256 samples, each reported to the progress
  // observer after it is handed over.
  std::vector<Sample> blocked;
  std::size_t blocks = 0;
  SimConfig bsim = sim;
  bsim.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(done, blocked.size());
    EXPECT_EQ(total, predicted);
  };
  auto by_block = simulate_blocks(path, m, bsim, [&](std::span<const Sample> b) {
    EXPECT_GE(b.size(), 1u);
    EXPECT_LE(b.size(), 256u);
    ++blocks;
    blocked.insert(blocked.end(), b.begin(), b.end());
  });
  ASSERT_TRUE(by_block) << by_block.error().message;
  EXPECT_EQ(by_block->cycles, sunk.size());
  EXPECT_GE(blocks, (sunk.size() + 255) / 256);

  ASSERT_EQ(stepped.size(), sunk.size());
  ASSERT_EQ(blocked.size(), sunk.size());
  EXPECT_EQ(predicted, sunk.size());
  EXPECT_EQ(offline->cycles, sunk.size());
  const bool servo = sim.servo.has_value();
  for (std::size_t i = 0; i < sunk.size(); ++i) {
    expect_same(stepped[i], sunk[i], servo);
    expect_same(blocked[i], sunk[i], servo);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << "first difference at cycle " << i;
      return;
    }
  }
  const SimStats& st = stepper->stats();
  EXPECT_EQ(st.cycles, offline->cycles);
  EXPECT_EQ(st.max_abs_error_mm, offline->max_abs_error_mm);
  EXPECT_EQ(st.max_abs_error_t_s, offline->max_abs_error_t_s);
  EXPECT_EQ(st.motion_time_s, offline->motion_time_s);
  EXPECT_GT(st.max_abs_error_mm, sim.scheme == smoothing::Scheme::Mcs ? 0.1 : -1.0);
}

TEST(Simulator, StepYieldsTheSamplesOfRunMcs) {
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Mcs;
  expect_step_equals_run(sim, "mcs");
}

TEST(Simulator, StepYieldsTheSamplesOfRunWcs) {
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Wcs;
  expect_step_equals_run(sim, "wcs");
}

TEST(Simulator, StepYieldsTheSamplesOfRunPlanned) {
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Planned;
  expect_step_equals_run(sim, "planned");
}

TEST(Simulator, StepYieldsTheSamplesOfRunWithServo) {
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Mcs;
  servo::ServoConfig sv;
  for (auto& a : sv.axes) a.kv_per_s = 30.0;
  sim.servo = sv;
  expect_step_equals_run(sim, "mcs + servo");
}

TEST(Simulator, CreateRefusesWhatSimulateRefuses) {
  const kinematics::Machine m = kinematics::paper_machine();
  const Path path = testpiece::reversal_path(testpiece::ReversalConfig{}, m).value_or_throw();
  SimConfig sim;
  sim.max_cycles = 10.0;  // far fewer than the run needs
  auto s = Simulator::create(path, m, sim);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().field, "max_cycles");
}

}  // namespace
}  // namespace rotsync
