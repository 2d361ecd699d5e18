// Fuzzer of the LinuxCNC INI reader (nc/linuxcnc_ini.hpp). Any bytes: no crash, no hang; an
// error has a message, and a Parse error names the file with a line >= 1. A configuration
// that loads has a positive servo period and positive, finite limits of every axis present;
// its machine (linuxcnc_machine) validates; the world position of home under its kinematics
// is finite; a short program of one rapid and one feed move reads from home, and the first
// cycles of LinuxCNC's planner on it (a bounded number: a tiny limit would make a real run
// last for ages) stay finite, and a run that ends within them ends at the programmed end.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "rotsync/interp/linuxcnc_planner.hpp"
#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/run/linuxcnc.hpp"
#include "rotsync/sim/linuxcnc.hpp"

namespace {

using namespace rotsync;

[[noreturn]] void die(const char* what, const std::string& detail) {
  std::fprintf(stderr, "PROPERTY VIOLATED: %s\n%s\n", what, detail.c_str());
  std::abort();
}

constexpr const char* k_program =
    "G21 G90 G94 G17 G40 G49 G61\n"
    "G0 X-5 Y2 Z1 B0 C-10\n"
    "G64 P0.01\n"
    "G1 X5 Y2 Z1 B5 C10 F600\n"
    "M2\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // The tool table is looked up next to the INI: a folder that does not exist, so that a
  // TOOL_TABLE key gives an Io error and the fuzzer reads no file.
  auto cfg = nc::parse_linuxcnc_ini(text, "fuzz.ini", "/nonexistent-rotsync-fuzz-dir");
  if (!cfg) {
    const Error& e = cfg.error();
    if (e.message.empty()) die("error without a message", e.to_string());
    if (e.code == ErrorCode::Parse && (e.where.file != "fuzz.ini" || e.where.line < 1)) {
      die("parse error without a location", e.to_string());
    }
    return 0;
  }
  const std::string dump(text);
  if (!(cfg->servo_period_s > 0.0) || !std::isfinite(cfg->servo_period_s)) {
    die("servo period not positive and finite", dump);
  }
  if (!(cfg->max_linear_velocity > 0.0) || !std::isfinite(cfg->max_linear_velocity)) {
    die("MAX_LINEAR_VELOCITY not positive and finite", dump);
  }
  for (const auto& a : cfg->axis) {
    if (a.present && (!(a.max_velocity > 0.0) || !(a.max_acceleration > 0.0) ||
                      !std::isfinite(a.max_velocity) || !std::isfinite(a.max_acceleration))) {
      die("axis limit not positive and finite", dump);
    }
  }
  for (std::size_t j = 0; j < 5; ++j) {
    if (!std::isfinite(cfg->joint_home[j])) die("joint home not finite", dump);
    if (std::isnan(cfg->joint_min[j]) || std::isnan(cfg->joint_max[j])) die("joint limit NaN", dump);
  }
  for (double v : {cfg->rot_point[0], cfg->rot_point[1], cfg->rot_point[2], cfg->x_offset,
                   cfg->z_offset}) {
    if (!std::isfinite(v)) die("kinematics parameter not finite", dump);
  }
  if (cfg->kins == nc::LinuxcncKins::XyzbcTrt) {
    // Joint limits may be inverted or infinite in an INI (LinuxCNC would refuse to home);
    // the machine must then be refused by validate, never crash it.
    (void)kinematics::validate(nc::linuxcnc_machine(*cfg));
  }

  auto home = sim::linuxcnc_home_world(*cfg, std::nullopt, true);
  if (!home) return 0;  // e.g. COORDINATES without B or C: refused with a message
  for (double v : *home) {
    if (!std::isfinite(v)) die("home world position not finite", dump);
  }
  auto prog = run::read_linuxcnc_program_at_home(k_program, "fuzz.ngc", *cfg);
  if (!prog) {
    if (prog.error().message.empty()) die("program error without a message", dump);
    return 0;
  }
  auto planner = interp::LinuxcncPlanner::create(*prog, *cfg);
  if (!planner) {
    if (planner.error().message.empty()) die("planner error without a message", dump);
    return 0;
  }
  interp::LinuxcncCycle c;
  for (int k = 0; k < 2000; ++k) {
    const bool moving = planner->step(c);
    for (double v : c.world) {
      if (!std::isfinite(v)) die("planner position not finite", dump);
    }
    if (!std::isfinite(c.vel) || c.vel < -1e-9) die("planner speed not finite or negative", dump);
    if (!moving) {  // done: at the programmed end
      const auto& end = prog->moves.back().end;
      for (std::size_t i = 0; i < 6; ++i) {
        if (std::abs(c.world[i] - end[i]) > 1e-6 * std::max(1.0, std::abs(end[i]))) {
          die("the planner ends away from the programmed end", dump);
        }
      }
      break;
    }
  }
  return 0;
}
