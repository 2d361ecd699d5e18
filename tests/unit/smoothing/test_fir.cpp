// FIR chain: against a direct convolution and a running sum cycle by cycle (BoxChain, the
// block form), and one moving average on Eq. 7 against Eq. 8.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "rotsync/smoothing/box_chain.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/types.hpp"

using namespace rotsync;
using namespace rotsync::smoothing;

namespace {

/// y[k] = Σ_i (1/n) x[k-i] for each stage in turn, x[j<0] = x[0] (standstill before start).
std::vector<double> direct_convolution(const std::vector<double>& x, const std::vector<int>& taps) {
  std::vector<double> cur = x;
  for (int n : taps) {
    std::vector<double> out(cur.size());
    for (std::size_t k = 0; k < cur.size(); ++k) {
      double s = 0.0;
      for (int i = 0; i < n; ++i) {
        const long j = static_cast<long>(k) - i;
        s += cur[static_cast<std::size_t>(std::max(0L, j))];
      }
      out[k] = s / n;
    }
    cur = out;
  }
  return cur;
}

}  // namespace

TEST(Fir, ChainEqualsDirectConvolutionOnRandomInput) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-100.0, 100.0);
  const FilterConfig cfg = moving_average_chain({0.013, 0.007, 0.001, 0.021}, 0.001);
  ASSERT_TRUE(validate(cfg));
  std::array<std::vector<double>, 5> x;
  for (auto& ch : x) {
    ch.resize(3000);
    for (double& v : ch) v = u(rng);
  }
  FilterChain<5> f(cfg);
  f.reset({x[0][0], x[1][0], x[2][0], x[3][0], x[4][0]});
  std::array<std::vector<double>, 5> y;
  for (std::size_t k = 0; k < 3000; ++k) {
    const auto o = f.step({x[0][k], x[1][k], x[2][k], x[3][k], x[4][k]});
    for (std::size_t c = 0; c < 5; ++c) y[c].push_back(o[c]);
  }
  for (std::size_t c = 0; c < 5; ++c) {
    const auto ref = direct_convolution(x[c], taps(cfg));
    for (std::size_t k = 0; k < 3000; ++k)
      ASSERT_NEAR(y[c][k], ref[k], 1e-10) << "ch " << c << " k " << k;
  }
}

TEST(Fir, KernelIsTheConvolutionOfBoxesWithSummedMoments) {
  const FilterConfig cfg = moving_average_chain({0.1, 0.064}, 0.001);
  const auto h = kernel(cfg);
  ASSERT_EQ(h.size(), 100u + 64u - 1u);
  double sum = 0.0;
  for (double w : h) sum += w;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  const KernelMoments m = moments(h, cfg.cycle_s);
  // Box of n taps: mean (n-1)Δt/2, variance (n²-1)Δt²/12; moments add under convolution.
  EXPECT_NEAR(m.mean_delay_s, (99 * 0.001 + 63 * 0.001) / 2, 1e-12);
  EXPECT_NEAR(m.variance_s2, ((100.0 * 100 - 1) + (64.0 * 64 - 1)) * 1e-6 / 12, 1e-12);
  EXPECT_EQ(span_cycles(cfg), 162);
}

TEST(Fir, StepInFeedSettlesAfterTheSpanAndRampIsDelayedByTheMean) {
  const FilterConfig cfg = moving_average_chain({0.02, 0.01}, 0.001);
  FilterChain<1> f(cfg);
  f.reset({0.0});
  // Ramp x = k (a constant feed): after the span the output is x delayed by the mean delay.
  const double mean_cycles = (19 + 9) / 2.0;
  for (int k = 0; k < 200; ++k) {
    const double y = f.step({static_cast<double>(k)})[0];
    if (k >= span_cycles(cfg)) ASSERT_NEAR(y, k - mean_cycles, 1e-9) << k;
  }
}

TEST(Fir, RunningSumDoesNotDriftOverMillionsOfCycles) {
  const FilterConfig cfg = moving_average_chain({0.1, 0.064}, 0.001);
  FilterChain<1> f(cfg);
  f.reset({1e4});
  double y = 0.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 2'000'000; ++k) y = f.step({1e4 + (k < 1'999'000 ? 1e3 * u(rng) : 0.0)})[0];
  EXPECT_NEAR(y, 1e4, 1e-9);  // the last 1000 inputs are exactly 1e4
}

TEST(Fir, TimeConstantIsRoundedToWholeCycles) {
  const FilterConfig cfg = moving_average_chain({0.0645, 0.0104}, 0.001);
  const auto n = taps(cfg);
  EXPECT_EQ(n[0], 65);  // round(64.5) = 65 (half away from zero)
  EXPECT_EQ(n[1], 10);
  EXPECT_NEAR(effective_time_constants(cfg)[1], 0.010, 1e-15);
}

TEST(Fir, ValidateRejectsBadChains) {
  EXPECT_FALSE(validate(moving_average_chain({0.1, -0.064}, 0.001)));
  EXPECT_FALSE(validate(moving_average_chain({0.0005}, 0.001)));  // shorter than the cycle
  EXPECT_FALSE(validate(moving_average_chain({}, 0.001)));
  EXPECT_FALSE(validate(moving_average_chain({0.1}, 0.0)));
  EXPECT_FALSE(validate(moving_average_chain({NAN}, 0.001)));
  const auto r = validate(moving_average_chain({0.0005}, 0.001));
  EXPECT_NE(r.error().message.find("shorter than the cycle"), std::string::npos);
}

// One moving average T1 on the signals of Eq. 7 against the exact continuous filter, Eq. 8.
// The n-tap average of samples at t, t-Δt, … is the midpoint rule of (1/T)∫ over
// [t - T + Δt/2, t + Δt/2], i.e. Eq. 8 at t + Δt/2, within (Δt²/24)·max|S''|.
TEST(Fir, MovingAverageOnEq7MatchesEq8) {
  const double X0 = 121.286, F = 9180.0 / 60.0, w = deg_to_rad(4500.0 / 60.0);
  const double T = 0.1, dt = 0.001;
  const FilterConfig cfg = moving_average_chain({T}, dt);
  FilterChain<4> f(cfg);
  auto sig = [&](double t) -> std::array<double, 4> {
    return {X0 * std::cos(w * t), F * t * std::sin(w * t), -X0 * std::sin(w * t),
            F * t * std::cos(w * t)};
  };
  auto eq8 = [&](double t) -> std::array<double, 4> {
    const double a = w * (t - T);
    return {2 * X0 * std::sin(w * T / 2) * std::cos(w / 2 * (2 * t - T)) / (w * T),
            F * (-std::sin(a) + a * std::cos(a) + std::sin(w * t) - w * t * std::cos(w * t)) /
                (w * w * T),
            -2 * X0 * std::sin(w * T / 2) * std::sin(w / 2 * (2 * t - T)) / (w * T),
            F * (-std::cos(a) - a * std::sin(a) + std::cos(w * t) + w * t * std::sin(w * t)) /
                (w * w * T)};
  };
  // |S''| bounds over t <= 1.2 s: X0 w² for S1; F(2w + t w²) for S2.
  const double tmax = 1.2;
  const double tol[4] = {dt * dt / 24 * X0 * w * w, dt * dt / 24 * F * (2 * w + tmax * w * w),
                         dt * dt / 24 * X0 * w * w, dt * dt / 24 * F * (2 * w + tmax * w * w)};
  // Start in the past so that the window is full from t = 0.
  const int n0 = -200;
  f.reset(sig(n0 * dt));
  for (int k = n0; k * dt <= tmax; ++k) {
    const auto y = f.step(sig(k * dt));
    if (k - n0 < 100) continue;
    const auto e = eq8(k * dt + dt / 2);
    for (int c = 0; c < 4; ++c) ASSERT_NEAR(y[c], e[c], tol[c] * 1.01) << "c " << c << " k " << k;
  }
  // The paper's rC* = ω(t − T1/2): a ramp is delayed by the mean.
}

namespace {

/// A moving average of n taps as the header specifies it, one cycle at a time: the running
/// sum += x - (the value n cycles ago), recomputed from the n values in ring order each time
/// the ring wraps, output sum / n as sum · (1/n).
struct RunningSum {
  std::vector<double> ring;
  double sum;
  std::size_t pos = 0;
  RunningSum(std::size_t n, double v) : ring(n, v), sum(v * static_cast<double>(n)) {}
  double step(double x) {
    sum += x - ring[pos];
    ring[pos] = x;
    if (++pos == ring.size()) {
      pos = 0;
      sum = 0.0;
      for (double r : ring) sum += r;
    }
    return sum * (1.0 / static_cast<double>(ring.size()));
  }
};

}  // namespace

// BoxChain (the differences, then the running sum; a channel holding one value filled)
// equals the cycle-by-cycle running sum, and so FilterChain, bit for bit: channels that move, hold
// 0, hold -0 (the sum's sign turns at the first cycle), hold a value whose n-fold sum does not
// divide back to it, hold and then move inside a block, or move in a block's last cycles only
// (the ring then holds the value in its oldest slot but not in all); blocks of 1, 17 and 256
// cycles, several wraps of the 7-tap stage inside a block.
TEST(Fir, BoxChainEqualsTheRunningSumCycleByCycle) {
  const FilterConfig cfg = moving_average_chain({0.1, 0.007}, 0.001);
  ASSERT_TRUE(BoxChain::applies(cfg));
  const std::array<double, 5> start{1.25, 0.0, -0.0, 0.1, 0.5};
  BoxChain chain(cfg, 5);
  chain.reset(start.data());
  FilterChain<5> reference(cfg);
  reference.reset(start);
  std::vector<RunningSum> first, second;
  for (double v : start) first.emplace_back(100, v), second.emplace_back(7, v);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::size_t cycle = 0;
  for (const std::size_t n : {256, 1, 17, 256, 256, 100, 256, 256, 256, 5, 256}) {
    std::array<std::vector<double>, 5> x;
    for (std::size_t c = 0; c < 5; ++c) x[c].resize(n);
    for (std::size_t i = 0; i < n; ++i, ++cycle) {
      x[0][i] = u(rng);                                     // moves
      x[1][i] = 0.0;                                        // holds 0
      x[2][i] = cycle < 1500 ? -0.0 : 0.3;                  // holds -0, then moves on
      x[3][i] = cycle < 700 || cycle > 900 ? 0.1 : u(rng);  // holds, moves, holds
      // Holds, moves in the last 3 cycles of a block, holds from the next block on: the
      // ring's oldest slot holds the value again while its newest do not.
      x[4][i] = cycle >= 783 && cycle < 786 ? u(rng) : 0.5;
    }
    std::array<std::array<double, 5>, 256> want{}, chain_out{};
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < 5; ++c) want[i][c] = second[c].step(first[c].step(x[c][i]));
      chain_out[i] = reference.step({x[0][i], x[1][i], x[2][i], x[3][i], x[4][i]});
    }
    double* const xs[5] = {x[0].data(), x[1].data(), x[2].data(), x[3].data(), x[4].data()};
    chain.step_block(xs, n);
    const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < 5; ++c) {
        ASSERT_EQ(bits(x[c][i]), bits(want[i][c])) << "channel " << c << " cycle " << cycle - n + i;
        ASSERT_EQ(bits(chain_out[i][c]), bits(want[i][c])) << "FilterChain, channel " << c;
      }
    }
  }
}
