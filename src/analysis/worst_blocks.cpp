#include "rotsync/analysis/worst_blocks.hpp"

#include <algorithm>
#include <cmath>

namespace rotsync::analysis {

WorstBlocks::WorstBlocks(const Path& path, std::size_t n) : path_(&path), n_(n) {
  int last = 0;
  for (const PathPoint& p : path.points) last = std::max(last, p.source_line);
  if (n_ > 0) by_line_.resize(static_cast<std::size_t>(last) + 1);
}

void WorstBlocks::add(const Sample& s) {
  if (s.rapid || s.line <= 0 || n_ == 0) return;
  const double e = std::abs(s.error_mm);
  const auto line = static_cast<std::size_t>(s.line);
  if (line >= by_line_.size()) [[unlikely]]
    by_line_.resize(line + 1);
  BlockError& b = by_line_[line];
  if (b.line == 0 || e > b.error_mm) {
    b = {s.line, path_->points[s.near_segment].block_number, s.t_s, e};
  }
}

std::vector<BlockError> WorstBlocks::finish() const {
  std::vector<BlockError> all;  // in the order of the lines
  for (const BlockError& b : by_line_) {
    if (b.line > 0) all.push_back(b);
  }
  const auto worse = [](const BlockError& a, const BlockError& b) {
    return a.error_mm != b.error_mm ? a.error_mm > b.error_mm : a.line < b.line;
  };
  const auto k = static_cast<std::ptrdiff_t>(std::min(n_, all.size()));
  std::partial_sort(all.begin(), all.begin() + k, all.end(), worse);
  all.resize(static_cast<std::size_t>(k));
  return all;
}

}  // namespace rotsync::analysis
