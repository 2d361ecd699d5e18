#include "rotsync/analysis/worst_blocks.hpp"

#include <cmath>
#include <iterator>

namespace rotsync::analysis {

WorstBlocks::WorstBlocks(const Path& path, std::size_t n) : path_(&path), n_(n) {}

void WorstBlocks::Kept::offer(const BlockError& b, std::size_t n) {
  // With n kept, a run no worse than the least of them changes nothing: a line not kept
  // would not count, and a kept line's entry is no better than the least, so this run does
  // not exceed it (the test below, without the look-up).
  if (order.size() == n && !Worse{}(b, *order.rbegin())) return;
  if (const auto it = error_of.find(b.line); it != error_of.end()) {
    // The line is kept: its largest error so far is the kept one (the first to reach it).
    if (!(b.error_mm > it->second)) return;
    order.erase(BlockError{b.line, -1, 0.0, it->second});
    order.insert(b);
    it->second = b.error_mm;
    return;
  }
  // Not kept: it was never among the worst n, or was dropped from them when n worse ones
  // were kept. Either way an earlier run of this line was worse than every kept entry and
  // so cannot count; this run counts if it is worse than the least of them.
  if (order.size() == n) {
    const auto least = std::prev(order.end());
    if (!Worse{}(b, *least)) return;
    error_of.erase(least->line);
    order.erase(least);
  }
  order.insert(b);
  error_of.emplace(b.line, b.error_mm);
}

[[gnu::always_inline]] inline void WorstBlocks::take(int line, std::size_t near_segment, double t_s,
                                                     double error_mm) {
  const double e = std::abs(error_mm);
  if (line != run_.line) {
    if (run_.line > 0) kept_.offer(run_, n_);
    run_ = {line, path_->points[near_segment].block_number, t_s, e};
  } else if (e > run_.error_mm) {
    run_ = {line, path_->points[near_segment].block_number, t_s, e};
  }
}

void WorstBlocks::add(const Sample& s) {
  if (s.rapid || s.line <= 0 || n_ == 0) return;
  take(s.line, s.near_segment, s.t_s, s.error_mm);
}

void WorstBlocks::add_columns(const SampleColumns& c) {
  if (n_ == 0) return;
  for (std::size_t i = 0; i < c.n; ++i) {
    if (!c.rapid[i] && c.line[i] > 0) take(c.line[i], c.near_segment[i], c.t_s[i], c.error_mm[i]);
  }
}

std::vector<BlockError> WorstBlocks::finish() const {
  Kept all = kept_;
  if (run_.line > 0) all.offer(run_, n_);
  return {all.order.begin(), all.order.end()};
}

}  // namespace rotsync::analysis
