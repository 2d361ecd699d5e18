#pragma once
/// \file parallel.hpp
/// Independent runs on several threads with results in a fixed order: a job writes only into
/// its own slot, so what a command prints and writes is the same for any number of threads.

#include <cstddef>
#include <functional>

namespace rotsync::run {

/// The machine's hardware threads (at least 1): the default of `--jobs`.
[[nodiscard]] unsigned default_jobs() noexcept;

/// Call `job(i)` once for every i in [0, n) on min(threads, n) threads (threads 0: the
/// machine's), the calling thread among them; returns when all are done. Jobs are taken in
/// index order. An exception thrown by a job is rethrown here (the lowest index's) after the
/// other threads finished; jobs not yet started are then skipped.
void parallel_for(std::size_t n, unsigned threads, const std::function<void(std::size_t)>& job);

}  // namespace rotsync::run
