#pragma once
/// \file jobs.hpp
/// How a command's jobs run and what they write (the settings every simulating command
/// shares), and the one job runner of the commands that run several jobs: on several
/// threads, each into its own slot, with one progress meter over all of them.

#include <cstddef>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/run/parallel.hpp"
#include "rotsync/run/progress.hpp"

namespace rotsync::run {

struct RunSettings {
  report::SeriesOptions series;          ///< time series the command writes (docs/series.md)
  unsigned threads = 0;                  ///< jobs in parallel; 0 = every core
  ProgressObserver* observer = nullptr;  ///< the progress display; null: none
  ProgressOptions progress;              ///< when and how often it is told
};

/// One job: its index and the observer of its simulations' cycles (SimConfig::progress).
using Job = std::function<void(std::size_t job, const CycleProgress& cycles)>;

/// job(0) … job(n-1) on `settings.threads` threads (`parallel_for`), job k weighing
/// weights[k] in the progress (empty: 1 each); each job must write only its own slot. The
/// progress display is ended when every job has (also when one throws).
void run_jobs(std::size_t n, const RunSettings& settings, const std::vector<double>& weights,
              const Job& job);

/// out[k] = *job(k, cycles) for k = 0 … out.size()-1 on `threads` threads (`parallel_for`),
/// `progress` (may be null) told each job's cycles and its end; a job returns Result<T>. The
/// first error in job order, if a job failed.
template <class T, class JobFn>
Result<void> run_into(std::vector<T>& out, unsigned threads, ProgressMeter* progress,
                      const JobFn& job) {
  std::vector<std::optional<Error>> errors(out.size());
  parallel_for(out.size(), threads, [&](std::size_t k) {
    auto got = job(k, progress ? progress->for_run(k) : CycleProgress{});
    if (got) {
      out[k] = std::move(*got);
    } else {
      errors[k] = std::move(got.error());
    }
    if (progress) progress->run_done(k);
  });
  for (auto& e : errors) {
    if (e) return Unexpected{std::move(*e)};
  }
  return {};
}

}  // namespace rotsync::run
