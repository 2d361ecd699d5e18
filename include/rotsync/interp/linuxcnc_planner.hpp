#pragma once
/// \file linuxcnc_planner.hpp
/// LinuxCNC 2.9's trajectory planner as a reference generator: the moves of a program (nc/
/// linuxcnc_program.hpp) in world coordinates, one trajectory cycle at a time. Written from
/// LinuxCNC's documented behaviour and from reading its source (src/emc/tp, emccanon.cc);
/// the code is rotsync's own. What it reproduces:
/// - the canonical layer's per-move limits: speed = min(F, the XYZ length over the slowest
///   axis's time d_i / v_max,i over all moving axes, rotary ones included), acceleration
///   likewise from MAX_ACCELERATION ("the rotary axes' share"); rapids at that speed;
///   rotary-only moves along the ABC length at F in deg/min;
/// - per cycle: the trapezoidal velocity update (the next speed from the distance to go,
///   clipped to the segment's maximum), trapezoidal integration of the progress, the end
///   condition (a stop within the cycle at G61/G61.1), the planner's Cartesian speed cap
///   [TRAJ]MAX_LINEAR_VELOCITY;
/// - G64 between moves with rotary motion (and every move when ARC_BLEND_ENABLE = 0):
///   parabolic blending — half the acceleration on the blending segment, the next segment
///   starting once the current one is on its final deceleration below the blend speed
///   (limited by G64 P through the corner angle), the split cycle at the end of a segment;
///   rapid <-> feed changes stop.
/// - LinuxCNC's task timing: a move queued from an empty queue (the program's first, the
///   first after a queue buster) runs alone for one cycle, the n-th after it arrives n
///   cycles later (one motion command per servo cycle): until its successor arrives a
///   segment keeps the termination it was queued with (G64: half acceleration) and is not
///   finalized. After a queue buster the planner idles for the task's reaction time plus
///   the move's `wait_s`; the batch before it ends as it was queued (no successor).
/// - the blend chooser's tangent check between moves without rotary motion (ARC_BLEND_ENABLE
///   = 1, not after a stop): a reversal within 2 degrees stops; a corner not tangent within
///   ARC_BLEND_KINK_RATIO reduces both segments' acceleration by that ratio under G61.
/// - ARC_BLEND_ENABLE = 1 between moves without rotary motion: tangent segments (the tangent
///   check, the final speeds of tpRunOptimization run as each move is queued, the split
///   cycle carrying the rest of a cycle into the next segment, ramped short segments), and
///   the blend arcs LinuxCNC makes between lines and arcs (tpCreateLineLineBlend,
///   tpCreateLineArcBlend, tpCreateArcLineBlend, tpCreateArcArcBlend; a short previous line
///   consumed).
/// Not modelled (`warnings` names the lines): the second move of a queue arriving later than
/// one cycle (LinuxCNC's task under load) where that changes the first's acceleration (a
/// blend that ends in a stop, a corner's reduction, an arc finalized).

#include <array>
#include <cstddef>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/nc/linuxcnc_program.hpp"

namespace rotsync::interp {

/// One trajectory cycle of the planner.
struct LinuxcncCycle {
  std::array<double, 6> world{};  ///< X Y Z A B C, mm / deg
  double vel = 0.0;               ///< LinuxCNC's motion.current-vel, mm/s (deg/s)
  int line = 0;                   ///< program line of the segment reported (0: idle)
  double tool_offset_mm = 0.0;    ///< tool length offset of the active move
};

class LinuxcncPlanner {
 public:
  /// Validates the program against the configuration (limits > 0).
  static Result<LinuxcncPlanner> create(const nc::LinuxcncProgram& program,
                                        const nc::LinuxcncConfig& cfg);

  /// Run one trajectory cycle; false once the queue is empty (then `out` is the end point).
  bool step(LinuxcncCycle& out);

  /// Run up to `max` cycles of plain cruise, the cycles in which `step` would only advance
  /// the active segment at its target speed (no arrival, blend, split, ramp or end in
  /// sight), with the same arithmetic as `step`: their world points and speeds into
  /// world[0..k) and vel[0..k), their program line into `line`. \return k (0 when the next
  /// cycle is not one of them: run `step`). The cycles are those `step` would have given,
  /// bit for bit, and the state after them the same.
  std::size_t cruise(std::size_t max, std::array<double, 6>* world, double* vel, int& line);

  /// Lines the planner does not reproduce (see the file comment), as diagnostics.
  [[nodiscard]] const std::vector<nc::Diagnostic>& warnings() const noexcept { return warn_; }

  /// Segments queued (zero-length moves are dropped as LinuxCNC does).
  [[nodiscard]] std::size_t segment_count() const noexcept;

  /// An upper bound of the cycles `step` returns true for (motion and waits), computed
  /// from the segments' lengths and limits before any cycle runs.
  [[nodiscard]] double cycle_bound() const noexcept { return cycle_bound_; }

  struct Segment;  // internal

 private:
  LinuxcncPlanner() = default;
  /// The per-cycle limits of a segment that change only when a segment arrives or one is
  /// activated: computed once and reused while (segment, with_next, arrived_, gen_) stay.
  struct CycleLimits {
    std::size_t i = static_cast<std::size_t>(-1);
    std::size_t arrived = 0;
    std::size_t gen = 0;
    bool with_next = false;
    bool tangent = false;   ///< tangent_now(i)
    bool goes_on = false;   ///< blend_now(i) || tangent_now(i)
    double a_max = 0.0;     ///< tangential_accel(i)
    double v_f = 0.0;       ///< final_vel(i, with_next)
    double v_target = 0.0;  ///< target_vel(i)
    /// Cruise: a full cycle (cycle_time = dt) at v_target whose trapezoid's discriminant is
    /// at least this keeps v_target exactly (see update_cycle); +inf when v_target is 0.
    double cruise_disc = 0.0;
  };
  const CycleLimits& cycle_limits(std::size_t i, bool with_next);
  [[gnu::noinline]] const CycleLimits& refresh_limits(std::size_t i, bool with_next);
  void run_segment_cycle(std::size_t i, std::size_t next);
  void update_cycle(std::size_t i, bool with_next);
  void check_end(std::size_t i, const CycleLimits& lim);
  [[nodiscard]] double target_vel(std::size_t i) const;
  [[nodiscard]] double target_vel_of(const Segment& s) const;
  [[nodiscard]] double final_vel(std::size_t i, bool with_next) const;
  [[nodiscard]] bool visible(std::size_t i) const noexcept;
  [[nodiscard]] bool blend_now(std::size_t i) const noexcept;
  [[nodiscard]] bool tangent_now(std::size_t i) const noexcept;
  [[nodiscard]] bool finalized_now(std::size_t i) const noexcept;
  [[nodiscard]] double maxvel_now(std::size_t i) const noexcept;
  void start_batch(std::size_t i);
  void activate(std::size_t i);
  void optimize(std::size_t last);
  void add_segment(Segment s, const nc::LinuxcncConfig& cfg);
  Segment choose_blend(Segment& prev, Segment& s, const nc::LinuxcncConfig& cfg);
  int choose_best_blend(Segment& prev, Segment& s, double arc_perf);
  [[nodiscard]] double parabolic_performance(const Segment& prev, const Segment& s) const;
  [[nodiscard]] double tangential_accel(std::size_t i) const;
  [[nodiscard]] double overall_accel_now(std::size_t i) const;
  void advance(std::size_t i, double progress_before);
  [[nodiscard]] double overall_accel(const Segment& s) const;

  std::vector<Segment> segs_;
  std::vector<nc::Diagnostic> warn_;
  std::size_t head_ = 0;
  std::size_t batch_first_ = 0, batch_end_ = 0;  ///< the segments queued from empty
  std::size_t batch_cycle_ = 0;                  ///< cycles the batch has run
  std::size_t idle_left_ = 0;                    ///< idle cycles before the batch starts
  std::size_t arrived_ = 0;                      ///< segments of the batch queued so far
  double ramp_cutoff_s_ = 0.01;                  ///< 1 / ARC_BLEND_RAMP_FREQ
  double cycle_bound_ = 0.0;
  double dt_ = 0.001;
  double vlimit_ = 0.0;
  double max_feed_scale_ = 1.0;
  int depth_ = 50;  ///< ARC_BLEND_OPTIMIZATION_DEPTH
  std::array<double, 6> pos_{};
  CycleLimits limits_;
  std::size_t gen_ = 0;  ///< bumped whenever optimize or activate may change a segment's limits
  double status_vel_ = 0.0;
  int status_line_ = 0;
  double status_tool_ = 0.0;
};

/// LinuxCNC's segment state (exposed for the out-of-line definition only).
struct LinuxcncPlanner::Segment {
  int line = 0;
  bool rapid = false;
  std::array<double, 3> xyz0{}, xyz_u{}, abc0{}, abc_u{};  ///< starts, unit directions
  std::array<double, 3> xyz1{}, abc1{};
  double xyz_len = 0.0, abc_len = 0.0;
  std::array<double, 6> per_progress{};  ///< world motion per unit of progress
  bool xyz_zero = true, abc_zero = true;
  double target = 0.0, reqvel = 0.0, maxvel = 0.0, maxaccel = 0.0;
  bool blend = false;         ///< TC_TERM_COND_PARABOLIC once the next segment is queued
  bool blend_queued = false;  ///< the termination it was queued with (G64)
  bool stop_term = false;     ///< TC_TERM_COND_STOP (G61.1, a rapid/feed change, a reversal)
  /// LinuxCNC's kink_accel_reduce(_prev): the acceleration given up at a corner with the
  /// next (previous) segment that its tangent check set and no blend removed.
  double kink_reduce = 0.0, kink_reduce_prev = 0.0;
  bool queue_start = false;     ///< queued from an empty queue (after a stop of the task)
  std::size_t wait_cycles = 0;  ///< idle cycles before it (queue_start only)
  bool blend_prev = false;      ///< LinuxCNC's blend_prev (halves this segment's acceleration)
  /// TC_TERM_COND_TANGENT once the next segment is queued (a blend arc's neighbours, segments
  /// tangent within ARC_BLEND_KINK_RATIO): it ends at `finalvel`, which the backward
  /// optimisation (tpRunOptimization) sets when segments are queued.
  bool tangent = false;
  double finalvel = 0.0;
  double kink_vel = -1.0;  ///< LinuxCNC's kink_vel (negative: none)
  bool at_max = false;     ///< TC_OPTIM_AT_MAX
  bool ramp = false;       ///< TC_ACCEL_RAMP (a short tangent segment, ARC_BLEND_RAMP_FREQ)
  std::size_t arrive = 0;  ///< the cycle of its batch at which the task queues it
  double nominal = 0.0;    ///< its length as programmed (before blend arcs trim it)
  /// A blend arc (TC_SPHERICAL): LinuxCNC's SphericalArc, a line part of `a_line_len` along
  /// `a_utan` (a consumed previous line) then the arc from a_rstart to a_rend about a_center.
  bool sph = false;
  bool consumes = false;  ///< it replaces the previous line (ARC_BLEND_GAP_CYCLES)
  std::array<double, 3> a_center{}, a_rstart{}, a_rend{}, a_start{}, a_utan{};
  double a_radius = 0.0, a_angle = 0.0, a_sangle = 1.0, a_line_len = 0.0;
  bool finalized = false;
  double tolerance = 0.0;
  double tool_offset = 0.0;
  /// A G2/G3 arc: LinuxCNC's TC_CIRCULAR (its PmCircle, the spiral arc-length fit), and the
  /// tangent and acceleration directions at its ends (the line's direction for lines).
  bool circle = false;
  std::array<double, 3> c_center{}, c_normal{}, c_rtan{}, c_rperp{}, c_rhelix{};
  double c_radius = 0.0, c_angle = 0.0, c_spiral = 0.0;
  double fit_b0 = 0.0, fit_b1 = 0.0, fit_len = 0.0;
  bool fit_in = false;
  std::array<double, 3> tan_start{}, tan_end{}, acc_start{}, acc_end{};
  std::array<double, 3> c_tan0{}, c_in0{};  ///< a circle's start tangent and inward normal
  double c_acc_n = 0.0;                     ///< its normal acceleration at half its speed
  /// tcFinalizeLength of a circle (once the next segment is queued): the speed limit of its
  /// normal acceleration and the share of the acceleration left tangential (0.5 before).
  double maxvel_final = 0.0, acc_ratio_final = 0.5;
  double c_last_progress = -1.0;         ///< the progress of the last circle point computed
  std::array<double, 3> c_last_point{};  ///< (the next cycle's "before")
  // cycle state
  double progress = 0.0, currentvel = 0.0, cycle_time = 0.0;
  double vel_at_blend_start = 0.0, blend_vel = 0.0, term_vel = 0.0;
  bool active = false, splitting = false, remove = false, blending_next = false;
  bool on_final_decel = false;
};

}  // namespace rotsync::interp
