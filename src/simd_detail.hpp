// Four doubles side by side (GCC's and Clang's vector extension) for the block loops the
// compiler does not vectorise on its own: element-wise IEEE arithmetic, so the same bits as
// the scalar expression element by element, whatever registers the target has (two SSE2
// halves, or one AVX register in a function built for AVX2). Internal to the library.
#pragma once

#include <cstddef>

// (Passed only within inlined code: -Wpsabi's note on AVX vector arguments does not apply.)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace rotsync::simd {

using V4 = double __attribute__((vector_size(32)));
using M4 = long __attribute__((vector_size(32)));  ///< lanes of a comparison: 0 or -1
/// The same vectors at any address of a double (a packed struct: alignment 1, so unaligned
/// loads and stores; may_alias: it reads and writes arrays of double).
struct [[gnu::packed, gnu::may_alias]] V4p {
  V4 v;
};
struct [[gnu::packed, gnu::may_alias]] M4p {
  M4 v;
};

// Loads and broadcasts are expressions, not functions: clang refuses to pass or return a
// 32-byte vector by value in code built without AVX (the baseline build of a loop), even
// inlined.
/// The four doubles at p.
#define ROTSYNC_LOAD4(p) (reinterpret_cast<const ::rotsync::simd::V4p*>(p)->v)
/// The bits of the four doubles at p, as integers.
#define ROTSYNC_BITS4(p) (reinterpret_cast<const ::rotsync::simd::M4p*>(p)->v)
/// x in every lane.
#define ROTSYNC_SPLAT4(x) (::rotsync::simd::V4{(x), (x), (x), (x)})

[[gnu::always_inline]] inline void store4(double* p, const V4& v) {
  reinterpret_cast<V4p*>(p)->v = v;
}
/// The number of lanes of m that are set.
[[gnu::always_inline]] inline long count4(const M4& m) { return -(m[0] + m[1] + m[2] + m[3]); }

}  // namespace rotsync::simd
