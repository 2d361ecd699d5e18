// rotsync command-line tool: parses options, calls the library, writes files.
#include <csignal>
#include <cstdio>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "commands/commands.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/version.hpp"

namespace {

extern "C" void on_signal(int sig) {
  rotsync::report::remove_pending_temporaries();
  _exit(128 + sig);
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);

  CLI::App app{"rotsync: virtual test bench for the dynamic synchronisation error of rotary "
               "and linear axes on five-axis machine tools"};
  app.set_version_flag("--version", std::string(rotsync::k_version));
  app.require_subcommand(0, 1);
  rotsync::cli::Action action;
  rotsync::cli::add_reversal_command(app, action);
  rotsync::cli::add_identify_command(app, action);
  rotsync::cli::add_machines_command(app, action);
  rotsync::cli::add_singularity_command(app, action);
  rotsync::cli::add_analyze_command(app, action);
  rotsync::cli::add_sweep_command(app, action);
  rotsync::cli::add_report_command(app, action);
  rotsync::cli::add_surface_command(app, action);
  rotsync::cli::add_plot_command(app, action);
  rotsync::cli::add_generate_command(app, action);
  rotsync::cli::add_simulate_command(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "rotsync: error: %s\nRun 'rotsync --help' for usage.\n", e.what());
    return rotsync::cli::k_exit_usage;
  }
  if (!action) {
    std::fputs(app.help().c_str(), stdout);
    return rotsync::cli::k_exit_ok;
  }
  return action();
}
