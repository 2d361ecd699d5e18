// The paper's reversal test at F9180 through the installed library: per-axis (MCS) smoothing
// leaves a step, along-the-path (WCS) smoothing none.
#include <cmath>
#include <cstdio>

#include <rotsync/analysis/reversal.hpp>

int main() {
  rotsync::testpiece::ReversalConfig test;
  test.feed_mm_min = 9180.0;
  rotsync::SimConfig mcs, wcs;
  wcs.scheme = rotsync::smoothing::Scheme::Wcs;
  const auto machine = rotsync::kinematics::paper_machine();
  const auto a = rotsync::analysis::run_reversal(test, machine, mcs);
  const auto b = rotsync::analysis::run_reversal(test, machine, wcs);
  if (!a || !b || !a->step_mm || !b->step_mm) return 2;
  std::printf("step: mcs %+.4f mm, wcs %+.2e mm\n", *a->step_mm, *b->step_mm);
  return std::abs(*a->step_mm) > 0.3 && std::abs(*b->step_mm) < 1e-6 ? 0 : 1;
}
