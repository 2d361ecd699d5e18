#pragma once
/// \file reference.hpp
/// The one interface of the reference generators (interp::Interpolator, interp::FeedProfile,
/// interp::Planner): each produces the reference path length s(t) on the programmed path, one
/// sample per interpolation cycle, for the pipeline (sim) to turn into axis commands.

#include <cstddef>
#include <limits>

namespace rotsync::interp {

/// One interpolation cycle.
struct RefSample {
  std::size_t index = 0;  ///< cycle number, t = index·Δt
  double t_s = 0.0;
  double s_mm = 0.0;  ///< reference path length on the programmed path
  /// The path segment (its arriving point) the reference is on, or stands at the end of
  /// (dwell, exact stop) until it leaves; 0 while it stands at the first point. A generator
  /// that does not track segments leaves `k_segment_unknown` (the pipeline then takes the
  /// segment holding `s_mm`).
  std::size_t segment = k_segment_unknown;
  static constexpr std::size_t k_segment_unknown = std::numeric_limits<std::size_t>::max();
};

/// Reference samples as columns: element i of each array is RefSample i's field.
struct RefColumns {
  std::size_t* index = nullptr;
  double* t_s = nullptr;
  double* s_mm = nullptr;
  std::size_t* segment = nullptr;
};

/// A streaming source of reference samples at the cycle.
class ReferenceGenerator {
 public:
  ReferenceGenerator() = default;
  ReferenceGenerator(const ReferenceGenerator&) = default;
  ReferenceGenerator(ReferenceGenerator&&) = default;
  ReferenceGenerator& operator=(const ReferenceGenerator&) = default;
  ReferenceGenerator& operator=(ReferenceGenerator&&) = default;
  virtual ~ReferenceGenerator() = default;

  /// Produce the next cycle (0, 1, …); false when done.
  virtual bool next(RefSample& out) = 0;
  /// Up to `max` next cycles into out[0..): their count (0 when done). The same cycles as
  /// `next` called that often (one virtual call per block).
  virtual std::size_t next_block(RefSample* out, std::size_t max) {
    std::size_t n = 0;
    while (n < max && next(out[n])) ++n;
    return n;
  }
  /// `next_block` as columns (out's arrays hold at least `max` elements).
  virtual std::size_t next_columns(const RefColumns& out, std::size_t max) {
    std::size_t n = 0;
    RefSample r;
    while (n < max && next(r)) {
      out.index[n] = r.index, out.t_s[n] = r.t_s, out.s_mm[n] = r.s_mm;
      out.segment[n] = r.segment;
      ++n;
    }
    return n;
  }
  /// Duration of the motion (without the standstill appended for settling), s.
  [[nodiscard]] virtual double motion_time_s() const noexcept = 0;
  /// Number of cycles `next` yields in all (known before the run: the run-length bound).
  [[nodiscard]] virtual std::size_t cycle_count() const noexcept = 0;
};

}  // namespace rotsync::interp
