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

/// One stage over n cycles, channel by channel, in runs of cycles up to the ring's end: the
/// differences in - slot (one loop), then the running sum and its output (the serial part),
/// the same operations in the same order as cycle by cycle.
[[gnu::always_inline]] inline void stage_body(BoxChain::Average& s, double* const* x,
                                              std::size_t channels, std::size_t n) {
  const double inv = s.inv;
  for (std::size_t c = 0; c < channels; ++c) {
    double* io = x[c];
    if (n >= k_steady_min && held(s, c, io, n)) continue;
    double* ring = s.ring[c].data();
    double sum = s.sum[c];
    std::size_t pos = s.pos;
    for (std::size_t i = 0; i < n;) {
      const std::size_t m = std::min({n - i, s.n - pos, k_run});
      double d[k_run];
      double* __restrict in = io + i;
      double* __restrict slot = ring + pos;
      for (std::size_t j = 0; j < m; ++j) {
        d[j] = in[j] - slot[j];
        slot[j] = in[j];
      }
      std::size_t j = 0;
      for (; j + 4 <= m; j += 4) {  // unrolled: the same additions in the same order
        sum += d[j];
        in[j] = sum * inv;
        sum += d[j + 1];
        in[j + 1] = sum * inv;
        sum += d[j + 2];
        in[j + 2] = sum * inv;
        sum += d[j + 3];
        in[j + 3] = sum * inv;
      }
      for (; j < m; ++j) {
        sum += d[j];
        in[j] = sum * inv;
      }
      i += m;
      pos += m;
      if (pos == s.n) {
        // Anew from the ring in slot order (no rounding accumulates); the output of the
        // cycle that wrapped uses it.
        pos = 0;
        sum = ring_sum(ring, s.n);
        in[m - 1] = sum * inv;
      }
    }
    s.sum[c] = sum;
  }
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
