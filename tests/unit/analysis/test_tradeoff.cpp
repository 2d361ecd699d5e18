// The Pareto front of the trade-off against a brute-force reading of its definition.
#include <gtest/gtest.h>

#include <random>

#include "rotsync/analysis/tradeoff.hpp"

namespace {

using rotsync::analysis::TradeoffPoint;

TradeoffPoint point(double t, double e, bool feasible) {
  TradeoffPoint p;
  p.settled_time_s = t;
  p.max_abs_error_mm = e;
  p.feasible = feasible;
  return p;
}

/// On the front: feasible, and no feasible point is at least as good in both (errors below
/// 1 nm as 0) and better in one. Written out pairwise, independently of the sort.
bool on_front_brute(const std::vector<TradeoffPoint>& pts, std::size_t i) {
  if (!pts[i].feasible) return false;
  auto e = [](double v) { return v < 1e-9 ? 1e-9 : v; };
  for (std::size_t j = 0; j < pts.size(); ++j) {
    if (j == i || !pts[j].feasible) continue;
    const double tj = pts[j].settled_time_s, ti = pts[i].settled_time_s;
    const double ej = e(pts[j].max_abs_error_mm), ei = e(pts[i].max_abs_error_mm);
    if (tj <= ti && ej <= ei && (tj < ti || ej < ei)) return false;
  }
  return true;
}

TEST(Tradeoff, ParetoFrontEqualsTheBruteForceDefinition) {
  std::mt19937 rng(12);
  std::uniform_int_distribution<int> grid(0, 6);  // ties in time and error on purpose
  std::bernoulli_distribution feasible(0.7);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<TradeoffPoint> pts;
    const int n = 1 + trial % 17;
    for (int k = 0; k < n; ++k) {
      pts.push_back(point(1.0 + 0.1 * grid(rng), grid(rng) == 0 ? 1e-12 * grid(rng) : 0.01 * grid(rng),
                          feasible(rng)));
    }
    rotsync::analysis::mark_pareto_front(pts);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      EXPECT_EQ(pts[i].pareto, on_front_brute(pts, i)) << "trial " << trial << " point " << i;
    }
  }
}

TEST(Tradeoff, InfeasiblePointsNeitherDominateNorLieOnTheFront) {
  std::vector<TradeoffPoint> pts{point(1.0, 0.0, false), point(2.0, 0.1, true),
                                 point(3.0, 0.05, true), point(3.0, 0.2, true)};
  rotsync::analysis::mark_pareto_front(pts);
  EXPECT_FALSE(pts[0].pareto);  // fastest and exact, but beyond the axis limits
  EXPECT_TRUE(pts[1].pareto);
  EXPECT_TRUE(pts[2].pareto);
  EXPECT_FALSE(pts[3].pareto);  // as slow as [2] with a larger error
  EXPECT_FALSE(rotsync::analysis::dominates(pts[0], pts[1]));
  EXPECT_TRUE(rotsync::analysis::dominates(pts[2], pts[3]));
}

TEST(Tradeoff, ErrorsBelowOneNanometreCountAsEqual) {
  // 1e-13 and 1e-10 mm are both numerical zero: the faster of the two is the front.
  std::vector<TradeoffPoint> pts{point(2.0, 1e-13, true), point(1.5, 1e-10, true)};
  rotsync::analysis::mark_pareto_front(pts);
  EXPECT_FALSE(pts[0].pareto);
  EXPECT_TRUE(pts[1].pareto);
}

}  // namespace
