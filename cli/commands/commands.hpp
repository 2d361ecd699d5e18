#pragma once
// Each command adds its subcommand to the app and sets `action` when chosen.
#include "options.hpp"

namespace rotsync::cli {

void add_reversal_command(CLI::App& app, Action& action);
void add_generate_command(CLI::App& app, Action& action); void add_simulate_command(CLI::App& app, Action& action);  // issue 3
void add_machines_command(CLI::App& app, Action& action);
void add_singularity_command(CLI::App& app, Action& action);

}  // namespace rotsync::cli
