#pragma once
/// \file dask.hpp
/// Commands run by the workers of a Dask cluster (`rotsync sweep --scheduler ADDRESS`): a
/// Python driver (environment ROTSYNC_PYTHON, else python3 on PATH; with Debian's
/// python3-distributed) connects a
/// `distributed.Client` to the scheduler, submits one job per command (each runs the command
/// on a worker, so the workers need python3-distributed and the same rotsync binary at the
/// same path, not rotsync's Python module) and sends back each command's standard output,
/// in the commands' order.

#include <filesystem>
#include <string>
#include <vector>

#include "rotsync/error.hpp"

namespace rotsync::run {

/// Run every command on the cluster whose scheduler is at `address` (e.g.
/// "tcp://127.0.0.1:8786"); their standard outputs, in order. Errors: python3 or its
/// `distributed` missing, the scheduler unreachable (naming the address), a command that
/// failed on its worker (its exit status and standard error). The commands run in `cwd`
/// where a worker has that directory (relative paths in them mean the same), else in the
/// worker's own.
[[nodiscard]] Result<std::vector<std::string>> run_on_dask(
    const std::string& address, const std::vector<std::vector<std::string>>& commands,
    const std::filesystem::path& cwd);

/// This process's command line (/proc/self/cmdline), its binary made absolute, without the
/// options named in `drop` (each with its value, as "NAME VALUE" or "NAME=VALUE"): what a
/// front end gives its workers to run (with options of their own added).
[[nodiscard]] std::vector<std::string> this_command_line(const std::vector<std::string>& drop);

}  // namespace rotsync::run
