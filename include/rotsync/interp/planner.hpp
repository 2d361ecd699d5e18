#pragma once
/// \file planner.hpp
/// The planned scheme's reference generator (docs/math/planner.md): the programmed path is
/// blended at its kinks within a tip tolerance and a rotary (orientation) tolerance, then the
/// feed along it is planned under every axis's velocity, acceleration and jerk limits.
///
/// 1. Blending (BlendedPath). Each channel of the path as a function of the programmed path
///    length σ (the tip, the programmed rotary angles or the tool vector's components) is
///    piecewise linear with a slope change Δ at each vertex. Around vertex i it is replaced
///    by its average under a triangular kernel of half-width a_i, which in closed form is
///      c(σ) = c_prog(σ) + Δ_i·(a_i − |σ − σ_i|)³ / (6 a_i²)  for |σ − σ_i| < a_i.
///    The result is C² (its third derivative is bounded), equals the programmed path outside
///    the windows, and deviates most at the vertex, by |Δ_i|·a_i/6. So a_i = 6·tol/|Δ_i|,
///    capped at half of each adjacent segment. A tolerance of 0 keeps the exact path. Tip
///    and orientation are blended with their own widths: a path whose tip is a straight line
///    keeps its tip exactly on the line while the rotary kink is rounded.
/// 2. Feed planning on a grid in σ (nodes at every vertex, denser in the blends; programmed
///    angles: coarser in the middle of a segment, see docs/math/planner.md): the axes
///    q(σ) at the nodes (IK as the pipeline does it), q', q'', q''' by finite differences
///    (q''' within each smooth piece); a velocity limit curve from the feed, v_j/|q'_j|, the
///    acceleration polytope |q'_j u + q''_j x| <= min(A_j, J_j T) (x = σ̇², u = σ̈), the jerk
///    under the jerk stage linearised, |u| <= (J_j − |q'''_j| x^{3/2})/(|q'_j|/T + 3|q''_j|√x)
///    by its tangent at the limit curve, J_j/|q'''_j| and, at an exact kink with a slope
///    jump Δ_j, σ̇ <= min(A_j Δt, J_j Δt²)/Δ_j (the axis velocity jumps within one cycle);
///    then the backward (controllable sets) and forward (greedy) passes of TOPP-RA.
/// 3. Jerk: the planned σ(t) is averaged over a window T (whole cycles): every path
///    acceleration step becomes a ramp within the jerk limit, the speed never exceeds the
///    speeds it averages, and the tool stays on the blended path. The velocity limit curve
///    is eroded by T·σ̇ so that the average stays below it. T is the fastest plan's of 1,
///    0.55 and 0.35 times max_j A_j/J_j (shorter windows ramp faster at a lower
///    acceleration). On the exact reversal path the result is within 1.7 % of independent
///    feasible jerk-limited motions (docs/math/planner.md §3); no general bound is proven.
/// 4. Verification: the plan is sampled at the cycle, the axes' backward finite differences
///    (as analysis::AxisLoadAccumulator) are compared with the limits; where one is exceeded
///    the limit curve is lowered locally and the plan repeated (at most `max_repairs` times).
/// Memory is O(nodes) = O(segments + length/grid), for programmed angles
/// O(segments + length/(64 grid) + turn/0.2°).

#include <array>
#include <cstddef>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/interp/moving_average.hpp"
#include "rotsync/interp/reference.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/path.hpp"

namespace rotsync::kinematics {
class PreparedMachine;
}

namespace rotsync::interp {

/// Largest rotary (orientation) tolerance of PlannerConfig, rad (0.2 rad = 11.46 deg).
inline constexpr double k_max_rotary_tolerance_rad = 0.2;

/// Settings of the planned scheme.
struct PlannerConfig {
  double tolerance_mm = 0.01;  ///< tip blend tolerance, mm, [0, 10]
  double rotary_tolerance_rad =
      0.1 * 3.14159265358979323846 / 180.0;  ///< orientation tolerance, rad, [0, 0.2]
  /// Grid spacing along the path, mm, (0, 100] (programmed angles: up to 64 times that in
  /// the middle of a segment where the angles turn slowly).
  double grid_mm = 0.5;
  int max_repairs = 60;  ///< verification rounds, [0, 1000]
};

/// Check the ranges above.
[[nodiscard]] Result<void> validate(const PlannerConfig& cfg);

/// The programmed path with its kinks blended (see the file comment), evaluated at the
/// programmed path length σ.
class BlendedPath {
 public:
  /// `exact`: empty, or one flag per vertex; a vertex flagged non-zero is not blended (the
  /// planner keeps the kinks exact where a blend would be crossed too slowly: Planner).
  [[nodiscard]] static Result<BlendedPath> make(const Path& path, double tolerance_mm,
                                                double rotary_tolerance_rad,
                                                const std::vector<char>& exact = {});
  /// Blended pose at σ (clamped to [0, length]); `hint` as for rotsync::evaluate.
  [[nodiscard]] PathSample at(double s_mm, std::size_t& hint) const;
  /// Programmed rotary angles only (`programmed()`): the blended tip and angles at n path
  /// lengths s[i] (clamped), into x, y, z, r1, r2 — `at` without the tool vector, for the
  /// per-cycle loops (the planner's verification and the run compute the axes from these).
  void tip_rotary(const double* s, std::size_t n, std::size_t& hint, double* x, double* y,
                  double* z, double* r1, double* r2) const;
  /// True if the path programs rotary angles (else tool vectors).
  [[nodiscard]] bool programmed() const noexcept { return programmed_; }
  [[nodiscard]] const Path& path() const noexcept { return *path_; }
  /// Blend half-widths at each vertex (0 = exact), mm: tip and orientation/rotary.
  [[nodiscard]] const std::vector<double>& tip_width() const noexcept { return a_tip_; }
  [[nodiscard]] const std::vector<double>& rotary_width() const noexcept { return a_rot_; }
  /// True where vertex i stays a kink of the tip or the orientation (not blended).
  [[nodiscard]] bool exact_kink(std::size_t i) const { return kink_[i] != 0; }
  /// Largest tip deviation from the programmed tip at the same σ, mm (at the vertices).
  [[nodiscard]] double max_tip_deviation_mm() const noexcept { return dev_tip_; }
  /// Largest orientation deviation, rad: the sum over the rotary axes of the angle
  /// deviations for programmed angles (which bounds the tool vector's), else the angle
  /// between blended and programmed tool vectors.
  [[nodiscard]] double max_orientation_deviation_rad() const noexcept { return dev_rot_; }

 private:
  const Path* path_ = nullptr;
  bool programmed_ = false;
  std::vector<double> a_tip_, a_rot_;
  std::vector<Vec3> d_tip_;                   ///< slope change of the tip at each vertex
  std::vector<std::array<double, 3>> d_rot_;  ///< of [R1, R2] or of the tool vector (I, J, K)
  std::vector<char> kink_;
  double dev_tip_ = 0.0, dev_rot_ = 0.0;
};

/// What the planner reports.
struct PlanStats {
  double tolerance_mm = 0.0;
  double rotary_tolerance_rad = 0.0;
  double max_tip_deviation_mm = 0.0;
  double max_orientation_deviation_rad = 0.0;
  double jerk_window_s = 0.0;  ///< T of the jerk stage
  std::size_t nodes = 0;       ///< grid nodes
  int repairs = 0;             ///< verification rounds that lowered the limit curve
  bool verified = false;       ///< the last verification found every axis within its limits
};

/// Time-optimal for velocity and acceleration (up to the grid), near-optimal for jerk (the
/// jerk stage and the repairs: docs/math/planner.md §3) feed plan along the blended
/// path under the machine's axis limits and each segment's feed. A ReferenceGenerator: its
/// samples are programmed path lengths σ; the commanded pose is `blended().at(σ)`.
class Planner final : public ReferenceGenerator {
 public:
  /// Plan for a path on a machine at cycle Δt, with `settle_s` of standstill after the end.
  /// Before planning, the jerk window, the grid's nodes and a lower bound of the run's
  /// cycles are derived from the inputs and refused beyond their limits (`max_cycles`:
  /// field "max_cycles"), naming the feed or axis limit that sets them.
  /// Fails on bad settings or where the axes cannot be computed (IK).
  [[nodiscard]] static Result<Planner> plan(const Path& path, const kinematics::Machine& m,
                                            const PlannerConfig& cfg, double cycle_s,
                                            double settle_s, const kinematics::IkOptions& ik = {},
                                            double max_cycles = k_max_cycles);
  bool next(RefSample& out) override;
  [[nodiscard]] double motion_time_s() const noexcept override { return motion_s_; }
  [[nodiscard]] std::size_t cycle_count() const noexcept override { return count_; }
  [[nodiscard]] const BlendedPath& blended() const noexcept { return blend_; }
  [[nodiscard]] const PlanStats& stats() const noexcept { return stats_; }
  /// Grid nodes σ_k and planned speeds σ̇ at them (before the jerk stage), mm and mm/s.
  [[nodiscard]] const std::vector<double>& nodes_mm() const noexcept { return s_; }
  [[nodiscard]] std::vector<double> node_speeds_mm_s() const;

 private:
  /// Streaming sampler of σ(t) at the cycle (before the jerk stage).
  struct Cursor {
    std::size_t k = 0;  ///< interval
    double hold_until = -1.0;
  };
  /// `plan` on a blended path. `slow` (if not null): one flag per vertex, set where the
  /// blend is crossed below half the feed and the exact kink would be a standstill (empty
  /// if none); if any is set, returns once the limit curve is known, unplanned.
  [[nodiscard]] static Result<Planner> plan_blended(BlendedPath blend, const kinematics::Machine& m,
                                                    const PlannerConfig& cfg, double cycle_s,
                                                    double settle_s,
                                                    const kinematics::IkOptions& ik,
                                                    double max_cycles, std::vector<char>* slow);
  [[nodiscard]] double sigma_at(double t, std::size_t& k) const;
  void restart();
  /// Samples the plan at the cycle as the run will and appends the σ range (the jerk
  /// window's reach) of every cycle where a backward difference of an axis exceeds its
  /// limit (`limits`: velocity, acceleration, jerk per axis, infinite if not limited),
  /// with the largest ratio of a difference to its limit there: {σ from, σ to, ratio}.
  [[nodiscard]] Result<void> verify(const kinematics::Machine& m,
                                    const kinematics::PreparedMachine& pm,
                                    const kinematics::IkOptions& ik,
                                    const std::array<std::array<double, 5>, 3>& limits,
                                    std::vector<std::array<double, 3>>& bad);

  BlendedPath blend_;
  std::vector<double> s_, x_, t_;  ///< nodes, σ̇² at them, time of arrival at them
  std::vector<double> hold_;       ///< standstill at each node (dwell), s
  /// Of each interval k (set with t_): σ̇ at its start, sqrt(max(0, x_[k])), and half its
  /// σ̈, (x_[k + 1] - x_[k]) / (2 h) (0 where h = 0): sigma_at's per-cycle terms.
  std::vector<double> root_, rate_;
  double dt_ = 0.001, t_end_ = 0.0, motion_s_ = 0.0, length_ = 0.0;
  std::size_t taps_ = 1, count_ = 0, index_ = 0, cur_ = 0;
  MovingAverage jerk_;
  PlanStats stats_;
};

}  // namespace rotsync::interp
