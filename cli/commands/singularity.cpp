// rotsync singularity: placeholder until the test piece lands.
#include "commands/commands.hpp"
namespace rotsync::cli {
void add_singularity_command(CLI::App&, Action&) {}
}  // namespace rotsync::cli
