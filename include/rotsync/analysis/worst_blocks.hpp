#pragma once
/// \file worst_blocks.hpp
/// The NC blocks with the largest contour error of a run, as a CAM verification lists them:
/// per NC line the largest |error| of its feed moves (rapid moves left out, Sample::rapid),
/// then the worst N lines.

#include <cstddef>
#include <vector>

#include "rotsync/path.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync::analysis {

/// The largest contour error of one NC block (feed moves only).
struct BlockError {
  int line = 0;           ///< NC line (1-based)
  int block_number = -1;  ///< its N number, -1 if none
  double t_s = 0.0;       ///< time of the largest error, s
  double error_mm = 0.0;  ///< its magnitude, mm
};

/// Streaming accumulator: memory grows with the program's lines (one entry per line up to
/// the path's last, indexed by line: no search or allocation per sample), not with the run.
class WorstBlocks {
 public:
  /// `path` (for the N numbers) must outlive the accumulator; `n` blocks are kept.
  WorstBlocks(const Path& path, std::size_t n);
  void add(const Sample& s);
  /// The worst `n` lines, largest error first (ties: the earlier line first).
  [[nodiscard]] std::vector<BlockError> finish() const;

 private:
  const Path* path_;
  std::size_t n_;
  std::vector<BlockError> by_line_;  ///< by NC line; line 0: no sample of that line yet
};

}  // namespace rotsync::analysis
