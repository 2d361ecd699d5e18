#pragma once
// Each command adds its subcommand to the app and sets `action` when chosen.
#include "options.hpp"

namespace rotsync::cli {

void add_reversal_command(CLI::App& app, Action& action);
void add_identify_command(CLI::App& app, Action& action);
void add_machines_command(CLI::App& app, Action& action);
void add_singularity_command(CLI::App& app, Action& action);
void add_analyze_command(CLI::App& app, Action& action);
void add_sweep_command(CLI::App& app, Action& action);
void add_tradeoff_command(CLI::App& app, Action& action);
void add_report_command(CLI::App& app, Action& action);
int write_report(const std::string& dir, const std::string& file, const std::string& machine_json);
std::string machine_description_json(const kinematics::Machine& m);
void add_surface_command(CLI::App& app, Action& action);
void add_plot_command(CLI::App& app, Action& action);
int plot_dir(const std::string& dir);
void add_generate_command(CLI::App& app, Action& action);
void add_simulate_command(CLI::App& app, Action& action);
void add_compensate_command(CLI::App& app, Action& action);

}  // namespace rotsync::cli
