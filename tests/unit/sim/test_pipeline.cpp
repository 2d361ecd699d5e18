// The blocked simulation (structure-of-arrays blocks, vectorised trig, prepared machine
// model, block filters, hinted closest-point search) against the pipeline written out cycle
// by cycle from independent pieces: the interpolator, `evaluate`, the machine.hpp
// kinematics with per-call sin/cos, the filter as a direct convolution with its kernel, and
// a closest point over every segment of the path.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/interp/interpolator.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync {
namespace {

/// Nearest point of the whole polyline to p (every segment).
Vec3 nearest(const Path& path, const Vec3& p) {
  Vec3 best = path.points.front().tip;
  for (std::size_t k = 1; k < path.size(); ++k) {
    const Vec3 a = path.points[k - 1].tip, ab = path.points[k].tip - a;
    const double u = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    if ((p - (a + u * ab)).norm() < (p - best).norm()) best = a + u * ab;
  }
  return best;
}

/// Axes of the pose at path length s (programmed angles: linear axes by machine.hpp).
Axes5 axes_at(const Path& path, const kinematics::Machine& m, double s) {
  std::size_t hint = 1;
  const PathSample ps = evaluate(path, s, hint);
  const auto& r = *ps.rotary;
  const Vec3 lin = kinematics::linear_for(m, ps.tip, r[0], r[1]);
  return Axes5{{lin.x(), lin.y(), lin.z(), r[0], r[1]}};
}

/// Σ_k h_k x[i-k], with x before the start held at x[0] (the standstill).
double convolve(const std::vector<double>& h, const std::vector<double>& x, std::size_t i) {
  double y = 0.0;
  for (std::size_t k = 0; k < h.size(); ++k) y += h[k] * x[i >= k ? i - k : 0];
  return y;
}

void expect_agrees(const testpiece::ReversalConfig& t, const kinematics::Machine& m,
                   smoothing::Scheme scheme, const std::string& what) {
  SimConfig sim = analysis::reversal_sim_config(t, {});
  sim.scheme = scheme;
  sim.filter = smoothing::moving_average_chain({0.03, 0.011}, 0.001);
  const Path path = testpiece::reversal_path(t, m).value_or_throw();
  std::vector<Sample> got;
  auto st = simulate(path, m, sim, [&](const Sample& s) { got.push_back(s); });
  ASSERT_TRUE(st) << what << ": " << st.error().message;

  // The interpolator as simulate configures it: standstill for the filters' span + 2 cycles.
  const int span = smoothing::span_cycles(sim.filter);
  interp::Interpolator ip(path, {0.001, (span + 2) * 0.001, (span + 1) * 0.001});
  std::vector<interp::RefSample> ref;
  for (interp::RefSample r; ip.next(r);) ref.push_back(r);
  ASSERT_EQ(got.size(), ref.size()) << what;
  ASSERT_GT(ref.size(), 1000u) << what;  // several blocks of cycles
  std::vector<double> s(ref.size());
  std::vector<std::vector<double>> axis(5, std::vector<double>(ref.size()));
  for (std::size_t i = 0; i < ref.size(); ++i) {
    s[i] = ref[i].s_mm;
    const Axes5 a = axes_at(path, m, s[i]);
    for (std::size_t k = 0; k < 5; ++k) axis[k][i] = a[k];
  }
  const std::vector<double> h = smoothing::kernel(sim.filter);
  double max_abs = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const Sample& g = got[i];
    Axes5 cmd;
    if (scheme == smoothing::Scheme::Mcs) {
      for (std::size_t k = 0; k < 5; ++k) cmd.v[k] = convolve(h, axis[k], i);
    } else {
      cmd = axes_at(path, m, convolve(h, s, i));
    }
    const Vec3 tip = kinematics::forward_tip(m, cmd);
    const double error = (tip - nearest(path, tip)).dot(*sim.error_dir);
    ASSERT_EQ(g.index, i);
    EXPECT_DOUBLE_EQ(g.t_s, ref[i].t_s);
    EXPECT_DOUBLE_EQ(g.s_ref_mm, s[i]);
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_NEAR(g.ref[k], axis[k][i], 1e-9) << what << " ref axis " << k << " cycle " << i;
      EXPECT_NEAR(g.cmd[k], cmd[k], 1e-9) << what << " cmd axis " << k << " cycle " << i;
    }
    EXPECT_LT((g.tip - tip).norm(), 1e-9) << what << " cycle " << i;
    EXPECT_NEAR(g.error_mm, error, 1e-9) << what << " cycle " << i;
    EXPECT_NEAR(g.distance_mm, std::abs(error), 1e-9) << what << " cycle " << i;
    max_abs = std::max(max_abs, std::abs(error));
    if (::testing::Test::HasFailure()) return;  // one cycle's report is enough
  }
  EXPECT_NEAR(st->max_abs_error_mm, max_abs, 1e-9) << what;
}

TEST(Pipeline, BlockedSimulationAgreesWithThePerCycleComputation) {
  testpiece::ReversalConfig t;
  t.length_mm = 60.0;  // 60 mm at 3000 mm/min: 1.2 s of motion, ~1.25 s in all
  t.feed_mm_min = 3000.0;
  t.blocks_per_half = 3;
  const kinematics::Machine paper = kinematics::paper_machine();
  const kinematics::Machine offsets =
      kinematics::builtin_machine("linuxcnc-xyzbc-trt").value_or_throw();
  for (auto scheme : {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs}) {
    const std::string sch = scheme == smoothing::Scheme::Mcs ? "mcs" : "wcs";
    expect_agrees(t, paper, scheme, "C, paper machine, " + sch);
    expect_agrees(t, offsets, scheme, "C, rotation point and offsets, " + sch);
    testpiece::ReversalConfig tb = t;
    tb.axis = 'B';  // the tool tilts: both rotary axes' kinematics
    tb.peak_deg = 30.0;
    expect_agrees(tb, paper, scheme, "B, paper machine, " + sch);
  }
}

}  // namespace
}  // namespace rotsync
