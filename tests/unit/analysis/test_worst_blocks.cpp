// WorstBlocks (streaming, memory bounded by the number kept) against the direct computation:
// every sample's |error| per NC line, the first sample of each line's largest, all lines
// sorted (larger error first, then the earlier line), the first n. Random runs revisit lines
// (loops, subprograms), repeat errors exactly (ties within a line and across lines) and
// interleave rapid moves; the same samples as columns (`add_columns`) too.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <vector>

#include "rotsync/analysis/worst_blocks.hpp"

namespace rotsync::analysis {
namespace {

Path numbered_path(int points) {
  std::vector<PathPoint> pts(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    PathPoint& p = pts[static_cast<std::size_t>(i)];
    p.tip = Vec3(i, 0.0, 0.0);
    p.feed_mm_s = 10.0;
    p.source_line = i + 1;
    p.block_number = 10 * i;
  }
  return *make_path(std::move(pts));
}

std::vector<BlockError> direct(const Path& path, const std::vector<Sample>& samples,
                               std::size_t n) {
  std::map<int, BlockError> by_line;
  for (const Sample& s : samples) {
    if (s.rapid || s.line <= 0) continue;
    const double e = std::abs(s.error_mm);
    const auto it = by_line.find(s.line);
    if (it == by_line.end() || e > it->second.error_mm) {
      by_line[s.line] = {s.line, path.points[s.near_segment].block_number, s.t_s, e};
    }
  }
  std::vector<BlockError> all;
  for (const auto& [line, b] : by_line) all.push_back(b);
  std::sort(all.begin(), all.end(), [](const BlockError& a, const BlockError& b) {
    return a.error_mm != b.error_mm ? a.error_mm > b.error_mm : a.line < b.line;
  });
  if (all.size() > n) all.resize(n);
  return all;
}

TEST(WorstBlocks, EqualsThePerLineMaximumSortedOnRandomRunsThatRevisitLines) {
  const Path path = numbered_path(40);
  std::mt19937 rng(25);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<Sample> samples;
    double t = 0.0;
    const int runs = 1 + static_cast<int>(rng() % 60);
    for (int r = 0; r < runs; ++r) {
      const std::size_t seg = 1 + rng() % 39;  // a run of one block, a line met again later
      const int cycles = 1 + static_cast<int>(rng() % 6);
      for (int c = 0; c < cycles; ++c) {
        Sample s;
        s.t_s = (t += 1e-3);
        s.near_segment = seg;
        s.line = path.points[seg].source_line;
        s.rapid = rng() % 7 == 0;
        // Few distinct values: ties within a line and across lines; both signs.
        s.error_mm = 1e-3 * static_cast<double>(rng() % 9) * (rng() % 2 ? 1.0 : -1.0);
        samples.push_back(s);
      }
    }
    for (const std::size_t n :
         {std::size_t{0}, std::size_t{1}, std::size_t{3}, std::size_t{1000}}) {
      WorstBlocks w(path, n);
      for (const Sample& s : samples) w.add(s);
      // The same samples as columns (the simulator's blocks, here of 1-17 samples).
      WorstBlocks wc(path, n);
      for (std::size_t first = 0; first < samples.size();) {
        const std::size_t m = std::min<std::size_t>(1 + rng() % 17, samples.size() - first);
        std::vector<double> t_s, err;
        std::vector<int> line;
        std::vector<std::size_t> seg;
        std::unique_ptr<bool[]> rapid(new bool[m]);
        for (std::size_t i = 0; i < m; ++i) {
          const Sample& s = samples[first + i];
          t_s.push_back(s.t_s), err.push_back(s.error_mm), line.push_back(s.line);
          seg.push_back(s.near_segment), rapid[i] = s.rapid;
        }
        SampleColumns c;
        c.n = m, c.t_s = t_s.data(), c.error_mm = err.data(), c.line = line.data();
        c.rapid = rapid.get(), c.near_segment = seg.data();
        wc.add_columns(c);
        first += m;
      }
      const std::vector<BlockError> want = direct(path, samples, n);
      for (const std::vector<BlockError>& got : {w.finish(), wc.finish()}) {
        ASSERT_EQ(got.size(), want.size()) << "trial " << trial << " n " << n;
        for (std::size_t i = 0; i < got.size(); ++i) {
          EXPECT_EQ(got[i].line, want[i].line) << "trial " << trial << " n " << n << " #" << i;
          EXPECT_EQ(got[i].block_number, want[i].block_number);
          EXPECT_EQ(got[i].t_s, want[i].t_s);
          EXPECT_EQ(got[i].error_mm, want[i].error_mm);
        }
      }
    }
  }
}

}  // namespace
}  // namespace rotsync::analysis
