#include "rotsync/run/progress.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace rotsync::run {

std::optional<double> estimate_remaining_s(double elapsed_s, double fraction) {
  if (!(fraction > 0.0) || !std::isfinite(elapsed_s) || elapsed_s < 0.0) return std::nullopt;
  if (fraction >= 1.0) return 0.0;
  return elapsed_s * (1.0 - fraction) / fraction;
}

ProgressMeter::ProgressMeter(std::vector<double> weights, ProgressObserver* observer,
                             ProgressOptions options)
    : weights_(std::move(weights)),
      observer_(observer),
      options_(std::move(options)),
      fraction_(weights_.size(), 0.0),
      done_(weights_.size(), false) {
  for (double& w : weights_) w = std::isfinite(w) && w > 0.0 ? w : 0.0;
  for (double w : weights_) weight_sum_ += w;
  if (!(weight_sum_ > 0.0)) {
    std::fill(weights_.begin(), weights_.end(), 1.0);
    weight_sum_ = static_cast<double>(weights_.size());
  }
  start_s_ = now();
}

double ProgressMeter::now() const {
  if (options_.clock) return options_.clock();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void ProgressMeter::set_fraction(std::size_t run, double f) {
  if (run >= fraction_.size() || !(f >= 0.0)) return;
  fraction_[run] = std::max(fraction_[run], std::min(f, 1.0));  // each run only goes up
}

void ProgressMeter::update(std::size_t run, std::size_t done, std::size_t total) {
  const std::lock_guard<std::mutex> lock(m_);
  if (finished_) return;
  set_fraction(run, total == 0 ? 1.0 : static_cast<double>(done) / static_cast<double>(total));
  emit(false);
}

void ProgressMeter::run_done(std::size_t run) {
  const std::lock_guard<std::mutex> lock(m_);
  if (finished_ || run >= done_.size()) return;
  set_fraction(run, 1.0);
  if (!done_[run]) done_[run] = true, ++runs_done_;
  emit(false);
}

CycleProgress ProgressMeter::for_run(std::size_t run) {
  return [this, run](std::size_t done, std::size_t total) { update(run, done, total); };
}

ProgressState ProgressMeter::state_locked() const {
  ProgressState s;
  double sum = 0.0;  // afresh in run order: a sum of terms that only grow never decreases
  for (std::size_t k = 0; k < weights_.size(); ++k) sum += weights_[k] * fraction_[k];
  s.fraction = weights_.empty() ? 1.0 : std::min(1.0, sum / weight_sum_);
  s.runs_done = runs_done_;
  s.runs = weights_.size();
  s.elapsed_s = std::max(0.0, now() - start_s_);
  s.eta_s = estimate_remaining_s(s.elapsed_s, s.fraction);
  return s;
}

ProgressState ProgressMeter::state() const {
  const std::lock_guard<std::mutex> lock(m_);
  return state_locked();
}

bool ProgressMeter::shown() const {
  const std::lock_guard<std::mutex> lock(m_);
  return active_;
}

void ProgressMeter::emit(bool force) {
  if (!observer_) return;
  const ProgressState s = state_locked();
  if (!active_) {
    const double show_after = std::max(0.0, options_.show_after_s);
    const double warmup = std::min(options_.warmup_s, show_after / 4.0);
    bool long_run = show_after <= 0.0 || s.elapsed_s > show_after;
    if (!long_run && s.elapsed_s >= warmup && s.fraction > 0.0) {
      long_run = s.elapsed_s / s.fraction > show_after;  // the predicted duration
    }
    if (!long_run) return;
    active_ = true;
  } else if (!force && s.elapsed_s - last_emit_s_ < options_.interval_s) {
    return;
  }
  last_emit_s_ = s.elapsed_s;
  observer_->update(s);
}

void ProgressMeter::finish() {
  const std::lock_guard<std::mutex> lock(m_);
  if (finished_) return;
  finished_ = true;
  if (!observer_ || !active_) return;
  observer_->finish(state_locked());
}

}  // namespace rotsync::run
