#pragma once
/// \file simulation.hpp
/// The virtual control: interp -> smoothing (scheme MCS or WCS) <-> kinematics, per cycle,
/// with the contour error of every cycle handed to a sink (analysis accumulators, report
/// writers). Memory does not grow with the path's duration.

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>

#include "rotsync/error.hpp"
#include "rotsync/interp/feed_profile.hpp"
#include "rotsync/interp/planner.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"
#include "rotsync/servo/servo.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/smoothing/scheme.hpp"

namespace rotsync {

/// Observer of a run's progress: cycles done so far and the run's total (known before the
/// run starts: the reference generator's cycle count). Called from the thread that runs the
/// simulation, every block of 256 cycles and after the last; `done` never decreases.
using CycleProgress = std::function<void(std::size_t done, std::size_t total)>;

struct SimConfig {
  smoothing::Scheme scheme = smoothing::Scheme::Mcs;
  smoothing::FilterConfig filter = smoothing::paper_filter();
  kinematics::IkOptions ik{};
  /// WCS direction along which the signed contour error is taken (e.g. +X for the C
  /// reversal test, Eq. 16). Without it the signed error equals the distance.
  std::optional<Vec3> error_dir;
  /// Standstill after the motion, in addition to the filters' span, s.
  double extra_settle_s = 0.0;
  /// Per-axis chains [X, Y, Z, R1, R2]; an empty entry uses `filter`. All must have the
  /// cycle of `filter`. Under the WCS scheme the path length is filtered twice: the linear
  /// axes are those of the pose at the linear axes' s* (IK with the rotary angles there),
  /// the rotary axes those at the rotary axes' s*; so X, Y, Z must share one chain and R1,
  /// R2 another. A mismatch then rotates the workpiece (or tool) away from where the linear
  /// axes expect it.
  std::array<std::optional<smoothing::FilterConfig>, 5> axis_filter{};
  /// Servo loops after the filters; empty: the actual axes are the commands (no `act`).
  std::optional<servo::ServoConfig> servo;
  /// Acc/dec before interpolation (S-curve feed profile along the path, jerk and axis
  /// limits); empty: the reference steps to each segment's feed (the paper's model).
  std::optional<interp::FeedProfileConfig> before;
  /// Settings of the planned scheme (`scheme` = Planned; `filter` and `before` unused there).
  interp::PlannerConfig planner{};
  /// Largest number of cycles a run may take; a longer run (a tiny feed, a long dwell) is
  /// refused before it starts. 1e8 cycles are 27.8 h of motion at a 1 ms cycle: seconds of
  /// computation, but about 20 GB of time series CSV.
  double max_cycles = 1e8;
  /// Not a setting but an observer (progress display, see run::ProgressMeter); empty: none.
  CycleProgress progress;
};

/// Check the whole config: every chain (`smoothing::validate`, one cycle for all), the WCS
/// grouping, the servo, `before`, extra_settle_s in [0, 1e6] s, max_cycles in [1, 1e12].
/// Errors name the field (`Error::field`: "cycle_s", "max_cycles", ...).
[[nodiscard]] Result<void> validate(const SimConfig& cfg);

/// The chain each axis uses (`axis_filter[i]` or `filter`).
[[nodiscard]] const smoothing::FilterConfig& chain_of(const SimConfig& cfg, std::size_t axis);

/// True if the axes do not all use the same chain.
[[nodiscard]] bool has_axis_chains(const SimConfig& cfg);

/// `cfg` with the constant-acceleration stages of every chain resolved for the programmed
/// feed F (mm/s): T = F / A (see smoothing::resolve_feed).
[[nodiscard]] Result<SimConfig> resolve_feed(const SimConfig& cfg, double feed_mm_s);

/// The chain with the longest span among those the simulation uses (its span bounds when
/// the commands are steady).
[[nodiscard]] const smoothing::FilterConfig& longest_chain(const SimConfig& cfg);

/// One cycle of the simulation.
struct Sample {
  std::size_t index = 0;
  double t_s = 0.0;
  double s_ref_mm = 0.0;         ///< reference path length
  Axes5 ref;                     ///< reference axes: IK of the unfiltered pose
  Axes5 cmd;                     ///< filtered (commanded) axes
  Vec3 tip = Vec3::Zero();       ///< WCS tool tip: FK of `cmd`
  double s_near_mm = 0.0;        ///< path length of the path point nearest to `tip`
  double error_mm = 0.0;         ///< signed contour error along `error_dir` (else = distance)
  double distance_mm = 0.0;      ///< distance of `tip` to the nominal path
  std::size_t near_segment = 1;  ///< path segment (its arriving point) holding `s_near_mm`
  int line = 0;                  ///< NC line of that segment (PathPoint::source_line), 0 if none
  /// The reference's own segment (RefSample::segment: its arriving point; 0 while standing
  /// at the first point), its NC line, its programmed feed (mm/s, 0 at the first point) and whether
  /// it is a rapid move: from leaving the rapid's start point to leaving its end point after the
  /// exact stop there (the cycles left out of the contour error statistics).
  std::size_t ref_segment = 0;
  int ref_line = 0;  ///< NC line of that segment (the block being run), 0 if none
  double feed_mm_s = 0.0;
  bool rapid = false;
  // With a servo configured (SimConfig::servo) only; otherwise left at their defaults.
  Axes5 act;                     ///< actual axes (servo output)
  Vec3 tip_act = Vec3::Zero();   ///< WCS tool tip: FK of `act`
  double error_act_mm = 0.0;     ///< signed contour error of `tip_act` (as `error_mm`)
  double distance_act_mm = 0.0;  ///< distance of `tip_act` to the nominal path
};

using SampleSink = std::function<void(const Sample&)>;
/// Consecutive samples of a run, in time order, handed over once per block of at most 256
/// cycles (one call instead of one per sample); the span is valid during the call only.
using SampleBlockSink = std::function<void(std::span<const Sample>)>;

/// A block of consecutive cycles as columns (structure of arrays), valid during the call
/// only: the quantities the analysis accumulators read, without building a Sample per cycle.
/// Element k of each column is the field of the block's k-th Sample.
struct SampleColumns {
  std::size_t n = 0;
  const double* t_s = nullptr;
  const double* error_mm = nullptr;
  const double* error_act_mm = nullptr;       ///< with a servo only, else null
  std::array<const double*, 5> cmd{};         ///< the commanded axes
  const int* line = nullptr;                  ///< Sample::line
  const int* ref_line = nullptr;              ///< Sample::ref_line
  const bool* rapid = nullptr;                ///< Sample::rapid
  const std::size_t* near_segment = nullptr;  ///< Sample::near_segment
  /// Every t_s and cmd value is finite (the simulator's columns: a block is handed over only
  /// once its commanded tips, so its axes, are finite); false: not known.
  bool finite = false;
};
using SampleColumnsSink = std::function<void(const SampleColumns&)>;

/// What every simulation reports.
struct SimStats {
  std::size_t cycles = 0;
  double motion_time_s = 0.0;  ///< reference motion duration
  /// Cycles on rapid moves (Sample::rapid): left out of every `max_abs_error_*` below, which
  /// are over the feed moves only (a path without rapid moves: every cycle).
  std::size_t rapid_cycles = 0;
  double max_abs_error_mm = 0.0;
  double max_abs_error_t_s = 0.0;
  double max_abs_error_s_mm = 0.0;  ///< path length where it occurs
  /// NC line (0 if the path is not from a file) and N number (-1 if none) of the path
  /// segment nearest to the tool tip where the largest error occurs.
  int max_abs_error_line = 0;
  int max_abs_error_block = -1;
  /// With a servo: max |error_act_mm| (contour error of the actual axes) and its time.
  std::optional<double> max_abs_error_act_mm;
  std::optional<double> max_abs_error_act_t_s;
  /// Planned scheme: tolerances, deviations of the blended path, the planner's grid.
  std::optional<interp::PlanStats> plan;
};

/// Validate the config, resolve constant-acceleration stages for the path's highest
/// programmed feed, then run the whole path. `sink` may be empty.
/// \return InvalidArgument for a bad filter or a run longer than `max_cycles`;
/// NoSolution/NotFinite from kinematics, naming the time and path length.
[[nodiscard]] Result<SimStats> simulate(const Path& path, const kinematics::Machine& machine,
                                        const SimConfig& cfg, const SampleSink& sink = {});
/// `simulate` with the samples handed over a block at a time (the same samples, in order).
[[nodiscard]] Result<SimStats> simulate_blocks(const Path& path, const kinematics::Machine& machine,
                                               const SimConfig& cfg, const SampleBlockSink& sink);
/// `simulate` with each block handed to `columns` and then, if given, to `samples` (the same
/// cycles as Samples; without it none are built unless a servo runs).
[[nodiscard]] Result<SimStats> simulate_columns(const Path& path,
                                                const kinematics::Machine& machine,
                                                const SimConfig& cfg,
                                                const SampleColumnsSink& columns,
                                                const SampleBlockSink& samples = {});

}  // namespace rotsync
