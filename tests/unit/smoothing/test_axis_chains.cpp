// Per-axis chains: equal chains reproduce the shared chain; a linear/rotary mismatch under
// the WCS scheme rotates the table by ΔC = C(s*_rot) − C(s*_lin) away from where the linear
// axes expect it, which the simulation must show as e_X = X0 (cos ΔC − 1) − y sin ΔC.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync {
namespace {

std::vector<Sample> run(const SimConfig& sim, const testpiece::ReversalConfig& t) {
  const auto m = kinematics::paper_machine();
  const Path p = testpiece::reversal_path(t, m).value_or_throw();
  std::vector<Sample> out;
  auto st = simulate(p, m, analysis::reversal_sim_config(t, sim),
                     [&](const Sample& s) { out.push_back(s); });
  EXPECT_TRUE(st);
  return out;
}

TEST(AxisChains, EqualPerAxisChainsReproduceTheSharedChain) {
  const testpiece::ReversalConfig t;
  const auto other = smoothing::moving_average_chain({0.05, 0.02}, 0.001);
  for (auto scheme : {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs}) {
    SimConfig shared;
    shared.scheme = scheme;
    shared.filter = other;
    SimConfig per = shared;
    per.filter = smoothing::paper_filter();
    for (auto& a : per.axis_filter) a = other;
    const auto a = run(shared, t), b = run(per, t);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); k += 7) EXPECT_NEAR(a[k].error_mm, b[k].error_mm, 1e-9);
  }
}

TEST(AxisChains, RotaryChainMismatchUnderWcsRotatesTheTableByOmegaTimesTheDelayDifference) {
  const testpiece::ReversalConfig t;  // paper: F9180, X0 = 121.286, C 0 -> 45° -> 0
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Wcs;
  sim.filter = smoothing::moving_average_chain({0.1, 0.064}, 0.001);
  sim.axis_filter[4] = smoothing::moving_average_chain({0.1, 0.032}, 0.001);  // C
  sim.axis_filter[3] = sim.axis_filter[4];                                    // B
  const auto s = run(sim, t);
  // Mean delays: linear (99 + 63)/2 ms, rotary (99 + 31)/2 ms; the rotary axis leads.
  const double dmu = (81.0 - 65.0) * 1e-3;
  const double F = 9180.0 / 60.0;
  const double dc_ds = deg_to_rad(45.0) / (183.6 / 2);  // rad per mm of path
  const double dC = dc_ds * F * dmu;
  for (double tt : {0.25, 0.35, 0.45, 0.55}) {
    const Sample& x = s[static_cast<std::size_t>(std::lround(tt / 0.001))];
    const double y = -91.8 + F * (tt - 0.081);  // tip at the linear chain's s*
    const double expect = t.offset_mm * (std::cos(dC) - 1.0) - y * std::sin(dC);
    EXPECT_NEAR(x.error_mm, expect, 1e-6) << tt;
    EXPECT_GT(std::abs(x.error_mm), 0.3);  // far larger than the MCS plateau of the paper
  }
  // Matched chains under WCS: no contour error at all.
  sim.axis_filter = {};
  for (const Sample& x : run(sim, t)) EXPECT_NEAR(x.error_mm, 0.0, 1e-9);
}

TEST(AxisChains, WcsNeedsOneChainForTheLinearAxesAndOneForTheRotaryAxes) {
  SimConfig sim;
  sim.scheme = smoothing::Scheme::Wcs;
  sim.axis_filter[0] = smoothing::moving_average_chain({0.02}, 0.001);  // X only
  const testpiece::ReversalConfig t;
  const auto m = kinematics::paper_machine();
  auto st = simulate(testpiece::reversal_path(t, m).value_or_throw(), m, sim);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("WCS"), std::string::npos);
}

}  // namespace
}  // namespace rotsync
