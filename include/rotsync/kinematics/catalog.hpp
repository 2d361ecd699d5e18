#pragma once
/// \file catalog.hpp
/// Built-in machines, usable by name (`--machine NAME`).

#include <string>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"

namespace rotsync::kinematics {

/// Every built-in machine; the first is the default (the paper's).
[[nodiscard]] std::vector<Machine> builtin_machines();

/// A built-in machine by name. \return InvalidArgument listing the known names.
[[nodiscard]] Result<Machine> builtin_machine(const std::string& name);

}  // namespace rotsync::kinematics
