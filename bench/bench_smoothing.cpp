// Whole-pipeline and filter throughput: the plain FIR case must stay >= 20 million cycles/s
// for the filter chain; controller-model features cost nothing when not configured.
#include <benchmark/benchmark.h>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace {

using namespace rotsync;

void run_chain(benchmark::State& state, const smoothing::FilterConfig& f) {
  smoothing::FilterChain<5> chain(f);
  chain.reset({0, 0, 0, 0, 0});
  std::array<double, 5> x{1, 2, 3, 4, 5};
  for (auto _ : state) {
    x[0] += 1e-3;
    benchmark::DoNotOptimize(x = chain.step(x));
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ChainPaperFir(benchmark::State& s) { run_chain(s, smoothing::paper_filter()); }
void BM_ChainExponential(benchmark::State& s) {
  smoothing::FilterConfig f;
  f.stages = {{smoothing::StageKind::Exponential, 0.05}};
  run_chain(s, f);
}
void BM_ChainBell(benchmark::State& s) {
  smoothing::FilterConfig f;
  f.stages = {{smoothing::StageKind::Bell, 0.08}};
  run_chain(s, f);
}

void run_pipeline(benchmark::State& state, const SimConfig& sim) {
  const auto m = kinematics::paper_machine();
  testpiece::ReversalConfig t;
  const Path p = testpiece::reversal_path(t, m).value_or_throw();
  const SimConfig cfg = analysis::reversal_sim_config(t, sim);
  std::size_t cycles = 0;
  for (auto _ : state) {
    auto st = simulate(p, m, cfg);
    cycles += st->cycles;
    benchmark::DoNotOptimize(st);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(cycles));
}

void BM_PipelinePaperFirMcs(benchmark::State& s) { run_pipeline(s, SimConfig{}); }
void BM_PipelineWithServo(benchmark::State& s) {
  SimConfig c;
  c.servo = servo::ServoConfig{};
  run_pipeline(s, c);
}
void BM_PipelinePerAxis(benchmark::State& s) {
  SimConfig c;
  c.axis_filter[4] = smoothing::moving_average_chain({0.05}, 0.001);
  run_pipeline(s, c);
}

BENCHMARK(BM_ChainPaperFir);
BENCHMARK(BM_ChainExponential);
BENCHMARK(BM_ChainBell);
BENCHMARK(BM_PipelinePaperFirMcs);
BENCHMARK(BM_PipelineWithServo);
BENCHMARK(BM_PipelinePerAxis);

}  // namespace
