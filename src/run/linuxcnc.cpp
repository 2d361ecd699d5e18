#include "rotsync/run/linuxcnc.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "rotsync/io/read_file.hpp"

namespace rotsync::run {

Result<nc::LinuxcncProgram> read_linuxcnc_program_at_home(
    std::string_view text, const std::string& file, const nc::LinuxcncConfig& cfg,
    const std::optional<kinematics::Machine>& machine) {
  // M428/M429 before the first move decide the kinematics, and with them the world position
  // of home: read once to learn them, then again from home.
  auto first = nc::read_linuxcnc_program(text, file, cfg, {});
  if (!first) return first;
  auto home = sim::linuxcnc_home_world(cfg, machine, first->tcp);
  if (!home) return Unexpected{home.error()};
  return nc::read_linuxcnc_program(text, file, cfg, *home);
}

Result<nc::LinuxcncProgram> read_linuxcnc_program_file_at_home(
    const std::filesystem::path& file, const nc::LinuxcncConfig& cfg,
    const std::optional<kinematics::Machine>& machine) {
  auto text = nc::read_linuxcnc_file(file, "the program");
  if (!text) return Unexpected{text.error()};
  return read_linuxcnc_program_at_home(*text, file.string(), cfg, machine);
}

std::string linuxcnc_kinematics_description(const nc::LinuxcncProgram& program,
                                            const nc::LinuxcncConfig& cfg,
                                            const std::optional<kinematics::Machine>& machine) {
  (void)cfg;
  if (!program.tcp) return "identity (joints = world)";
  return machine ? "machine " + machine->name : std::string("xyzbc-trt-kins of the INI");
}

Result<LinuxcncProgramRun> simulate_linuxcnc_program(
    const nc::LinuxcncProgram& program, const nc::LinuxcncConfig& cfg,
    const std::optional<kinematics::Machine>& machine,
    const std::function<void(const sim::LinuxcncSample&)>& sink, std::size_t settle_cycles,
    double max_cycles) {
  if (settle_cycles > k_max_linuxcnc_settle_cycles) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("settle_cycles must be in [0, {}] (got {})",
                            k_max_linuxcnc_settle_cycles, settle_cycles));
  }
  if (machine) ROTSYNC_TRY(kinematics::validate(*machine));
  LinuxcncProgramRun out;
  auto r = sim::simulate_linuxcnc(program, cfg, machine, sink, settle_cycles, max_cycles);
  if (!r) return Unexpected{r.error()};
  out.run = std::move(*r);
  out.peak_path_speed = out.run.peak_vel;
  out.kinematics = linuxcnc_kinematics_description(program, cfg, machine);
  return out;
}

}  // namespace rotsync::run
