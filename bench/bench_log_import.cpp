// Reading and analysing logged axis data: rows per second for a 1 ms log of the reversal test.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include "rotsync/analysis/log_import.hpp"
#include "rotsync/analysis/reversal.hpp"

namespace {

struct Fixture {
  rotsync::kinematics::Machine m = rotsync::kinematics::paper_machine();
  rotsync::testpiece::ReversalConfig test{};
  std::string text;
  rotsync::Path path;
  Fixture() {
    test.feed_mm_min = 1500;  // 7.3 s of motion: about 7500 rows
    text = "t,X,Y,Z,B,C\n";
    (void)rotsync::analysis::run_reversal(test, m, {}, [&](const rotsync::Sample& s) {
      text += fmt::format("{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f}\n", s.t_s, s.cmd[0], s.cmd[1],
                          s.cmd[2], rotsync::rad_to_deg(s.cmd[3]), rotsync::rad_to_deg(s.cmd[4]));
    });
    path = std::move(rotsync::testpiece::reversal_path(test, m)).value_or_throw();
  }
};

void BM_ParseLog(benchmark::State& st) {
  static Fixture f;
  auto map = rotsync::analysis::linuxcnc_preset(f.m);
  map.line.reset();
  std::size_t rows = 0;
  for (auto _ : st) {
    auto log = rotsync::analysis::parse_log(f.text, "bench", map);
    rows += log->size();
    benchmark::DoNotOptimize(log);
  }
  st.counters["rows/s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseLog)->Unit(benchmark::kMillisecond);

void BM_AnalyzeLog(benchmark::State& st) {
  static Fixture f;
  auto map = rotsync::analysis::linuxcnc_preset(f.m);
  map.line.reset();
  const auto log = std::move(rotsync::analysis::parse_log(f.text, "bench", map)).value_or_throw();
  rotsync::analysis::LogAnalysisConfig cfg;
  cfg.error_dir = rotsync::Vec3::UnitX();
  std::size_t rows = 0;
  for (auto _ : st) {
    auto r = rotsync::analysis::analyze_log(log, f.path, f.m, cfg);
    rows += r->cycles;
    benchmark::DoNotOptimize(r);
  }
  st.counters["rows/s"] = benchmark::Counter(static_cast<double>(rows), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AnalyzeLog)->Unit(benchmark::kMillisecond);

}  // namespace
