#pragma once
/// \file servo.hpp
/// Servo loops per machine axis, after the acc/dec filters: the command of each cycle
/// becomes an actual axis position (docs/math/accdec-families.md, "Servo loops").
///
/// Per axis, with command c(t) linear between cycles (velocity v = ċ, acceleration a_c):
/// - position loop with gain Kv (1/s) and velocity feedforward f_v:
///     v_ref = Kv (c − x) + f_v v
/// - without a velocity loop the axis follows v_ref ideally (ẋ = v_ref): a first-order lag
///   of T = 1/Kv for f_v = 0, following error (1 − f_v) v / Kv on a ramp. It is integrated
///   exactly: e_k = α e_{k−1} + (1 − f_v) v (1 − α)/Kv, α = e^{−Kv Δt}.
/// - with a PI velocity loop (gain Kp 1/s, integral time Ti s) and a first-order drive of
///   time constant Td (s) acting on the acceleration (unit inertia), plus acceleration
///   feedforward f_a:
///     u = Kp (e_v + ∫e_v / Ti) + f_a a_c,  e_v = v_ref − ẋ,  Td q̇ = u − q,  ẍ = q,
///   integrated by RK4 with sub-steps of at most a tenth of the fastest time constant.

#include <array>
#include <optional>

#include "rotsync/error.hpp"
#include "rotsync/types.hpp"

namespace rotsync::servo {

/// PI velocity loop with a first-order drive.
struct VelocityLoop {
  double kp_per_s = 600.0;  ///< proportional gain Kp, 1/s (velocity-loop bandwidth)
  double ti_s = 0.01;       ///< integral time Ti, s
  double drive_s = 0.0005;  ///< drive (current loop) time constant Td, s
};

/// Servo of one axis.
struct AxisServo {
  double kv_per_s = 30.0;    ///< position loop gain Kv, 1/s
  double velocity_ff = 0.0;  ///< velocity feedforward f_v in [0, 1]
  double accel_ff = 0.0;     ///< acceleration feedforward f_a in [0, 1] (needs a velocity loop)
  std::optional<VelocityLoop> velocity_loop;  ///< none: ideal velocity loop
};

/// Servos of the five axes [X, Y, Z, R1, R2].
struct ServoConfig {
  std::array<AxisServo, 5> axes{};
};

/// Check: Kv in [0.01, 1e4] 1/s, f_v and f_a in [0, 1], f_a > 0 only with a velocity loop,
/// Kp in [0.01, 1e5] 1/s, Ti in [1e-5, 10] s, Td in [1e-6, 1] s (no denormals: the settle
/// time and the discretisation stay finite). Errors name the axis and the value.
[[nodiscard]] Result<void> validate(const ServoConfig& cfg);

/// Time after which the loops' transients have decayed (used to extend the standstill and
/// to start the steady windows of the actual positions): 14/Kv (e^{-14} ≈ 1e-6) of the
/// slowest axis, plus 14 Ti if a velocity loop is present.
[[nodiscard]] double settle_time_s(const ServoConfig& cfg);

/// Mean delay of the actual position behind the command on a ramp, s: (1 − f_v)/Kv of the
/// slowest axis (the following error is this times the velocity).
[[nodiscard]] double max_lag_s(const ServoConfig& cfg);

/// Streaming servo of one axis at a fixed cycle.
class AxisLoop {
 public:
  AxisLoop(const AxisServo& cfg, double cycle_s);
  /// Standstill at `position`.
  void reset(double position);
  /// One cycle: the command at the end of the cycle; returns the actual position then.
  double step(double command);

 private:
  void derivatives(const double* s, double c, double v, double ac, double* ds) const;
  AxisServo cfg_;
  double dt_;
  double alpha_ = 0.0;  ///< e^{−Kv Δt} (ideal velocity loop)
  int substeps_ = 1;
  double c_prev_ = 0.0, v_prev_ = 0.0;
  double e_ = 0.0;                       ///< following error (ideal velocity loop)
  double x_ = 0.0, w_ = 0.0, q_ = 0.0, z_ = 0.0;  ///< position, velocity, acceleration, ∫e_v
};

/// The five axes' loops.
class ServoBank {
 public:
  ServoBank(const ServoConfig& cfg, double cycle_s);
  void reset(const Axes5& position);
  [[nodiscard]] Axes5 step(const Axes5& command);

 private:
  std::array<AxisLoop, 5> loops_;
};

}  // namespace rotsync::servo
