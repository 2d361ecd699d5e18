#pragma once
/// \file feed_profile.hpp
/// Acc/dec before interpolation: an S-curve feed profile along the path parameter s
/// (docs/math/accdec-families.md, "Before interpolation"). A ReferenceGenerator.
///
/// 1. Per segment a speed limit: the programmed feed, and for every axis j with a velocity
///    limit v_j, v ≤ v_j / |Δq_j/Δs| (Δq_j the axis travel of the segment, from the axes at
///    its ends). Likewise an acceleration limit min(A, a_j / |Δq_j/Δs|).
/// 2. Junction speeds min of the adjacent limits, zero at the start and end, and at a corner
///    where axis j's dq_j/ds changes by Δ (e.g. a rotary reversal) at most a_j Δt / |Δ|
///    (the axis velocity jumps there within one cycle; smoothing s cannot round a kink of
///    the path in the axes); a backward and
///    a forward pass make them reachable (v² changes by at most 2 a L over a segment), then
///    each segment is a trapezoid: accelerate at its limit, cruise, decelerate.
/// 3. Jerk: the planned s(t) is passed through a moving average of T_j = A / J. This turns
///    every acceleration step of height A into a ramp of slope A/T_j = J (an immediate
///    reversal from +A to −A gives 2J), never raises |acceleration| or speed above their
///    maxima over the window, and keeps the tool exactly on the path (it acts on s).
/// Limits: curvature (centripetal) terms of the axes within a segment are not included, and
/// near a downward step of the speed limit the averaging lets the speed exceed the lower
/// limit by at most A·T_j/8 during T_j/2.

#include <cstddef>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/interp/moving_average.hpp"
#include "rotsync/interp/reference.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"

namespace rotsync::interp {

/// Settings of acc/dec before interpolation.
struct FeedProfileConfig {
  double accel_mm_s2 = 2000.0;  ///< A: path acceleration limit, mm/s²
  double jerk_mm_s3 = 50000.0;  ///< J: path jerk limit, mm/s³
  bool axis_limits = true;      ///< also respect the machine's axis velocity/accel limits
};

/// Check: A in (0, 1e8] mm/s², J in (0, 1e12] mm/s³, A/J <= 10 s.
[[nodiscard]] Result<void> validate(const FeedProfileConfig& cfg);

/// The planned profile, sampled at the cycle like interp::Interpolator.
class FeedProfile final : public ReferenceGenerator {
 public:
  /// Plan for a path on a machine. Fails if a segment's axes cannot be computed (IK). An
  /// inner point marked `exact_stop` or with a dwell ends its segment at rest: speed 0
  /// there, then the planned s stands for the jerk window T_j (so that the averaged motion
  /// arrives at rest at the point), the dwell and, at an exact stop, `exact_stop_s` (the
  /// settling of the filters after it), in [0, 1e6] s. A block between two such points is a
  /// rest-to-rest move: its trapezoid's time (L/v + v/a if it reaches v, else 2 sqrt(L/a))
  /// plus T_j.
  [[nodiscard]] static Result<FeedProfile> plan(const Path& path, const kinematics::Machine& m,
                                                const FeedProfileConfig& cfg, double cycle_s,
                                                double settle_s, double exact_stop_s = 0.0);
  /// Duration of the planned motion plus the jerk filter's span, s.
  [[nodiscard]] double motion_time_s() const noexcept override { return t_end_ + tj_s_; }
  [[nodiscard]] std::size_t cycle_count() const noexcept override { return count_; }
  /// Speed limit of each segment (index of its arriving point), mm/s.
  [[nodiscard]] const std::vector<double>& speed_limits() const noexcept { return v_lim_; }
  /// Planned speed at each path point (0 at the ends), mm/s.
  [[nodiscard]] const std::vector<double>& junction_speeds() const noexcept { return v_junction_; }
  /// Next cycle, as Interpolator::next.
  bool next(RefSample& out) override;

 private:
  struct Seg {
    double s0, len, t0, v0, vc, v1, a, ta, tc, td, th;  ///< th: standstill at the end
  };
  [[nodiscard]] double s_planned(double t);
  std::vector<Seg> seg_;
  std::vector<double> v_lim_, v_junction_;
  double t_end_ = 0.0, tj_s_ = 0.0, dt_ = 0.001, length_ = 0.0;
  std::size_t count_ = 0, index_ = 0, cur_ = 0;
  MovingAverage jerk_;  ///< the jerk stage: moving average of A/J (at least one cycle)
};

}  // namespace rotsync::interp
