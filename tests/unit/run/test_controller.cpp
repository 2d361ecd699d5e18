// run::resolve_sim_config: the controller model as text, resolved for a machine. Expected
// values are the texts' own numbers (the chains and gains they spell out), the axis order of
// the machine's axis names, and the setting each refused text is reported under.
#include <gtest/gtest.h>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/run/controller.hpp"

using namespace rotsync;

namespace {

kinematics::Machine paper() { return *kinematics::builtin_machine("paper-bc"); }

}  // namespace

TEST(RunController, AxisChainsAndServosLandOnTheAxesTheyName) {
  run::ControllerSpec spec;
  spec.accdec = "fir:0.05+exp:0.01";
  spec.axis_accdec = {"C=exp:0.03", "linear=bell:0.02"};
  spec.servo = "kv=30,ff=0.9";
  spec.axis_servo = {"B=kv=20"};
  auto sim = run::resolve_sim_config(spec, paper());  // axes X Y Z B C
  ASSERT_TRUE(sim) << sim.error().message;
  ASSERT_EQ(sim->filter.stages.size(), 2u);
  EXPECT_EQ(sim->filter.stages[1].kind, smoothing::StageKind::Exponential);
  EXPECT_DOUBLE_EQ(sim->filter.stages[1].time_constant_s, 0.01);
  ASSERT_TRUE(sim->axis_filter[4]);
  EXPECT_EQ(sim->axis_filter[4]->stages.at(0).kind, smoothing::StageKind::Exponential);
  EXPECT_DOUBLE_EQ(sim->axis_filter[4]->stages.at(0).time_constant_s, 0.03);
  for (std::size_t i : {0, 1, 2}) {
    ASSERT_TRUE(sim->axis_filter[i]);
    EXPECT_EQ(sim->axis_filter[i]->stages.at(0).kind, smoothing::StageKind::Bell);
  }
  EXPECT_FALSE(sim->axis_filter[3]);
  ASSERT_TRUE(sim->servo);
  EXPECT_DOUBLE_EQ(sim->servo->axes[3].kv_per_s, 20.0);    // B overridden
  EXPECT_DOUBLE_EQ(sim->servo->axes[3].velocity_ff, 0.9);  // the rest of the shared servo
  EXPECT_DOUBLE_EQ(sim->servo->axes[4].kv_per_s, 30.0);
  EXPECT_EQ(run::describe(spec),
            "fir:0.05+exp:0.01; C=exp:0.03; linear=bell:0.02; servo kv=30,ff=0.9; servo B=kv=20");
}

TEST(RunController, EachRefusedTextNamesItsSetting) {
  auto field_of = [](run::ControllerSpec spec) {
    auto sim = run::resolve_sim_config(spec, paper());
    return sim ? std::string("(accepted)") : sim.error().field;
  };
  run::ControllerSpec s;
  EXPECT_EQ(field_of(s), "(accepted)");
  s.accdec = "zz:1";
  EXPECT_EQ(field_of(s), "accdec");
  s = {};
  s.fir_s = {20.0};
  EXPECT_EQ(field_of(s), "fir_s");
  s = {};
  s.cycle_s = 0.5;
  EXPECT_EQ(field_of(s), "cycle_s");
  s = {};
  s.axis_accdec = {"C=exp:0.03", "B=exp:0"};  // the second entry's text
  EXPECT_EQ(field_of(s), "axis_accdec[1]");
  s.axis_accdec = {"Q=exp:0.03"};  // an axis the machine has not
  EXPECT_EQ(field_of(s), "axis_accdec");
  s = {};
  s.servo = "kv=0";
  EXPECT_EQ(field_of(s), "servo");
  s = {};
  s.axis_servo = {"C=zz=1"};
  EXPECT_EQ(field_of(s), "axis_servo[0]");
  s = {};
  s.tolerance_mm = 20;
  EXPECT_EQ(field_of(s), "tolerance_mm");
  s = {};
  s.rotary_tolerance_deg = 12;
  EXPECT_EQ(field_of(s), "rotary_tolerance_deg");
  s.rotary_tolerance_deg = 11.46;  // the stated maximum of [0, 0.2] rad is accepted
  EXPECT_EQ(field_of(s), "(accepted)");
  s = {};
  s.max_cycles = 0;
  EXPECT_EQ(field_of(s), "max_cycles");
}
