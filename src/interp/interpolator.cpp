#include "rotsync/interp/interpolator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "../simd_detail.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/path_storage.hpp"

namespace rotsync::interp {

Interpolator::Interpolator(const Path& path, const InterpConfig& cfg) : path_(&path), cfg_(cfg) {
  // Written once, first touch: huge pages asked for, no clearing before (resize would). The
  // arrival times are not kept: arrive_time computes one with the same expression.
  depart_t_.reserve(path.size());
  advise_huge_pages(depart_t_.data(), depart_t_.capacity() * sizeof(double));
  auto hold = [&](std::size_t i) {
    const PathPoint& p = path.points[i];
    return p.dwell_s + (p.exact_stop ? cfg_.exact_stop_s : 0.0);
  };
  depart_t_.push_back(hold(0));
  double arrive = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    arrive = arrival(i);
    // (arrive + 0 is arrive, arrive >= 0: the sum only where there is a hold.)
    const double h = hold(i);
    depart_t_.push_back(h != 0.0 ? arrive + h : arrive);
  }
  end_t_ = arrive;
  const double total = depart_t_.back() + cfg_.settle_s;
  cycles_ = std::ceil(total / cfg_.cycle_s - 1e-9) + 1.0;
  if (!(cycles_ >= 1.0)) cycles_ = std::numeric_limits<double>::infinity();  // NaN: unbounded
  // Sized in floating point first: a count that does not fit (or a bad config) yields nothing.
  count_ = cycles_ <= k_max_cycles ? static_cast<std::size_t>(cycles_) : 0;
}

Result<void> validate(const InterpConfig& c) {
  if (!(c.cycle_s >= k_min_cycle_s && c.cycle_s <= 0.1)) {
    return fail_field(
        ErrorCode::InvalidArgument, "cycle_s",
        fmt::format("cycle_s must be in [{:g}, 0.1] s (got {})", k_min_cycle_s, c.cycle_s));
  }
  if (!(c.settle_s >= 0.0 && c.settle_s <= 1e6)) {
    return fail_field(ErrorCode::InvalidArgument, "settle_s",
                      fmt::format("settle_s must be in [0, 1e6] s (got {})", c.settle_s));
  }
  if (!(c.exact_stop_s >= 0.0 && c.exact_stop_s <= 1e6)) {
    return fail_field(ErrorCode::InvalidArgument, "exact_stop_s",
                      fmt::format("exact_stop_s must be in [0, 1e6] s (got {})", c.exact_stop_s));
  }
  return {};
}

Result<Interpolator> Interpolator::create(const Path& path, const InterpConfig& cfg) {
  ROTSYNC_TRY(validate(cfg));
  if (path.size() < 1) {
    return fail(ErrorCode::InvalidArgument, "the path has no points");
  }
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double f = path.points[i].feed_mm_s;
    if (!(f > 0.0) || !std::isfinite(f)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("path point {}: feed must be > 0 and finite (got {} mm/s)", i, f));
    }
  }
  Interpolator ip(path, cfg);
  if (!(ip.cycles() <= k_max_cycles)) {
    ROTSYNC_TRY(check_size("cycle_s", "the path", ip.cycles(), k_max_cycles, "cycles"));
  }
  return ip;
}

double Interpolator::time_at(double s_mm) const {
  const auto& s = path_->s_mm;
  if (s_mm <= 0.0) return depart_t_.front();
  if (s_mm >= s.back()) return end_t_;
  const auto it = std::upper_bound(s.begin(), s.end(), s_mm);
  const std::size_t k = static_cast<std::size_t>(it - s.begin());
  return depart_t_[k - 1] + (s_mm - s[k - 1]) / path_->points[k].feed_mm_s;
}

bool Interpolator::next(RefSample& out) { return advance(out); }

namespace {

/// Interpolator::next_block's loop, built for AVX2 too (target_clones: a virtual function
/// cannot be; "avx2" without FMA, so the same bits).
struct Cursor {
  const double* depart;  ///< departure time of each point
  std::size_t segs;
  const double* sm;
  const PathPoint* pts;
  double t_end, length, cycle_s;
};

/// The samples as RefSamples.
struct ToSamples {
  RefSample* out;
  [[gnu::always_inline]] void one(std::size_t n, std::size_t i, double t, double s,
                                  std::size_t seg) const {
    out[n] = RefSample{i, t, s, seg};
  }
  [[gnu::always_inline]] void four(std::size_t n, std::size_t i, const simd::V4& t,
                                   const simd::V4& s, const simd::M4& seg) const {
    for (std::size_t l = 0; l < 4; ++l) {
      out[n + l] = RefSample{i + l, t[l], s[l], static_cast<std::size_t>(seg[l])};
    }
  }
};

/// The samples as columns.
struct ToColumns {
  RefColumns out;
  [[gnu::always_inline]] void one(std::size_t n, std::size_t i, double t, double s,
                                  std::size_t seg) const {
    out.index[n] = i, out.t_s[n] = t, out.s_mm[n] = s, out.segment[n] = seg;
  }
  [[gnu::always_inline]] void four(std::size_t n, std::size_t i, const simd::V4& t,
                                   const simd::V4& s, const simd::M4& seg) const {
    const auto at = static_cast<long>(i);
    const simd::M4 index = simd::M4{at, at, at, at} + simd::M4{0, 1, 2, 3};
    std::memcpy(out.index + n, &index, sizeof index);
    simd::store4(out.t_s + n, t);
    simd::store4(out.s_mm + n, s);
    std::memcpy(out.segment + n, &seg, sizeof seg);
  }
};

/// i as a double: through a signed integer, which converts in one instruction (the same value:
/// a cycle number is far below 2^63).
[[gnu::always_inline]] inline double as_double(std::size_t i) {
  return static_cast<double>(static_cast<long long>(i));
}

template <class Out>
[[gnu::always_inline]] inline std::size_t fill_body(const Cursor& c, std::size_t& index,
                                                    std::size_t stop, std::size_t& seg_io,
                                                    const Out& out) {
  const double* const depart = c.depart;
  const double* const sm = c.sm;
  const PathPoint* const pts = c.pts;
  const std::size_t segs = c.segs;
  const double t_end = c.t_end, length = c.length;
  double leave = 0.0, d0 = 0.0, s0 = 0.0, s1 = 0.0, feed = 0.0;
  std::size_t seg = seg_io;
  // The segment the reference is on at time t, and its data.
  const auto enter = [&](double t) {
    while (seg + 1 < segs && t >= depart[seg]) ++seg;
    leave = seg + 1 < segs ? depart[seg] : std::numeric_limits<double>::infinity();
    d0 = depart[seg - 1], s0 = sm[seg - 1], s1 = sm[seg], feed = pts[seg].feed_mm_s;
  };
  enter(static_cast<double>(index) * c.cycle_s);
  std::size_t n = 0;
  const double dt = c.cycle_s;
  for (std::size_t i = index; i < stop;) {
    // Four cycles at once where all of them stay on the segment (t rises with i, so the
    // last one decides); lane l's time is (i + l)·Δt exactly as below (i + l < 2^53).
    if (i + 4 <= stop && as_double(i + 3) * dt < leave) {
      using simd::V4;
      const V4 d04 = ROTSYNC_SPLAT4(d0), s04 = ROTSYNC_SPLAT4(s0), s14 = ROTSYNC_SPLAT4(s1);
      const V4 feed4 = ROTSYNC_SPLAT4(feed), end4 = ROTSYNC_SPLAT4(t_end),
               len4 = ROTSYNC_SPLAT4(length);
      const V4 zero = ROTSYNC_SPLAT4(0.0), lanes = V4{0.0, 1.0, 2.0, 3.0};
      const auto sg = static_cast<long>(seg);
      const simd::M4 before = {sg - 1, sg - 1, sg - 1, sg - 1};
      do {
        const V4 t = (ROTSYNC_SPLAT4(as_double(i)) + lanes) * dt;
        const V4 run = t - d04;
        const V4 sa = s04 + (zero < run ? run : zero) * feed4;   // std::max(0.0, run)
        const V4 sv = t >= end4 ? len4 : (s14 < sa ? s14 : sa);  // std::min(sa, s1)
        // seg where it has left the point (t > d0: the lane is -1), else seg - 1
        out.four(n, i, t, sv, before - (t > d04));
        i += 4, n += 4;
      } while (i + 4 <= stop && as_double(i + 3) * dt < leave);
      continue;
    }
    const double t = as_double(i) * dt;
    if (t >= leave) enter(t);
    out.one(n, i, t, t >= t_end ? length : std::min(s0 + std::max(0.0, t - d0) * feed, s1),
            t > d0 ? seg : seg - 1);
    ++i, ++n;
  }
  seg_io = seg;
  index = stop;
  return n;
}

[[gnu::target_clones("avx2", "default")]] std::size_t fill_block(
    const Cursor& c, std::size_t& index, std::size_t stop, std::size_t& seg_io, RefSample* out) {
  return fill_body(c, index, stop, seg_io, ToSamples{out});
}

[[gnu::target_clones("avx2", "default")]] std::size_t fill_columns(const Cursor& c,
                                                                   std::size_t& index,
                                                                   std::size_t stop,
                                                                   std::size_t& seg_io,
                                                                   const RefColumns& out) {
  return fill_body(c, index, stop, seg_io, ToColumns{out});
}

}  // namespace

std::size_t Interpolator::next_block(RefSample* out, std::size_t max) {
  // `advance` cycle by cycle, with the segment's data kept until the reference leaves it
  // (read again only then: once per cycle on fine blocks, once per run of cycles on long
  // ones).
  const std::size_t stop = std::min(count_, index_ + max);
  if (index_ >= stop) return 0;
  const Cursor c{depart_t_.data(), depart_t_.size(),   path_->s_mm.data(), path_->points.data(),
                 end_t_,           path_->length_mm(), cfg_.cycle_s};
  return fill_block(c, index_, stop, seg_, out);
}

std::size_t Interpolator::next_columns(const RefColumns& out, std::size_t max) {
  const std::size_t stop = std::min(count_, index_ + max);
  if (index_ >= stop) return 0;
  const Cursor c{depart_t_.data(), depart_t_.size(),   path_->s_mm.data(), path_->points.data(),
                 end_t_,           path_->length_mm(), cfg_.cycle_s};
  return fill_columns(c, index_, stop, seg_, out);
}

inline bool Interpolator::advance(RefSample& out) {
  if (index_ >= count_) return false;
  const double t = static_cast<double>(index_) * cfg_.cycle_s;
  const std::size_t n = depart_t_.size();
  // Stay on a segment through the standstill at its end point (dwell, exact stop).
  while (seg_ + 1 < n && t >= depart_t_[seg_]) ++seg_;
  double s;
  if (t >= end_t_) {
    s = path_->length_mm();
  } else {
    s = path_->s_mm[seg_ - 1] +
        std::max(0.0, t - depart_t_[seg_ - 1]) * path_->points[seg_].feed_mm_s;
    s = std::min(s, path_->s_mm[seg_]);
  }
  out.index = index_;
  out.t_s = t;
  out.s_mm = s;
  // Until the instant it leaves a point, the reference belongs to the segment ending there.
  out.segment = t > depart_t_[seg_ - 1] ? seg_ : seg_ - 1;
  ++index_;
  return true;
}

}  // namespace rotsync::interp
