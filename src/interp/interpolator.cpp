#include "rotsync/interp/interpolator.hpp"

#include <algorithm>
#include <cmath>

namespace rotsync::interp {

Interpolator::Interpolator(const Path& path, const InterpConfig& cfg) : path_(&path), cfg_(cfg) {
  seg_t_.resize(path.size());
  depart_t_.resize(path.size());
  auto hold = [&](std::size_t i) {
    const PathPoint& p = path.points[i];
    return p.dwell_s + (p.exact_stop ? cfg_.exact_stop_s : 0.0);
  };
  seg_t_[0] = 0.0;
  depart_t_[0] = hold(0);
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double len = path.s_mm[i] - path.s_mm[i - 1];
    seg_t_[i] = depart_t_[i - 1] + len / path.points[i].feed_mm_s;
    depart_t_[i] = seg_t_[i] + hold(i);
  }
  const double total = depart_t_.back() + cfg_.settle_s;
  count_ = static_cast<std::size_t>(std::ceil(total / cfg_.cycle_s - 1e-9)) + 1;
}

double Interpolator::time_at(double s_mm) const {
  const auto& s = path_->s_mm;
  if (s_mm <= 0.0) return depart_t_.front();
  if (s_mm >= s.back()) return seg_t_.back();
  const auto it = std::upper_bound(s.begin(), s.end(), s_mm);
  const std::size_t k = static_cast<std::size_t>(it - s.begin());
  return depart_t_[k - 1] + (s_mm - s[k - 1]) / path_->points[k].feed_mm_s;
}

bool Interpolator::next(RefSample& out) {
  if (index_ >= count_) return false;
  const double t = static_cast<double>(index_) * cfg_.cycle_s;
  const std::size_t n = seg_t_.size();
  // Stay on a segment through the standstill at its end point (dwell, exact stop).
  while (seg_ + 1 < n && t >= depart_t_[seg_]) ++seg_;
  double s;
  if (t >= seg_t_.back()) {
    s = path_->length_mm();
  } else {
    s = path_->s_mm[seg_ - 1] +
        std::max(0.0, t - depart_t_[seg_ - 1]) * path_->points[seg_].feed_mm_s;
    s = std::min(s, path_->s_mm[seg_]);
  }
  out.index = index_;
  out.t_s = t;
  out.s_mm = s;
  ++index_;
  return true;
}

}  // namespace rotsync::interp
