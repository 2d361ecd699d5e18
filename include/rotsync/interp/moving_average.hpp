#pragma once
/// \file moving_average.hpp
/// Moving average of the last n samples (running sum over a ring): the jerk stage of the
/// feed generators in interp (the smoothing module's filters are a higher layer).
#include <cstddef>
#include <vector>

namespace rotsync::interp {

class MovingAverage {
 public:
  /// n >= 1 taps, history filled with `init`.
  explicit MovingAverage(std::size_t n = 1, double init = 0.0)
      : ring_(n, init), sum_(init * static_cast<double>(n)) {}
  [[nodiscard]] std::size_t taps() const noexcept { return ring_.size(); }
  double step(double x) {
    sum_ += x - ring_[pos_];
    ring_[pos_] = x;
    if (++pos_ == ring_.size()) pos_ = 0;
    // Re-sum once per revolution: the running sum does not drift.
    if (pos_ == 0) {
      sum_ = 0.0;
      for (double v : ring_) sum_ += v;
    }
    return sum_ / static_cast<double>(ring_.size());
  }

 private:
  std::vector<double> ring_;
  double sum_ = 0.0;
  std::size_t pos_ = 0;
};

}  // namespace rotsync::interp
