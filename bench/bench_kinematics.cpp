// Kinematics per-cycle costs: FK, IK by continuity, all branches, for every built-in machine.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"

namespace {

using rotsync::Axes5;
using rotsync::Pose;
namespace k = rotsync::kinematics;

/// Machine and a ring of reachable poses, built once per benchmark.
struct Fixture {
  k::Machine m;
  std::vector<Axes5> axes;
  std::vector<Pose> poses;
  explicit Fixture(std::size_t machine) : m(k::builtin_machines()[machine]) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> lin(-100.0, 100.0), rot(-1.0, 1.0);
    for (int i = 0; i < 1024; ++i) {
      Axes5 a;
      a.v = {lin(rng), lin(rng), lin(rng), rot(rng), rot(rng)};
      axes.push_back(a);
      poses.push_back(k::forward(m, a));
    }
  }
};

void BM_Forward(benchmark::State& st) {
  Fixture f(static_cast<std::size_t>(st.range(0)));
  std::size_t i = 0;
  for (auto _ : st) {
    benchmark::DoNotOptimize(k::forward(f.m, f.axes[i++ & 1023]));
  }
  st.SetLabel(f.m.name);
}

void BM_InverseContinuity(benchmark::State& st) {
  Fixture f(static_cast<std::size_t>(st.range(0)));
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t j = i++ & 1023;
    benchmark::DoNotOptimize(k::inverse(f.m, f.poses[j], f.axes[j]));
  }
  st.SetLabel(f.m.name);
}

void BM_InverseBranches(benchmark::State& st) {
  Fixture f(static_cast<std::size_t>(st.range(0)));
  std::size_t i = 0;
  for (auto _ : st) {
    const std::size_t j = i++ & 1023;
    benchmark::DoNotOptimize(k::inverse_branches(f.m, f.poses[j], f.axes[j]));
  }
  st.SetLabel(f.m.name);
}

const int k_machines = static_cast<int>(k::builtin_machines().size());

BENCHMARK(BM_Forward)->DenseRange(0, k_machines - 1);
BENCHMARK(BM_InverseContinuity)->DenseRange(0, k_machines - 1);
BENCHMARK(BM_InverseBranches)->DenseRange(0, k_machines - 1);

}  // namespace
