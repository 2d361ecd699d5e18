#include "commands/progress.hpp"

#include <cmath>

#include <fmt/format.h>

#include "commands/measure_common.hpp"

namespace rotsync::cli {
namespace {

std::string duration_text(double s) {
  if (s < 10.0) return fmt::format("{:.1f} s", std::max(0.0, s));
  if (s < 60.0) return fmt::format("{:.0f} s", s);
  const auto total = static_cast<long long>(std::lround(s));
  if (total < 3600) return fmt::format("{} min {:02} s", total / 60, total % 60);
  return fmt::format("{} h {:02} min", total / 3600, (total % 3600) / 60);
}

}  // namespace

std::string progress_text(const std::string& label, const run::ProgressState& s) {
  // Rounded down, so that 100 % means done.
  const int pct = static_cast<int>(std::floor(s.fraction * 100.0));
  std::string t = fmt::format("{}: {:3d} % ({}/{} run{}), {} elapsed", label, pct, s.runs_done,
                              s.runs, s.runs == 1 ? "" : "s", duration_text(s.elapsed_s));
  if (s.eta_s && s.fraction < 1.0) t += fmt::format(", about {} left", duration_text(*s.eta_s));
  return t;
}

void TerminalProgress::update(const run::ProgressState& s) {
  if (terminal_) {
    std::fprintf(out_, "\r\x1b[K%s", progress_text(label_, s).c_str());  // one line, in place
    std::fflush(out_);
    return;
  }
  const int q = static_cast<int>(std::floor(s.fraction * 4.0));
  if (q <= quarters_printed_ || q >= 4) return;  // 100 % is finish's line
  quarters_printed_ = q;
  std::fprintf(out_, "%s\n", progress_text(label_, s).c_str());
  std::fflush(out_);
}

void TerminalProgress::finish(const run::ProgressState& s) {
  if (terminal_) {
    std::fprintf(out_, "\r\x1b[K%s\n", progress_text(label_, s).c_str());
  } else {
    std::fprintf(out_, "%s\n", progress_text(label_, s).c_str());
  }
  std::fflush(out_);
}

CommandProgress::CommandProgress(const std::string& label, std::vector<double> weights,
                                 bool quiet, bool always) {
  if (!quiet) printer_ = std::make_unique<TerminalProgress>(label, stderr_is_terminal());
  run::ProgressOptions po;
  if (always) po.show_after_s = 0.0;
  meter_ = std::make_unique<run::ProgressMeter>(std::move(weights), printer_.get(), po);
}

}  // namespace rotsync::cli
