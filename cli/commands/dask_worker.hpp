#pragma once
// What the workers of `--scheduler` run for job K: this command line without --scheduler,
// quietly, with --job K (sweep and tradeoff print that job's result as JSON).
#include <functional>
#include <string>
#include <vector>

#include "rotsync/run/dask.hpp"

namespace rotsync::cli {

inline std::function<std::vector<std::string>(std::size_t)> dask_worker_command() {
  const auto self = run::this_command_line({"--scheduler"});
  return [self](std::size_t k) {
    auto c = self;
    c.insert(c.end(), {"--quiet", "--job", std::to_string(k)});
    return c;
  };
}

}  // namespace rotsync::cli
