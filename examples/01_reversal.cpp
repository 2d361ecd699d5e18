// 01: the paper's reversal test through the library API, both schemes at F9180.
#include <cstdio>

#include "rotsync/analysis/reversal.hpp"

int main() {
  using namespace rotsync;
  const kinematics::Machine machine = kinematics::paper_machine();
  testpiece::ReversalConfig test;  // X0 = 121.286 mm, C 0 -> 45° -> 0 over 183.6 mm
  test.feed_mm_min = 9180.0;
  for (smoothing::Scheme scheme : {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs}) {
    SimConfig sim;  // two moving averages, 0.1 s and 0.064 s, 1 ms cycle
    sim.scheme = scheme;
    auto r = analysis::run_reversal(test, machine, sim);
    if (!r) {
      std::fprintf(stderr, "%s\n", r.error().to_string().c_str());
      return 2;
    }
    std::printf("%s: max |contour error| %.4f mm, step %+.4f mm (predicted %+.4f mm)\n",
                std::string(to_string(scheme)).c_str(), r->max_abs_error_mm,
                r->step_mm.value_or(0.0), r->predicted ? r->predicted->step_mm : 0.0);
  }
  return 0;
}
