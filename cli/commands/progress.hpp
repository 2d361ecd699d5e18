#pragma once
// The progress display of the simulating commands on stderr (docs/progress.md): one line
// updated in place on a terminal, a few plain lines (25, 50, 75, 100 %) otherwise. The
// numbers come from run::ProgressMeter; this file only prints them.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "rotsync/run/progress.hpp"

namespace rotsync::cli {

/// "reversal: 45 % (2/6 runs), 3.1 s, about 4 s left".
[[nodiscard]] std::string progress_text(const std::string& label, const run::ProgressState& s);

class TerminalProgress final : public run::ProgressObserver {
 public:
  TerminalProgress(std::string label, bool terminal, std::FILE* out = stderr)
      : label_(std::move(label)), terminal_(terminal), out_(out) {}
  void update(const run::ProgressState& s) override;
  void finish(const run::ProgressState& s) override;

 private:
  std::string label_;
  bool terminal_;
  std::FILE* out_;
  int quarters_printed_ = 0;  // plain lines: the last quarter (1 .. 4) printed
};

/// A command's progress: the meter its runs report to and the printer (none with --quiet).
/// Ends the display (finish) when it goes, also on an early return.
class CommandProgress {
 public:
  /// `quiet`: print nothing; `always`: also for short runs (--progress).
  CommandProgress(const std::string& label, std::vector<double> weights, bool quiet, bool always);
  ~CommandProgress() { meter_->finish(); }
  CommandProgress(const CommandProgress&) = delete;
  CommandProgress& operator=(const CommandProgress&) = delete;
  [[nodiscard]] run::ProgressMeter& meter() { return *meter_; }

 private:
  std::unique_ptr<TerminalProgress> printer_;
  std::unique_ptr<run::ProgressMeter> meter_;
};

}  // namespace rotsync::cli
