#pragma once
// What the workers of `--scheduler` run for job K: this command line without --scheduler,
// quietly, with --job K (sweep and tradeoff print that job's result as JSON).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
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

/// --scheduler ADDRESS and the hidden --job K of a command whose work is split into `items`
/// ("jobs", "points"), each one an `item` ("job", "point").
inline void add_scheduler_options(CLI::App& sub, std::string& scheduler,
                                  std::optional<std::size_t>& job, const char* items,
                                  const char* item) {
  sub.add_option("--scheduler", scheduler,
                 fmt::format("Run the {} on the Dask cluster of this scheduler (e.g. "
                             "tcp://host:8786; python3-distributed, the same rotsync binary on "
                             "every worker: docs/scale.md)",
                             items))
      ->type_name("ADDRESS");
  sub.add_option(
         "--job", job,
         fmt::format("Run {} K only and print it as JSON (what --scheduler's workers run)", item))
      ->type_name("K")
      ->group("");
}

}  // namespace rotsync::cli
