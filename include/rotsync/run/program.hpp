#pragma once
/// \file program.hpp
/// Simulating a program read by `read_program`: the core `simulate` on its path, with the
/// contour error of feed moves only (rapid moves and the exact stop that ends them are left
/// out) and, for a reversal-test program, the reversal summary of `rotsync reversal`.

#include <cstddef>
#include <optional>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/analysis/singularity.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/testpiece/reversal.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync::run {

/// What a program simulation reports.
struct ProgramSimResult {
  /// Statistics; `max_abs_error_*` over feed moves only.
  SimStats stats;
  std::size_t rapid_cycles = 0;  ///< cycles left out of the contour error
  /// For a reversal test: plateaus, step, prediction (as `analysis::run_reversal`).
  std::optional<analysis::ReversalSummary> reversal;
  /// For a near-singularity test program (its header, no reversal): swing of the primary
  /// axis, contour and surface error with their locations, as `analysis::run_singularity`
  /// (without the feed search).
  std::optional<analysis::SingularitySummary> singularity;
};

/// Run the program's path through `simulate`. With `reversal` (default: the program's own
/// header), the contour error is signed along the test's error direction and the reversal
/// summary is computed; for a near-singularity program (its header) it is signed along the
/// surface normal and the singularity summary is computed; otherwise it is the distance of
/// the tool tip to the programmed path.
/// `sink` sees every cycle.
[[nodiscard]] Result<ProgramSimResult> simulate_program(
    const nc::Program& program, const kinematics::Machine& machine, const SimConfig& sim,
    const SampleSink& sink = {},
    const std::optional<testpiece::ReversalConfig>& reversal = std::nullopt);

/// The reversal test a program's path is, taken as a test of rotary axis `axis` (A, B, C):
/// line offset and start from its first point, length, feed of its first segment, peak of
/// the axis, blocks per half. InvalidArgument if the machine has no such axis or the
/// result is not a valid test.
[[nodiscard]] Result<testpiece::ReversalConfig> infer_reversal(const Path& path, char axis,
                                                               const kinematics::Machine& m);

}  // namespace rotsync::run
