#pragma once
/// \file linuxcnc_log.hpp
/// The per-cycle CSV of rotsync's LinuxCNC control model, in the columns of the sampled
/// LinuxCNC logs (tests/data/linuxcnc/README.md, tests/linuxcnc/): t, X Y Z B C (joint
/// commands after the cubic stage), Xc Yc Zc Bc Cc (inverse kinematics of the planned point),
/// wx wy wz wb wc (planned world position), vel, line; mm, degrees, seconds. `rotsync
/// analyze FILE --preset linuxcnc` reads it like a LinuxCNC log.

#include <string>

#include "rotsync/sim/linuxcnc.hpp"

namespace rotsync::report {

/// The header line (with newline).
[[nodiscard]] std::string linuxcnc_log_header();

/// Append one row (9 decimals, with newline). World B and C are `world[4]`, `world[5]`.
void append_linuxcnc_log_row(std::string& out, const sim::LinuxcncSample& s);

}  // namespace rotsync::report
