// Servo loops: ramp responses against the analytic first-order lag, steady following errors,
// and the classic circle test through acc/dec plus a position loop against the radial-error
// approximations (T1²/24 + T2²/2)·v²/r (linear acc/dec) and (T1² + T2²)·v²/(2r)
// (exponential acc/dec), T2 = 1/Kv.
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"
#include "rotsync/servo/servo.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync {
namespace {

TEST(Servo, PositionLoopFollowsARampWithTheFirstOrderLag) {
  // ẋ = Kv(c − x) + f v with c = v t: x = v t − (1 − f)(v/Kv)(1 − e^{−Kv t}).
  const double kv = 25.0, v = 80.0, dt = 0.001;
  for (double ff : {0.0, 0.6}) {
    servo::AxisServo a;
    a.kv_per_s = kv;
    a.velocity_ff = ff;
    servo::AxisLoop loop(a, dt);
    loop.reset(0.0);
    for (int k = 1; k <= 500; ++k) {
      const double t = k * dt;
      const double x = loop.step(v * t);
      EXPECT_NEAR(x, v * t - (1 - ff) * v / kv * (1 - std::exp(-kv * t)), 1e-10) << k;
    }
  }
}

TEST(Servo, VelocityLoopWithIntegralActionHasTheSameSteadyFollowingError) {
  // A PI velocity loop removes the velocity error in steady state, so the following error
  // on a ramp is (1 − f_v) v / Kv; with f_v = f_a = 1 it tends to zero.
  const double kv = 30.0, v = 100.0, dt = 0.001;
  servo::AxisServo a;
  a.kv_per_s = kv;
  a.velocity_loop = servo::VelocityLoop{400.0, 0.02, 0.0005};
  servo::AxisLoop loop(a, dt);
  loop.reset(0.0);
  double x = 0.0;
  const int n = 3000;
  for (int k = 1; k <= n; ++k) x = loop.step(v * k * dt);
  EXPECT_NEAR(v * n * dt - x, v / kv, 1e-6);

  a.velocity_ff = 1.0;
  a.accel_ff = 1.0;
  servo::AxisLoop ff(a, dt);
  ff.reset(0.0);
  for (int k = 1; k <= n; ++k) x = ff.step(v * k * dt);
  // Residual: the drive lag Td on the acceleration FF leaves a vanishing error on a ramp.
  EXPECT_NEAR(v * n * dt - x, 0.0, 1e-6);
}

TEST(Servo, ValidateNamesTheAxisAndTheRange) {
  servo::ServoConfig c;
  c.axes[4].kv_per_s = -1.0;
  auto r = servo::validate(c);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("R2"), std::string::npos);
  c.axes[4].kv_per_s = 30.0;
  c.axes[0].accel_ff = 0.5;  // needs a velocity loop
  EXPECT_FALSE(servo::validate(c));
}

/// A circle of radius r in the XY plane (rotary axes at 0), `laps` times, at feed v.
Path circle(double r, double v, int laps, int per_lap = 4000) {
  std::vector<PathPoint> pts;
  for (int i = 0; i <= laps * per_lap; ++i) {
    const double a = 2 * std::numbers::pi * i / per_lap;
    PathPoint p;
    p.tip = Vec3(r * std::cos(a), r * std::sin(a), 0.0);
    p.rotary = std::array<double, 2>{0.0, 0.0};
    p.feed_mm_s = v;
    pts.push_back(p);
  }
  return make_path(std::move(pts)).value_or_throw();
}

struct Radial {
  double cmd = 0.0, act = 0.0;
};

/// Mean radial shrinkage of the commanded and actual tips over the last lap.
Radial circle_radial_error(const smoothing::FilterConfig& f, double kv, double r, double v) {
  const int laps = 4;
  const Path p = circle(r, v, laps);
  SimConfig sim;
  sim.filter = f;
  sim.servo = servo::ServoConfig{};
  for (auto& a : sim.servo->axes) a.kv_per_s = kv;
  const double lap_s = 2 * std::numbers::pi * r / v;
  Radial out;
  int n = 0;
  auto st = simulate(p, kinematics::paper_machine(), sim, [&](const Sample& s) {
    if (s.t_s < (laps - 1) * lap_s || s.t_s > laps * lap_s - 0.01) return;
    out.cmd += r - std::hypot(s.tip.x(), s.tip.y());
    out.act += r - std::hypot(s.tip_act.x(), s.tip_act.y());
    ++n;
  });
  EXPECT_TRUE(st);
  out.cmd /= n;
  out.act /= n;
  return out;
}

TEST(Servo, CircleTestWithLinearAccDecAndPositionLoopMatchesTheClassicFormula) {
  const double r = 20.0, v = 50.0, T1 = 0.04, kv = 30.0, T2 = 1.0 / kv;  // ωT1 = 0.1
  const Radial e = circle_radial_error(smoothing::moving_average_chain({T1}, 0.001), kv, r, v);
  EXPECT_NEAR(e.cmd, T1 * T1 / 24 * v * v / r, 0.02 * T1 * T1 / 24 * v * v / r);
  const double approx = (T1 * T1 / 24 + T2 * T2 / 2) * v * v / r;
  EXPECT_NEAR(e.act, approx, 0.02 * approx);
  // Exact steady gain of the two: sinc(ωT1/2) / sqrt(1 + (ωT2)²).
  const double w = v / r, x = w * T1 / 2;
  EXPECT_NEAR(e.act, r * (1 - std::sin(x) / x / std::sqrt(1 + w * w * T2 * T2)), 2e-4 * approx);
}

TEST(Servo, CircleTestWithExponentialAccDecAndPositionLoopMatchesTheClassicFormula) {
  const double r = 20.0, v = 50.0, T1 = 0.02, kv = 40.0, T2 = 1.0 / kv;
  smoothing::FilterConfig f;
  f.stages = {{smoothing::StageKind::Exponential, T1}};
  const Radial e = circle_radial_error(f, kv, r, v);
  const double approx = (T1 * T1 + T2 * T2) * v * v / (2 * r);
  EXPECT_NEAR(e.act, approx, 0.02 * approx);
  const double w = v / r;
  EXPECT_NEAR(e.act, r * (1 - 1 / std::sqrt((1 + w * w * T1 * T1) * (1 + w * w * T2 * T2))),
              1e-3 * approx);
}

}  // namespace
}  // namespace rotsync
