#include "rotsync/analysis/tradeoff.hpp"

#include <algorithm>
#include <numeric>

namespace rotsync::analysis {
namespace {

double floored(double e) { return std::max(e, k_tradeoff_error_floor_mm); }

}  // namespace

bool dominates(const TradeoffPoint& a, const TradeoffPoint& b) {
  if (!a.feasible || !b.feasible) return false;
  const double ea = floored(a.max_abs_error_mm), eb = floored(b.max_abs_error_mm);
  return a.settled_time_s <= b.settled_time_s && ea <= eb &&
         (a.settled_time_s < b.settled_time_s || ea < eb);
}

void mark_pareto_front(std::vector<TradeoffPoint>& points) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < points.size(); ++i) {
    points[i].pareto = false;
    if (points[i].feasible) order.push_back(i);
  }
  // By time, then error: a point is on the front if its error is below that of every point
  // before it with a smaller time (points of equal time: only those of the smallest error).
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double ta = points[a].settled_time_s, tb = points[b].settled_time_s;
    if (ta != tb) return ta < tb;
    return floored(points[a].max_abs_error_mm) < floored(points[b].max_abs_error_mm);
  });
  double best = 1e300;  // smallest error among points of smaller time
  std::size_t i = 0;
  while (i < order.size()) {
    std::size_t j = i;  // the group of equal time
    const double t = points[order[i]].settled_time_s;
    while (j < order.size() && points[order[j]].settled_time_s == t) ++j;
    const double group_min = floored(points[order[i]].max_abs_error_mm);
    if (group_min < best) {
      for (std::size_t k = i; k < j; ++k) {
        if (floored(points[order[k]].max_abs_error_mm) == group_min) points[order[k]].pareto = true;
      }
      best = group_min;
    }
    i = j;
  }
}

}  // namespace rotsync::analysis
