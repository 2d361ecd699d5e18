#pragma once
/// \file simulator.hpp
/// The per-cycle pipeline as a workspace: `create` validates and prepares a run (reference
/// generator, filters, servo, kinematics); `step` yields one cycle at a time, `run` all the
/// remaining cycles to a sink (`simulate` is `create` then `run`). Memory does not grow with
/// the run's duration.
///
/// Inside, cycles are processed in blocks of 256, one stage after another (structure of
/// arrays, so the trigonometry and kinematics of a block run as vectorised loops):
/// 1. reference: interpolation and the reference pose (IK by continuity for paths without
///    programmed angles; linear axes of programmed angles);
/// 2. command: the scheme's smoothing (MCS: the axes; WCS: the path length, then the pose at
///    s*; planned: the planner's blended pose);
/// 3. tips: the commanded tool tips (forward kinematics);
/// 4. measure: contour error, servo and sample, cycle by cycle.

#include <cstddef>
#include <memory>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync {

class Simulator {
 public:
  /// Validate `cfg`, resolve constant-acceleration stages for the path's highest programmed
  /// feed and prepare the run. `path` and `machine` must outlive the Simulator.
  /// \return the errors of `simulate` that can be known before the first cycle.
  [[nodiscard]] static Result<Simulator> create(const Path& path,
                                                const kinematics::Machine& machine,
                                                const SimConfig& cfg);

  Simulator(Simulator&&) noexcept;
  Simulator& operator=(Simulator&&) noexcept;
  ~Simulator();

  /// The next cycle into `out` (every field, `act` and the `_act` fields with a servo);
  /// false once the run has ended. \return NoSolution/NotFinite as `simulate`.
  [[nodiscard]] Result<bool> step(Sample& out);

  /// Every remaining cycle, each handed to `sink` (may be empty), then the run's stats.
  [[nodiscard]] Result<SimStats> run(const SampleSink& sink = {});
  /// `run` with the samples handed to `sink` a block (of at most 256 cycles) at a time; on
  /// an error, the samples before the failing cycle are handed over first.
  [[nodiscard]] Result<SimStats> run_blocks(const SampleBlockSink& sink);
  /// `run_blocks` with each block handed to `columns` first (SampleColumns), then to
  /// `samples` if given; without `samples` (and a servo) no Sample is built at all.
  [[nodiscard]] Result<SimStats> run_columns(const SampleColumnsSink& columns,
                                             const SampleBlockSink& samples = {});

  /// The stats of the cycles run so far.
  [[nodiscard]] const SimStats& stats() const noexcept;
  /// The config as it runs: constant-acceleration stages resolved for the path's feed.
  [[nodiscard]] const SimConfig& config() const noexcept;
  /// Cycles the whole run takes (the reference generator's count).
  [[nodiscard]] std::size_t cycle_count() const noexcept;

 private:
  struct Workspace;
  explicit Simulator(std::unique_ptr<Workspace> w);
  std::unique_ptr<Workspace> w_;
};

}  // namespace rotsync
