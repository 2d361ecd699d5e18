// Reader throughput on a generated five-axis program of 10^6 blocks (target >= 100 MB/s on
// one core), and LinuxCNC's own interpreter (rs274 -g) on the same file for comparison.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "rotsync/nc/reader.hpp"

namespace {

/// Just under 10⁶ blocks: the reader refuses a path of more than 10⁶ points, and the start
/// point and the G0 take two of them.
constexpr int k_blocks = 999'990;

/// A CAM-like five-axis program: N words, G1 X Y Z B C with 4 decimals, a feed every 1000
/// blocks. Valid for LinuxCNC (and any ISO reader).
const std::string& program() {
  static const std::string text = [] {
    std::string s =
        "%\n(rotsync bench: 999990 five-axis blocks)\nG21 G90 G17 G94 G40 G49 G64 P0.001\n"
        "G0 X50 Y0 Z0 B0 C0\n";
    s.reserve(static_cast<std::size_t>(k_blocks) * 64);
    auto it = std::back_inserter(s);
    for (int i = 1; i <= k_blocks; ++i) {
      const double u = i * 1e-4;
      const double r = 50.0 + 10.0 * std::sin(7.0 * u);
      if (i % 1000 == 1) {
        fmt::format_to(it, "N{} G1 X{:.4f} Y{:.4f} Z{:.4f} B{:.4f} C{:.4f} F{}\n", i,
                       r * std::cos(u), r * std::sin(u), 5.0 * std::sin(3.0 * u),
                       30.0 * std::sin(u), std::fmod(u * 57.29577951308232, 360.0),
                       2000 + i % 7000);
      } else {
        fmt::format_to(it, "N{} X{:.4f} Y{:.4f} Z{:.4f} B{:.4f} C{:.4f}\n", i, r * std::cos(u),
                       r * std::sin(u), 5.0 * std::sin(3.0 * u), 30.0 * std::sin(u),
                       std::fmod(u * 57.29577951308232, 360.0));
      }
    }
    s += "M2\n%\n";
    return s;
  }();
  return text;
}

void BM_ReadFiveAxisProgram(benchmark::State& state) {
  const std::string& text = program();
  rotsync::nc::ReadOptions opt;
  opt.dialect = rotsync::nc::Dialect::Linuxcnc;
  std::size_t points = 0;
  for (auto _ : state) {
    auto r = rotsync::nc::read_program(text, "bench.ngc", opt);
    if (!r) {
      state.SkipWithError(r.error().to_string().c_str());
      return;
    }
    points = r->path.size();
    benchmark::DoNotOptimize(r->path.s_mm.back());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * k_blocks);
  state.counters["MB"] = static_cast<double>(text.size()) / 1e6;
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_ReadFiveAxisProgram)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// rs274 -g on the same file (wall time of the process, output to /dev/null).
void BM_Rs274SameProgram(benchmark::State& state) {
  const char* bin = "/usr/bin/rs274";
  if (!std::filesystem::exists(bin)) {
    state.SkipWithError("rs274 (linuxcnc-uspace) not installed");
    return;
  }
  const std::string& text = program();
  const auto dir = std::filesystem::temp_directory_path() / "rotsync_bench_nc";
  std::filesystem::create_directories(dir);
  const auto file = dir / "bench.ngc";
  std::ofstream(file, std::ios::binary) << text;
  const std::string cmd =
      fmt::format("'{}' -g '{}' > /dev/null 2>&1 < /dev/null", bin, file.string());
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = std::system(cmd.c_str());
    const auto t1 = std::chrono::steady_clock::now();
    if (rc != 0) {
      state.SkipWithError("rs274 failed");
      break;
    }
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
  std::filesystem::remove_all(dir);
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * k_blocks);
}
BENCHMARK(BM_Rs274SameProgram)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(1);

}  // namespace
