#include "rotsync/smoothing/box_chain.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace rotsync::smoothing {
namespace {

constexpr std::size_t k_run = 256;        // cycles per pass of the differences
constexpr std::size_t k_steady_min = 16;  // shorter blocks are never checked for a held value
constexpr std::uint64_t k_no_bits = 0x7FF8'DEAD'0000'0001ULL;  // a NaN: never a held value

double ring_sum(const double* ring, std::size_t n) {
  double s = 0.0;
  for (std::size_t j = 0; j < n; ++j) s += ring[j];
  return s;
}

/// Channel c over n cycles if its ring and inputs all hold one finite value v (the bits
/// compared): each cycle adds v - v = +0 to the sum (which turns a sum of -0 into +0 at the
/// first cycle and changes nothing after), the ring keeps v, a wrap sets the sum to the
/// ring's. False (nothing changed) otherwise.
[[gnu::always_inline]] inline bool held(BoxChain::Average& s, std::size_t c, double* io,
                                        std::size_t n) {
  const double v = io[0];
  if (!std::isfinite(v)) return false;
  const std::uint64_t vb = std::bit_cast<std::uint64_t>(v);
  const double* ring = s.ring[c].data();
  // The last input and the oldest slot first: a moving channel fails here.
  if (std::bit_cast<std::uint64_t>(io[n - 1]) != vb ||
      std::bit_cast<std::uint64_t>(ring[s.pos]) != vb) {
    return false;
  }
  std::uint64_t diff = 0;
  for (std::size_t i = 0; i < n; ++i) diff |= std::bit_cast<std::uint64_t>(io[i]) ^ vb;
  for (std::size_t j = 0; j < s.n; ++j) diff |= std::bit_cast<std::uint64_t>(ring[j]) ^ vb;
  if (diff != 0) return false;
  double sum = s.sum[c] + (v - v);
  std::size_t pos = s.pos;
  for (std::size_t i = 0; i < n;) {
    const std::size_t m = std::min(n - i, s.n - pos);
    pos += m;
    if (pos == s.n) {
      std::fill_n(io + i, m - 1, sum * s.inv);
      pos = 0;
      // The ring's sum, n times v in slot order: kept from the last wrap of this value.
      if (s.held_bits[c] != vb) s.held_bits[c] = vb, s.held_sum[c] = ring_sum(ring, s.n);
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
void sums(double* const* out, const double (*d)[k_run], double* sum, double inv, std::size_t m) {
  double s[K];
  for (std::size_t k = 0; k < K; ++k) s[k] = sum[k];
  for (std::size_t j = 0; j < m; ++j) {
    for (std::size_t k = 0; k < K; ++k) {
      s[k] += d[k][j];
      out[k][j] = s[k] * inv;
    }
  }
  for (std::size_t k = 0; k < K; ++k) sum[k] = s[k];
}

using Sums = void (*)(double* const*, const double (*)[k_run], double*, double, std::size_t);

/// One stage over n cycles for up to k_group channels (indices `ch`, none held), in runs of
/// cycles up to the ring's end: the differences in - slot (one loop per channel), then the
/// running sums and their outputs (the serial part), at a wrap the sum anew from the ring in
/// slot order (no rounding accumulates; the output of the cycle that wrapped uses it).
[[gnu::always_inline]] inline void group(BoxChain::Average& s, double* const* x,
                                         const std::size_t* ch, std::size_t k_n, std::size_t n) {
  double d[k_group][k_run];
  double sum[k_group];
  double* out[k_group];
  for (std::size_t k = 0; k < k_n; ++k) sum[k] = s.sum[ch[k]];
  std::size_t pos = s.pos;
  for (std::size_t i = 0; i < n;) {
    const std::size_t m = std::min({n - i, s.n - pos, k_run});
    for (std::size_t k = 0; k < k_n; ++k) {
      double* __restrict in = x[ch[k]] + i;
      double* __restrict slot = s.ring[ch[k]].data() + pos;
      double* __restrict dk = d[k];
      for (std::size_t j = 0; j < m; ++j) {
        dk[j] = in[j] - slot[j];
        slot[j] = in[j];
      }
      out[k] = in;
    }
    constexpr Sums k_sums[k_group] = {sums<1>, sums<2>, sums<3>, sums<4>, sums<5>};
    k_sums[k_n - 1](out, d, sum, s.inv, m);
    i += m;
    pos += m;
    if (pos == s.n) {
      pos = 0;
      for (std::size_t k = 0; k < k_n; ++k) {
        sum[k] = ring_sum(s.ring[ch[k]].data(), s.n);
        out[k][m - 1] = sum[k] * s.inv;
      }
    }
  }
  for (std::size_t k = 0; k < k_n; ++k) s.sum[ch[k]] = sum[k];
}

/// One stage over n cycles: the held channels filled, the others in groups.
[[gnu::always_inline]] inline void stage_body(BoxChain::Average& s, double* const* x,
                                              std::size_t channels, std::size_t n) {
  std::size_t ch[k_group];
  std::size_t k_n = 0;
  for (std::size_t c = 0; c < channels; ++c) {
    if (n >= k_steady_min && held(s, c, x[c], n)) continue;
    ch[k_n++] = c;
    if (k_n == k_group) group(s, x, ch, k_n, n), k_n = 0;
  }
  if (k_n > 0) group(s, x, ch, k_n, n);
  s.pos = (s.pos + n) % s.n;
}

void stage(BoxChain::Average& s, double* const* x, std::size_t channels, std::size_t n) {
  stage_body(s, x, channels, n);
}

// The same arithmetic element by element (no FMA), in wider registers.
__attribute__((target("avx2"))) void stage_avx2(BoxChain::Average& s, double* const* x,
                                                std::size_t channels, std::size_t n) {
  stage_body(s, x, channels, n);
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
    stages_.push_back(std::move(s));
  }
}

void BoxChain::reset(const double* values) {
  for (Average& s : stages_) {
    for (std::size_t c = 0; c < s.ring.size(); ++c) {
      std::fill(s.ring[c].begin(), s.ring[c].end(), values[c]);
      s.sum[c] = values[c] * static_cast<double>(s.n);
    }
    s.pos = 0;
  }
}

void BoxChain::step_block(double* const* x, std::size_t n) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  for (Average& s : stages_) (avx2 ? stage_avx2 : stage)(s, x, s.sum.size(), n);
}

}  // namespace rotsync::smoothing
