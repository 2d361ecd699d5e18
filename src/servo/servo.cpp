#include "rotsync/servo/servo.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace rotsync::servo {
namespace {

constexpr const char* k_axis_label[5] = {"axis 1 (X)", "axis 2 (Y)", "axis 3 (Z)",
                                         "axis 4 (R1)", "axis 5 (R2)"};

bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

Result<void> validate(const ServoConfig& cfg) {
  for (std::size_t i = 0; i < 5; ++i) {
    const AxisServo& a = cfg.axes[i];
    const char* ax = k_axis_label[i];
    if (!in(a.kv_per_s, 1e-2, 1e4)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("servo {}: kv must be in [0.01, 1e4] 1/s (got {})", ax, a.kv_per_s));
    }
    if (!in(a.velocity_ff, 0.0, 1.0)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("servo {}: ff must be in [0, 1] (got {})", ax, a.velocity_ff));
    }
    if (!in(a.accel_ff, 0.0, 1.0)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("servo {}: aff must be in [0, 1] (got {})", ax, a.accel_ff));
    }
    if (a.accel_ff > 0.0 && !a.velocity_loop) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("servo {}: aff (acceleration feedforward) needs a velocity loop "
                              "(give kp=...)",
                              ax));
    }
    if (a.velocity_loop) {
      const VelocityLoop& v = *a.velocity_loop;
      if (!in(v.kp_per_s, 1e-2, 1e5)) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("servo {}: kp must be in [0.01, 1e5] 1/s (got {})", ax, v.kp_per_s));
      }
      if (!in(v.ti_s, 1e-5, 10.0)) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("servo {}: ti must be in [1e-5, 10] s (got {})", ax, v.ti_s));
      }
      if (!in(v.drive_s, 1e-6, 1.0)) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("servo {}: td must be in [1e-6, 1] s (got {})", ax, v.drive_s));
      }
    }
  }
  return {};
}

double settle_time_s(const ServoConfig& cfg) {
  double t = 0.0;
  for (const AxisServo& a : cfg.axes) {
    double ta = 14.0 / a.kv_per_s;
    if (a.velocity_loop) ta += 14.0 * a.velocity_loop->ti_s;
    t = std::max(t, ta);
  }
  return t;
}

double max_lag_s(const ServoConfig& cfg) {
  double t = 0.0;
  for (const AxisServo& a : cfg.axes) t = std::max(t, (1.0 - a.velocity_ff) / a.kv_per_s);
  return t;
}

AxisLoop::AxisLoop(const AxisServo& cfg, double cycle_s) : cfg_(cfg), dt_(cycle_s) {
  alpha_ = std::exp(-cfg_.kv_per_s * dt_);
  if (cfg_.velocity_loop) {
    const VelocityLoop& v = *cfg_.velocity_loop;
    const double fastest =
        std::min({v.drive_s, 1.0 / v.kp_per_s, v.ti_s, 1.0 / cfg_.kv_per_s});
    substeps_ = std::max(1, static_cast<int>(std::ceil(dt_ / (0.1 * fastest))));
  }
}

void AxisLoop::reset(double p) {
  c_prev_ = p;
  v_prev_ = 0.0;
  e_ = 0.0;
  x_ = p;
  w_ = q_ = z_ = 0.0;
}

void AxisLoop::derivatives(const double* s, double c, double v, double ac, double* ds) const {
  // s = [x, w, q, z]
  const VelocityLoop& vl = *cfg_.velocity_loop;
  const double vref = cfg_.kv_per_s * (c - s[0]) + cfg_.velocity_ff * v;
  const double ev = vref - s[1];
  const double u = vl.kp_per_s * (ev + s[3] / vl.ti_s) + cfg_.accel_ff * ac;
  ds[0] = s[1];
  ds[1] = s[2];
  ds[2] = (u - s[2]) / vl.drive_s;
  ds[3] = ev;
}

double AxisLoop::step(double c) {
  const double v = (c - c_prev_) / dt_;
  if (!cfg_.velocity_loop) {
    e_ = alpha_ * e_ + (1.0 - cfg_.velocity_ff) * v * (1.0 - alpha_) / cfg_.kv_per_s;
    c_prev_ = c;
    v_prev_ = v;
    return c - e_;
  }
  const double ac = (v - v_prev_) / dt_;
  const double h = dt_ / substeps_;
  double s[4] = {x_, w_, q_, z_};
  for (int i = 0; i < substeps_; ++i) {
    const double t0 = i * h;
    const double c0 = c_prev_ + v * t0, cm = c0 + v * 0.5 * h, c1 = c0 + v * h;
    double k1[4], k2[4], k3[4], k4[4], tmp[4];
    derivatives(s, c0, v, ac, k1);
    for (int j = 0; j < 4; ++j) tmp[j] = s[j] + 0.5 * h * k1[j];
    derivatives(tmp, cm, v, ac, k2);
    for (int j = 0; j < 4; ++j) tmp[j] = s[j] + 0.5 * h * k2[j];
    derivatives(tmp, cm, v, ac, k3);
    for (int j = 0; j < 4; ++j) tmp[j] = s[j] + h * k3[j];
    derivatives(tmp, c1, v, ac, k4);
    for (int j = 0; j < 4; ++j) s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
  }
  x_ = s[0], w_ = s[1], q_ = s[2], z_ = s[3];
  c_prev_ = c;
  v_prev_ = v;
  return x_;
}

ServoBank::ServoBank(const ServoConfig& cfg, double dt)
    : loops_{AxisLoop(cfg.axes[0], dt), AxisLoop(cfg.axes[1], dt), AxisLoop(cfg.axes[2], dt),
             AxisLoop(cfg.axes[3], dt), AxisLoop(cfg.axes[4], dt)} {}

void ServoBank::reset(const Axes5& p) {
  for (std::size_t i = 0; i < 5; ++i) loops_[i].reset(p[i]);
}

Axes5 ServoBank::step(const Axes5& c) {
  Axes5 a;
  for (std::size_t i = 0; i < 5; ++i) a[i] = loops_[i].step(c[i]);
  return a;
}

}  // namespace rotsync::servo
