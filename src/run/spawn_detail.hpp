#pragma once
// Child processes started with posix_spawn (an exec, never a fork of a process that has
// threads), their standard input and output on pipes: run::run_on_dask.
#include <sys/types.h>

#include <string>
#include <vector>

#include "rotsync/error.hpp"

namespace rotsync::run::detail {

struct Child {
  pid_t pid = -1;
  int input = -1;   ///< write end of its standard input
  int output = -1;  ///< read end of its standard output (-1: it writes to ours)
};

/// Start argv[0] (searched in PATH if it has no '/') with argv; its standard input a pipe,
/// and its standard output one if `capture_output`. The error: strerror of the spawn.
[[nodiscard]] Result<Child> spawn_with_pipes(const std::vector<std::string>& argv,
                                             bool capture_output);
/// Write all of `text`; EPIPE (the child ended) is an error, not a SIGPIPE.
[[nodiscard]] Result<void> write_all(int fd, const std::string& text);
/// Everything up to end of file.
[[nodiscard]] std::string read_all(int fd);
/// Wait for the child: its exit status, 128 + the signal that ended it, or -1.
[[nodiscard]] int wait_for(pid_t pid);

}  // namespace rotsync::run::detail
