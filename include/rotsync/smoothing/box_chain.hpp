#pragma once
/// \file box_chain.hpp
/// A chain of moving averages over several channels in blocks of cycles, each channel's
/// history its own array (structure of arrays): the outputs of `FilterChain` of the same
/// config bit for bit (its box stages: the running sum, x minus the value n cycles ago
/// added each cycle, recomputed from the n values in slot order at each wrap), computed as
/// one vectorised loop of differences and one of sums per run of cycles, and filled for a
/// channel that holds one value (the idle axes of a test). The simulator's axes chain.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "rotsync/smoothing/filter.hpp"

namespace rotsync::smoothing {

class BoxChain {
 public:
  /// True if every stage of `cfg` is a moving average (MovingAverage or ConstAccel).
  [[nodiscard]] static bool applies(const FilterConfig& cfg) noexcept;

  /// `channels` channels through the chain of `cfg` (applies(cfg) must hold).
  BoxChain(const FilterConfig& cfg, std::size_t channels);

  /// Every stage filled with `values[c]` for channel c (the standstill before the start).
  void reset(const double* values);

  /// n cycles in place: x[c][i] is channel c of cycle i, input and output.
  void step_block(double* const* x, std::size_t n);
  /// n cycles from in[c][i] into out[c][i] (arrays that do not overlap, or the same).
  void step_block(const double* const* in, double* const* out, std::size_t n);

  /// One moving average: each channel's ring of the last n inputs and its running sum.
  struct Average {
    std::size_t n = 1, pos = 0;
    double inv = 1.0;
    std::vector<std::vector<double>> ring;
    std::vector<double> sum;
    /// A held channel's value (its bits) at its last wrap and the ring's sum then.
    std::vector<std::uint64_t> held_bits;
    std::vector<double> held_sum;
    /// The bits every slot of a channel's ring holds, where known (after a reset or a
    /// held block); a NaN pattern, never a held value, otherwise.
    std::vector<std::uint64_t> ring_bits;
  };

 private:
  std::vector<Average> stages_;
};

}  // namespace rotsync::smoothing
