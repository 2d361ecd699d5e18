#pragma once
// Each command adds its subcommand to the app and sets `action` when chosen.
#include "options.hpp"

namespace rotsync::cli {

void add_reversal_command(CLI::App& app, Action& action);
void add_machines_command(CLI::App& app, Action& action);
void add_singularity_command(CLI::App& app, Action& action);

}  // namespace rotsync::cli
