#pragma once
/// \file worst_blocks.hpp
/// The NC blocks with the largest contour error of a run, as a CAM verification lists them:
/// per NC line the largest |error| of its feed moves (rapid moves left out, Sample::rapid),
/// then the worst N lines.

#include <cstddef>
#include <set>
#include <unordered_map>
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

/// Streaming accumulator: memory grows with `n`, not with the program or the run. Samples
/// come in runs of one NC line (a block's cycles); at the end of a run its largest error is
/// offered to the worst `n` kept so far (a line met again later, as in a loop, merges with
/// its kept entry; one that was dropped could only come back with a larger error, which is
/// then its largest).
class WorstBlocks {
 public:
  /// `path` (for the N numbers) must outlive the accumulator; `n` blocks are kept.
  WorstBlocks(const Path& path, std::size_t n);
  void add(const Sample& s);
  /// `add` of each sample of a block of columns, in order.
  void add_columns(const SampleColumns& c);
  /// The worst `n` lines, largest error first (ties: the earlier line first).
  [[nodiscard]] std::vector<BlockError> finish() const;

 private:
  /// One feed-move sample of an NC line (> 0): the run of its line goes on or a new one
  /// starts.
  void take(int line, std::size_t near_segment, double t_s, double error_mm);
  /// Worse first: the larger error, then the earlier line.
  struct Worse {
    bool operator()(const BlockError& a, const BlockError& b) const {
      return a.error_mm != b.error_mm ? a.error_mm > b.error_mm : a.line < b.line;
    }
  };
  struct Kept {
    std::set<BlockError, Worse> order;         ///< at most n, worst first
    std::unordered_map<int, double> error_of;  ///< line -> its entry's error_mm in `order`
    void offer(const BlockError& b, std::size_t n);
  };

  const Path* path_;
  std::size_t n_;
  BlockError run_;  ///< the largest error of the current run of one line (line 0: none)
  Kept kept_;
};

}  // namespace rotsync::analysis
