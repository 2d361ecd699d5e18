// Time series output (report/series): the cost of one CSV row with the fmt formats it used to
// be written with against std::to_chars (the same bytes), and the default `rotsync reversal`
// (three feeds x two schemes, the paper's settings) with each series format, so that the
// ratio csv / none is measured in one run. Run interleaved:
//   bench_report --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <iterator>
#include <unistd.h>

#include <fmt/format.h>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/report/series.hpp"

namespace {

using namespace rotsync;

Sample typical_sample() {
  Sample s;
  s.t_s = 1.234;
  s.s_ref_mm = 91.80000000001;
  s.ref = {121.165930482, -91.805684440, 0.0, 0.0, 0.523598776};
  s.cmd = {121.285981239, -91.800000888, 0.0, 0.0, 0.523498776};
  s.tip = Vec3(121.286000015, -91.799976081, 0.0);
  s.error_mm = 1.506023750e-08;
  s.distance_mm = 1.506023750e-08;
  return s;
}

/// The row as it was formatted before (fmt with run-time format strings).
void fmt_row(std::string& out, const Sample& s) {
  auto it = std::back_inserter(out);
  auto axes = [&](const Axes5& a) {
    fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9f},{:.9f}", a[0], a[1], a[2], rad_to_deg(a[3]),
                   rad_to_deg(a[4]));
  };
  fmt::format_to(it, "{:.6f},{:.9g}", s.t_s, s.s_ref_mm);
  axes(s.ref);
  axes(s.cmd);
  fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9e},{:.9e}", s.tip.x(), s.tip.y(), s.tip.z(),
                 s.error_mm, s.distance_mm);
  out += '\n';
}

void BM_CsvRowFmt(benchmark::State& state) {
  Sample s = typical_sample();
  std::string out;
  for (auto _ : state) {
    out.clear();
    s.t_s += 0.001;
    fmt_row(out, s);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_CsvRowToChars(benchmark::State& state) {
  Sample s = typical_sample();
  std::string out;
  for (auto _ : state) {
    out.clear();
    s.t_s += 0.001;
    report::append_series_row(out, s);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}

/// The default `rotsync reversal`: F3060, 7120, 9180 x MCS, WCS, FIR 0.1 + 0.064 s, 1 ms,
/// on one thread, writing its series in `format` into a scratch directory.
void reversal_default(benchmark::State& state, report::SeriesFormat format) {
  const auto m = kinematics::builtin_machine("paper-bc");
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / fmt::format("rotsync_bench_series_{}", ::getpid());
  std::filesystem::create_directories(dir);
  report::SeriesOptions opts;
  opts.format = format;
  std::size_t cycles = 0;
  for (auto _ : state) {
    for (double f : {3060.0, 7120.0, 9180.0}) {
      for (auto sch : {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs}) {
        testpiece::ReversalConfig t;  // the CLI's defaults
        t.axis = 'C';
        t.offset_mm = 121.286;
        t.length_mm = 183.6;
        t.peak_deg = 45.0;
        t.feed_mm_min = f;
        SimConfig sim;
        sim.scheme = sch;
        sim.filter = smoothing::moving_average_chain({0.1, 0.064}, 0.001);
        auto w = report::SeriesWriter::open(dir, "run", *m, false, opts);
        auto r = analysis::run_reversal(t, *m, sim, [&](const Sample& s) {
          w->add(s);
          ++cycles;
        });
        if (!r || !w->commit()) {
          state.SkipWithError("reversal run failed");
          return;
        }
      }
    }
  }
  std::filesystem::remove_all(dir);
  state.counters["cycles_per_s"] = benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
}

void BM_ReversalDefault_SeriesCsv(benchmark::State& s) { reversal_default(s, report::SeriesFormat::Csv); }
void BM_ReversalDefault_SeriesNpz(benchmark::State& s) { reversal_default(s, report::SeriesFormat::Npz); }
void BM_ReversalDefault_SeriesNone(benchmark::State& s) { reversal_default(s, report::SeriesFormat::None); }

}  // namespace

BENCHMARK(BM_CsvRowFmt);
BENCHMARK(BM_CsvRowToChars);
BENCHMARK(BM_ReversalDefault_SeriesCsv)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReversalDefault_SeriesNpz)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReversalDefault_SeriesNone)->Unit(benchmark::kMillisecond);
