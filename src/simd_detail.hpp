// Four doubles side by side (GCC's and Clang's vector extension) for the block loops the
// compiler does not vectorise on its own: element-wise IEEE arithmetic, so the same bits as
// the scalar expression element by element, whatever registers the target has (two SSE2
// halves, or one AVX register in a function built for AVX2). Internal to the library.
#pragma once

#include <cstddef>
#include <cstring>

// (Passed only within inlined code: -Wpsabi's note on AVX vector arguments does not apply.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace rotsync::simd {

using V4 = double __attribute__((vector_size(32)));
using M4 = long __attribute__((vector_size(32)));  ///< lanes of a comparison: 0 or -1

[[gnu::always_inline]] inline V4 load4(const double* p) {
  V4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store4(double* p, const V4& v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline V4 splat4(double x) { return V4{x, x, x, x}; }
/// std::clamp(v, lo, hi) lane by lane: (v < lo) ? lo : (hi < v) ? hi : v.
[[gnu::always_inline]] inline V4 clamp4(const V4& v, double lo, double hi) {
  const V4 l = splat4(lo), h = splat4(hi);
  const V4 upper = h < v ? h : v;
  return v < l ? l : upper;
}
/// The lanes' bits as integers.
[[gnu::always_inline]] inline M4 bits4(const V4& v) {
  M4 m;
  std::memcpy(&m, &v, sizeof m);
  return m;
}
/// |v| lane by lane (the sign bit cleared, as std::abs).
[[gnu::always_inline]] inline V4 abs4(const V4& v) {
  const M4 mask = {0x7FFF'FFFF'FFFF'FFFFL, 0x7FFF'FFFF'FFFF'FFFFL, 0x7FFF'FFFF'FFFF'FFFFL,
                   0x7FFF'FFFF'FFFF'FFFFL};
  const M4 m = bits4(v) & mask;
  V4 r;
  std::memcpy(&r, &m, sizeof r);
  return r;
}
/// The number of lanes of m that are set.
[[gnu::always_inline]] inline long count4(const M4& m) { return -(m[0] + m[1] + m[2] + m[3]); }

}  // namespace rotsync::simd
