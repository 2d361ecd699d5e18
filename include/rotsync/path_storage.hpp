#pragma once
/// \file path_storage.hpp
/// Storage for long paths: room for their points reserved at once, and huge pages asked for
/// where a large array is about to be written for the first time (fewer page faults: a
/// fresh process's first touch of memory is much of the time it takes to build a path of
/// 10^6 points).

#include <cstddef>
#include <vector>

#include "rotsync/path.hpp"

namespace rotsync {

/// Room for `n` points in `points`, huge pages asked for when it is large.
void reserve_points(std::vector<PathPoint>& points, std::size_t n);

/// Ask the system for transparent huge pages for the `bytes` at `data` (storage about to be
/// written first). Only a hint: nothing for less than 4 MB, or where the system has none.
void advise_huge_pages(const void* data, std::size_t bytes);

}  // namespace rotsync
