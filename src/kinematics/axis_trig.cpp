// Vectorised cos/sin of rotary angles for blocks of cycles. This file is compiled with
// -O3 -ffast-math -fopenmp-simd (CMakeLists.txt) so that GCC calls glibc's libmvec SIMD
// sin/cos (≤ 4 ulp); inputs are finite angles (the simulation checks its values). An AVX2
// variant is chosen at run time where the processor has it.
#include <algorithm>
#include <cmath>

#include "rotsync/kinematics/prepared.hpp"

namespace rotsync::kinematics {
namespace {

// Plain pointers (no __restrict) and one angle per loop: with __restrict GCC 12 fuses sin and
// cos into scalar sincos calls instead of vectorising.
void trig_loop(const double* a, double* s, double* c, int n) {
#pragma omp simd
  for (int i = 0; i < n; i++) {
    s[i] = std::sin(a[i]);
    c[i] = std::cos(a[i]);
  }
}

__attribute__((target("avx2,fma"))) void trig_loop_avx2(const double* a, double* s, double* c,
                                                        int n) {
#pragma omp simd
  for (int i = 0; i < n; i++) {
    s[i] = std::sin(a[i]);
    c[i] = std::cos(a[i]);
  }
}

}  // namespace

// Built for AVX2 too (target_clones; "avx2" without FMA: the same bits).
[[gnu::target_clones("avx2", "default")]] void axis_trig(const double* r1, const double* r2,
                                                         std::size_t n, double* c1, double* s1,
                                                         double* c2, double* s2) {
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const double* in[2] = {r1, r2};
  double* ss[2] = {s1, s2};
  double* cc[2] = {c1, c2};
  constexpr std::size_t k_chunk = 1 << 20;  // int-sized loops
  for (std::size_t b = 0; b < n; b += k_chunk) {
    const std::size_t m = n - b < k_chunk ? n - b : k_chunk;
    const int mi = static_cast<int>(m);
    for (int k = 0; k < 2; ++k) {
      const double* a = in[k] + b;
      // An axis that stays at 0 throughout (the idle one of a test) needs no trig.
      // (The ends first, then one vectorised pass without an early exit.)
      unsigned nonzero =
          static_cast<unsigned>(a[0] != 0.0) | static_cast<unsigned>(a[m - 1] != 0.0);
      for (std::size_t i = 0; i < m && nonzero == 0; i += 64) {
        for (std::size_t j = i; j < std::min(m, i + 64); ++j)
          nonzero |= static_cast<unsigned>(a[j] != 0.0);
      }
      if (nonzero == 0) {
        std::fill_n(ss[k] + b, m, 0.0);
        std::fill_n(cc[k] + b, m, 1.0);
      } else if (avx2) {
        trig_loop_avx2(a, ss[k] + b, cc[k] + b, mi);
      } else {
        trig_loop(a, ss[k] + b, cc[k] + b, mi);
      }
    }
  }
}

void axis_trig(const double* r1, const double* r2, std::size_t n, AxisTrig* trig) {
  constexpr std::size_t k_block = 256;
  double c1[k_block], s1[k_block], c2[k_block], s2[k_block];
  for (std::size_t b = 0; b < n; b += k_block) {
    const std::size_t m = n - b < k_block ? n - b : k_block;
    axis_trig(r1 + b, r2 + b, m, c1, s1, c2, s2);
    for (std::size_t i = 0; i < m; ++i) {
      trig[b + i] = AxisTrig{{c1[i], c2[i]}, {s1[i], s2[i]}};
    }
  }
}

}  // namespace rotsync::kinematics
