#pragma once
/// \file filter.hpp
/// Acc/dec smoothing filters (§4.1 of the paper, Eq. 3): a chain of stages applied per
/// cycle to N channels at once (5 machine axes in the MCS scheme, the path length in the
/// WCS scheme).
///
/// Moving-average (FIR) stage, time constant T, cycle Δt: n = round(T/Δt) taps,
///   y[k] = (1/n) Σ_{i=0}^{n-1} x[k-i],
/// the discrete form of M(s) = (1 - e^{-sT}) / (sT). A T that is not a multiple of the cycle
/// is rounded to the nearest multiple (as controls that set time constants in cycles do);
/// `effective_time_constants` reports the value used. The kernel of the chain is the
/// convolution of the stage kernels; its mean delay and variance are the sums of the
/// stages' (n-1)Δt/2 and (n²-1)Δt²/12. docs/math/smoothing.md has the derivations.

#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "rotsync/error.hpp"

namespace rotsync::smoothing {

/// Filter family of one stage.
enum class StageKind { MovingAverage };

/// One stage of a filter chain.
struct Stage {
  StageKind kind = StageKind::MovingAverage;
  double time_constant_s = 0.1;
};

/// A chain of stages at a fixed cycle.
struct FilterConfig {
  std::vector<Stage> stages{{StageKind::MovingAverage, 0.1}, {StageKind::MovingAverage, 0.064}};
  double cycle_s = 0.001;
};

/// Paper default: two moving averages, T1 = 0.1 s, T2 = 0.064 s (§4.5), 1 ms cycle.
[[nodiscard]] FilterConfig paper_filter();

/// Build a moving-average chain from time constants (s).
[[nodiscard]] FilterConfig moving_average_chain(const std::vector<double>& t_s, double cycle_s);

/// Check: 1 to 16 stages, cycle in (0, 0.1] s, each time constant finite, > 0, >= cycle and
/// <= 10 s. Errors name the offending value and the allowed range.
[[nodiscard]] Result<void> validate(const FilterConfig& cfg);

/// Taps n of each stage (validated config).
[[nodiscard]] std::vector<int> taps(const FilterConfig& cfg);

/// Time constants actually used, n·Δt (s).
[[nodiscard]] std::vector<double> effective_time_constants(const FilterConfig& cfg);

/// Cycles from the first input sample to the last one that still affects the output:
/// Σ (n_i - 1). The output is steady this many cycles after the input becomes steady.
[[nodiscard]] int span_cycles(const FilterConfig& cfg);

/// Impulse response of the whole chain, one weight per cycle of delay (sums to 1).
[[nodiscard]] std::vector<double> kernel(const FilterConfig& cfg);

/// Moments of a kernel (delays in s).
struct KernelMoments {
  double mean_delay_s = 0.0;  ///< μ = Σ h_k k Δt
  double variance_s2 = 0.0;   ///< σ² = Σ h_k (kΔt - μ)²
};
[[nodiscard]] KernelMoments moments(const std::vector<double>& kernel, double cycle_s);

/// Streaming filter chain over N channels. Before the first `step`, `reset` fills every
/// stage with a constant value (the machine stands still before the program starts).
template <std::size_t N>
class FilterChain {
 public:
  using Vec = std::array<double, N>;

  explicit FilterChain(const FilterConfig& cfg) {
    for (int n : taps(cfg)) stages_.push_back(MovingAverage(n));
  }

  void reset(const Vec& value) {
    for (auto& s : stages_) s.reset(value);
  }

  /// One cycle: push `in`, return the output.
  Vec step(const Vec& in) {
    Vec x = in;
    for (auto& s : stages_) x = s.step(x);
    return x;
  }

 private:
  /// Running-sum moving average; the sum is recomputed from the buffer once per wrap so
  /// that rounding does not accumulate over long programs.
  class MovingAverage {
   public:
    explicit MovingAverage(int n) : n_(static_cast<std::size_t>(n)), inv_n_(1.0 / n), buf_(n_) {}
    void reset(const Vec& v) {
      for (auto& b : buf_) b = v;
      for (std::size_t c = 0; c < N; ++c) sum_[c] = v[c] * static_cast<double>(n_);
      pos_ = 0;
    }
    Vec step(const Vec& in) {
      Vec& slot = buf_[pos_];
      Vec out;
      for (std::size_t c = 0; c < N; ++c) {
        sum_[c] += in[c] - slot[c];
        slot[c] = in[c];
      }
      if (++pos_ == n_) {
        pos_ = 0;
        for (std::size_t c = 0; c < N; ++c) {
          double s = 0.0;
          for (const auto& b : buf_) s += b[c];
          sum_[c] = s;
        }
      }
      for (std::size_t c = 0; c < N; ++c) out[c] = sum_[c] * inv_n_;
      return out;
    }

   private:
    std::size_t n_;
    double inv_n_;
    std::vector<Vec> buf_;
    Vec sum_{};
    std::size_t pos_ = 0;
  };

  std::vector<MovingAverage> stages_;
};

}  // namespace rotsync::smoothing
