#include "rotsync/smoothing/box_chain.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "../simd_detail.hpp"

namespace rotsync::smoothing {
namespace {

constexpr std::size_t k_run = 256;        // cycles per pass of the differences
constexpr std::size_t k_steady_min = 16;  // shorter blocks are never checked for a held value
constexpr std::uint64_t k_no_bits = 0x7FF8'DEAD'0000'0001ULL;  // a NaN: never a held value

/// The sums of K rings of n slots, each from 0.0 in slot order (no rounding accumulates),
/// side by side: independent chains, so the additions' latency overlaps.
template <std::size_t K>
[[gnu::always_inline]] inline void ring_sums(const double* const* rings, std::size_t n,
                                             double* sum) {
  double t[K];
  for (std::size_t k = 0; k < K; ++k) t[k] = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t k = 0; k < K; ++k) t[k] += rings[k][j];
  }
  for (std::size_t k = 0; k < K; ++k) sum[k] = t[k];
}

/// Whether all n values of x have the bits vb.
[[gnu::always_inline]] inline bool all_bits(const double* x, std::size_t n, std::uint64_t vb) {
  const simd::M4 b4 = {static_cast<long>(vb), static_cast<long>(vb), static_cast<long>(vb),
                       static_cast<long>(vb)};
  simd::M4 diff4 = {};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) diff4 |= ROTSYNC_BITS4(x + i) ^ b4;
  std::uint64_t diff = static_cast<std::uint64_t>(diff4[0] | diff4[1] | diff4[2] | diff4[3]);
  for (; i < n; ++i) diff |= std::bit_cast<std::uint64_t>(x[i]) ^ vb;
  return diff == 0;
}

/// Channel c over n cycles if its ring and inputs all hold one finite value v (the bits
/// compared): each cycle adds v - v = +0 to the sum (which turns a sum of -0 into +0 at the
/// first cycle and changes nothing after), the ring keeps v, a wrap sets the sum to the
/// ring's. False (nothing changed) otherwise.
[[gnu::always_inline]] inline bool held(BoxChain::Average& s, std::size_t c, const double* in,
                                        double* io, std::size_t n) {
  const double v = in[0];
  if (!std::isfinite(v)) return false;
  const std::uint64_t vb = std::bit_cast<std::uint64_t>(v);
  const double* ring = s.ring[c].data();
  // The last input and the oldest slot first: a moving channel fails here.
  if (std::bit_cast<std::uint64_t>(in[n - 1]) != vb ||
      std::bit_cast<std::uint64_t>(ring[s.pos]) != vb) {
    return false;
  }
  // (The ring is known to hold v after a held block or a reset: no need to look.)
  if (!all_bits(in, n, vb) || (s.ring_bits[c] != vb && !all_bits(ring, s.n, vb))) return false;
  s.ring_bits[c] = vb;
  double sum = s.sum[c] + (v - v);
  std::size_t pos = s.pos;
  for (std::size_t i = 0; i < n;) {
    const std::size_t m = std::min(n - i, s.n - pos);
    pos += m;
    if (pos == s.n) {
      std::fill_n(io + i, m - 1, sum * s.inv);
      pos = 0;
      // The ring's sum, n times v in slot order: kept from the last wrap of this value.
      if (s.held_bits[c] != vb) s.held_bits[c] = vb, ring_sums<1>(&ring, s.n, &s.held_sum[c]);
      sum = s.held_sum[c];
      io[i + m - 1] = sum * s.inv;
    } else {
      std::fill_n(io + i, m, sum * s.inv);
    }
    i += m;
  }
  s.sum[c] = sum;
  return true;
}

constexpr std::size_t k_group = 5;  // channels whose sums run side by side

/// The running sums of K channels over m cycles, side by side (independent chains, so the
/// additions' latency overlaps), each the same additions in the same order as cycle by cycle.
template <std::size_t K>
[[gnu::always_inline]] inline void sums(double* const* out, const double (*d)[k_run], double* sum,
                                        double inv, std::size_t m) {
  // (The pointers copied first: a store through out[k] could otherwise change out[] itself,
  // and every cycle would read them again.)
  double s[K];
  double* o[K];
  const double* dk[K];
  for (std::size_t k = 0; k < K; ++k) s[k] = sum[k], o[k] = out[k], dk[k] = d[k];
  for (std::size_t j = 0; j < m; ++j) {
    for (std::size_t k = 0; k < K; ++k) {
      s[k] += dk[k][j];
      o[k][j] = s[k] * inv;
    }
  }
  for (std::size_t k = 0; k < K; ++k) sum[k] = s[k];
}

/// f.template operator()<K>() for K = k (1 to k_group).
template <class F>
[[gnu::always_inline]] inline void by_count(std::size_t k, F&& f) {
  static_assert(k_group == 5);
  switch (k) {
    case 1:
      f.template operator()<1>();
      break;
    case 2:
      f.template operator()<2>();
      break;
    case 3:
      f.template operator()<3>();
      break;
    case 4:
      f.template operator()<4>();
      break;
    default:
      f.template operator()<5>();
      break;
  }
}

/// One stage over n cycles for up to k_group channels (indices `ch`, none held), in runs of
/// cycles up to the ring's end: the differences in - slot (one loop per channel), then the
/// running sums and their outputs (the serial part), at a wrap the sum anew from the ring in
/// slot order (no rounding accumulates; the output of the cycle that wrapped uses it).
[[gnu::always_inline]] inline void group(BoxChain::Average& s, const double* const* x,
                                         double* const* y, const std::size_t* ch, std::size_t k_n,
                                         std::size_t n) {
  double d[k_group][k_run];
  double sum[k_group];
  double* out[k_group];
  for (std::size_t k = 0; k < k_n; ++k) sum[k] = s.sum[ch[k]];
  std::size_t pos = s.pos;
  for (std::size_t i = 0; i < n;) {
    const std::size_t m = std::min({n - i, s.n - pos, k_run});
    for (std::size_t k = 0; k < k_n; ++k) {
      const double* __restrict in = x[ch[k]] + i;
      double* __restrict slot = s.ring[ch[k]].data() + pos;
      double* __restrict dk = d[k];
      for (std::size_t j = 0; j < m; ++j) {
        dk[j] = in[j] - slot[j];
        slot[j] = in[j];
      }
      out[k] = y[ch[k]] + i;
      s.ring_bits[ch[k]] = k_no_bits;
    }
    // (Inlined: built as the stage is, AVX2 or not.)
    by_count(
        k_n, [&]<std::size_t K>()
                 __attribute__((always_inline)) { sums<K>(out, d, sum, s.inv, m); });
    i += m;
    pos += m;
    if (pos == s.n) {
      pos = 0;
      const double* rings[k_group];
      for (std::size_t k = 0; k < k_n; ++k) rings[k] = s.ring[ch[k]].data();
      by_count(
          k_n, [&]<std::size_t K>()
                   __attribute__((always_inline)) { ring_sums<K>(rings, s.n, sum); });
      for (std::size_t k = 0; k < k_n; ++k) out[k][m - 1] = sum[k] * s.inv;
    }
  }
  for (std::size_t k = 0; k < k_n; ++k) s.sum[ch[k]] = sum[k];
}

/// One stage over n cycles: the held channels filled, the others in groups.
[[gnu::always_inline]] inline void stage_body(BoxChain::Average& s, const double* const* x,
                                              double* const* y, std::size_t channels,
                                              std::size_t n) {
  std::size_t ch[k_group];
  std::size_t k_n = 0;
  for (std::size_t c = 0; c < channels; ++c) {
    if (n >= k_steady_min && held(s, c, x[c], y[c], n)) continue;
    ch[k_n++] = c;
    if (k_n == k_group) group(s, x, y, ch, k_n, n), k_n = 0;
  }
  if (k_n > 0) group(s, x, y, ch, k_n, n);
  s.pos = (s.pos + n) % s.n;
}

void stage(BoxChain::Average& s, const double* const* x, double* const* y, std::size_t channels,
           std::size_t n) {
  stage_body(s, x, y, channels, n);
}

// The same arithmetic element by element (no FMA), in wider registers.
__attribute__((target("avx2"))) void stage_avx2(BoxChain::Average& s, const double* const* x,
                                                double* const* y, std::size_t channels,
                                                std::size_t n) {
  stage_body(s, x, y, channels, n);
}

}  // namespace

bool BoxChain::applies(const FilterConfig& cfg) noexcept {
  return std::all_of(cfg.stages.begin(), cfg.stages.end(), [](const Stage& s) {
    return s.kind == StageKind::MovingAverage || s.kind == StageKind::ConstAccel;
  });
}

BoxChain::BoxChain(const FilterConfig& cfg, std::size_t channels) {
  for (const int n : taps(cfg)) {
    Average s;
    s.n = static_cast<std::size_t>(n);
    s.inv = 1.0 / n;
    s.ring.assign(channels, std::vector<double>(s.n, 0.0));
    s.sum.assign(channels, 0.0);
    s.held_bits.assign(channels, k_no_bits);
    s.held_sum.assign(channels, 0.0);
    s.ring_bits.assign(channels, k_no_bits);
    stages_.push_back(std::move(s));
  }
}

void BoxChain::reset(const double* values) {
  for (Average& s : stages_) {
    for (std::size_t c = 0; c < s.ring.size(); ++c) {
      std::fill(s.ring[c].begin(), s.ring[c].end(), values[c]);
      s.sum[c] = values[c] * static_cast<double>(s.n);
      s.ring_bits[c] = std::bit_cast<std::uint64_t>(values[c]);
    }
    s.pos = 0;
  }
}

void BoxChain::step_block(double* const* x, std::size_t n) { step_block(x, x, n); }

void BoxChain::step_block(const double* const* in, double* const* out, std::size_t n) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  const double* const* from = in;  // the first stage reads `in`, the others `out`
  for (Average& s : stages_) {
    (avx2 ? stage_avx2 : stage)(s, from, out, s.sum.size(), n);
    from = out;
  }
}

}  // namespace rotsync::smoothing
