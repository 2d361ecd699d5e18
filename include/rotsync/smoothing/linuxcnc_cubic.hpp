#pragma once
/// \file linuxcnc_cubic.hpp
/// LinuxCNC's per-joint cubic stage between trajectory cycles (src/emc/kinematics/cubic.c),
/// for a trajectory period equal to the servo period (LinuxCNC 2.9's default): each servo
/// cycle one planned (coarse) joint position enters a queue of four, and the joint command
/// is the cubic spline way point of the oldest three, (x[n-3] + 4 x[n-2] + x[n-1]) / 6: a
/// [1 4 1]/6 FIR filter with a delay of two cycles. The queue starts filled with the first
/// point (LinuxCNC drains it when coordinated motion starts).

#include <cstddef>

namespace rotsync::smoothing {

class LinuxcncCubic {
 public:
  /// Fill the queue with `x` (the joint at rest).
  void reset(double x) noexcept { x0_ = x1_ = x2_ = x3_ = x; }
  /// Add this cycle's coarse position; \return the joint command of this cycle.
  double push(double coarse) noexcept {
    x0_ = x1_;
    x1_ = x2_;
    x2_ = x3_;
    x3_ = coarse;
    return (x0_ + 4.0 * x1_ + x2_) / 6.0;
  }
  /// `push` of n coarse positions in turn, the commands into out[0..n) (the same arithmetic,
  /// vectorisable): the positions are buf[3..3 + n); buf[0..3) is overwritten with the queue.
  void push(double* buf, double* out, std::size_t n) noexcept {
    if (n == 0) return;
    buf[0] = x1_, buf[1] = x2_, buf[2] = x3_;
    for (std::size_t i = 0; i < n; ++i) out[i] = (buf[i] + 4.0 * buf[i + 1] + buf[i + 2]) / 6.0;
    x0_ = buf[n - 1], x1_ = buf[n], x2_ = buf[n + 1], x3_ = buf[n + 2];
  }

 private:
  double x0_ = 0.0, x1_ = 0.0, x2_ = 0.0, x3_ = 0.0;
};

}  // namespace rotsync::smoothing
