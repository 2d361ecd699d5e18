#pragma once
/// \file interpolator.hpp
/// Sampling of a Path at the control's cycle: the path length s(t) advances at each
/// segment's programmed feed (a velocity step at the start, at feed changes and at the end;
/// the acc/dec filters smooth them), then the path stands still for `settle_s` so that every
/// filter settles.

#include <cstddef>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/interp/reference.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/path.hpp"

namespace rotsync::interp {

struct InterpConfig {
  double cycle_s = 0.001;  ///< interpolation cycle Δt, s
  double settle_s = 0.0;   ///< standstill appended after the end of motion, s
  /// Standstill at a point marked `exact_stop`, s (`simulate` sets the filters' span).
  double exact_stop_s = 0.0;
};

/// Streaming interpolator: `next` yields cycles 0, 1, … until the end of the standstill.
/// Check: cycle_s in [1e-6, 0.1] s, settle_s and exact_stop_s in [0, 1e6] s.
[[nodiscard]] Result<void> validate(const InterpConfig& cfg);

class Interpolator final : public ReferenceGenerator {
 public:
  /// For a path and config known to be valid (feeds > 0 and finite, `validate(cfg)`); a
  /// count of cycles beyond `k_max_cycles` (or not finite) yields no cycle at all.
  Interpolator(const Path& path, const InterpConfig& cfg);
  /// Validated: the config, every feed, and the count of cycles (<= k_max_cycles).
  [[nodiscard]] static Result<Interpolator> create(const Path& path, const InterpConfig& cfg);

  /// Time at which the reference reaches path length s (mm), s.
  [[nodiscard]] double time_at(double s_mm) const;
  /// Duration of the motion (without the standstill), s.
  [[nodiscard]] double motion_time_s() const noexcept override { return depart_t_.back(); }
  /// Time at which the reference arrives at path point i, s.
  [[nodiscard]] double arrive_time(std::size_t i) const { return i == 0 ? 0.0 : arrival(i); }
  /// Time at which the reference leaves path point i (after its dwell and exact stop), s.
  [[nodiscard]] double depart_time(std::size_t i) const { return depart_t_[i]; }
  /// Number of cycles `next` yields in all.
  [[nodiscard]] std::size_t cycle_count() const noexcept override { return count_; }
  /// The same count computed in floating point (inf if unbounded): size checks use it.
  [[nodiscard]] double cycles() const noexcept { return cycles_; }

  /// Produce the next cycle; false when done.
  bool next(RefSample& out) override;
  std::size_t next_block(RefSample* out, std::size_t max) override;
  std::size_t next_columns(const RefColumns& out, std::size_t max) override;

 private:
  const Path* path_;
  InterpConfig cfg_;
  std::vector<double> depart_t_;  ///< time of departure from each path point, s
  double end_t_ = 0.0;            ///< time of arrival at the last point, s
  /// Time of arrival at path point i >= 1, s: the departure from the one before plus the
  /// segment's length at its feed.
  [[nodiscard]] double arrival(std::size_t i) const {
    return depart_t_[i - 1] + (path_->s_mm[i] - path_->s_mm[i - 1]) / path_->points[i].feed_mm_s;
  }
  std::size_t count_ = 0;
  double cycles_ = 0.0;
  std::size_t index_ = 0;
  bool advance(RefSample& out);
  std::size_t seg_ = 1;
};

}  // namespace rotsync::interp
