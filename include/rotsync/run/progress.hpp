#pragma once
/// \file progress.hpp
/// Progress of a command's runs (several simulations, possibly on several threads): the
/// fraction of the whole work done, which never decreases, and the time left at the rate so
/// far. The meter does no I/O: an observer (the CLI's terminal line) is told what to show,
/// only for runs predicted to take long, and at most once per interval.

#include <cstddef>
#include <functional>
#include <mutex>
#include <optional>
#include <vector>

#include "rotsync/sim/simulation.hpp"

namespace rotsync::run {

/// What an observer sees.
struct ProgressState {
  double fraction = 0.0;        ///< of the whole work, [0, 1]; never decreases
  std::size_t runs_done = 0;    ///< runs finished
  std::size_t runs = 0;         ///< runs in all
  double elapsed_s = 0.0;       ///< since the meter was made
  std::optional<double> eta_s;  ///< time left (estimate_remaining_s); empty before any work
};

/// Time left at the rate so far: elapsed·(1 − f)/f, s; empty for f <= 0 (nothing to go by).
[[nodiscard]] std::optional<double> estimate_remaining_s(double elapsed_s, double fraction);

/// Told what to show. `update` is throttled by the meter; `finish` comes once, after the
/// last update, and only if `update` was called at all. Calls are serialised.
class ProgressObserver {
 public:
  ProgressObserver() = default;
  ProgressObserver(const ProgressObserver&) = delete;
  ProgressObserver& operator=(const ProgressObserver&) = delete;
  virtual ~ProgressObserver() = default;
  virtual void update(const ProgressState& s) = 0;
  virtual void finish(const ProgressState& s) = 0;
};

struct ProgressOptions {
  /// Monotonic seconds; empty: std::chrono::steady_clock. Tests give a synthetic clock.
  std::function<double()> clock;
  /// Show progress only when the whole work is predicted (elapsed / fraction) to take longer
  /// than this, s; 0: always.
  double show_after_s = 2.0;
  /// The prediction is made once this much time has passed (at most show_after_s / 4), s.
  double warmup_s = 0.5;
  /// At most one update per interval, s.
  double interval_s = 0.25;
};

/// Aggregates the progress of `weights.size()` runs; run k's share of the work is
/// weights[k] / Σ weights (e.g. its predicted duration). Thread-safe: runs report from any
/// thread. Each run's fraction is the highest it reported (a run made of several
/// simulations, such as a feed search after the test, stays at its highest), so the total
/// never decreases whatever the schedule.
class ProgressMeter {
 public:
  /// `observer` may be null (nothing shown); it must outlive the meter. A weight that is
  /// not finite or below 0 counts as 0; if all are 0, every run counts alike.
  explicit ProgressMeter(std::vector<double> weights, ProgressObserver* observer = nullptr,
                         ProgressOptions options = {});
  ProgressMeter(const ProgressMeter&) = delete;
  ProgressMeter& operator=(const ProgressMeter&) = delete;

  /// Run `run` has done `done` of `total` cycles (total 0: all of it).
  void update(std::size_t run, std::size_t done, std::size_t total);
  /// Run `run` ended (its share counts in full).
  void run_done(std::size_t run);
  /// The observer of run `run`'s simulation (SimConfig::progress).
  [[nodiscard]] CycleProgress for_run(std::size_t run);
  /// Every run ended (or the command stops): the observer's `finish`, if it was shown.
  void finish();

  [[nodiscard]] ProgressState state() const;
  /// True once the observer was told anything.
  [[nodiscard]] bool shown() const;

 private:
  void set_fraction(std::size_t run, double f);  // under the lock
  void emit(bool force);                         // under the lock
  [[nodiscard]] ProgressState state_locked() const;
  [[nodiscard]] double now() const;

  std::vector<double> weights_;
  double weight_sum_ = 0.0;
  ProgressObserver* observer_;
  ProgressOptions options_;
  double start_s_ = 0.0;
  mutable std::mutex m_;
  std::vector<double> fraction_;  // per run, [0, 1]
  std::vector<bool> done_;
  std::size_t runs_done_ = 0;
  bool active_ = false, finished_ = false;
  double last_emit_s_ = 0.0;
};

}  // namespace rotsync::run
