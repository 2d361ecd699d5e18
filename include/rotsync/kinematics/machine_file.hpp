#pragma once
/// \file machine_file.hpp
/// Machine description files (TOML, docs/machines.md documents every key). Parsing works on
/// text (no file I/O here); the CLI reads the file.
///
/// **Example**
/// \code
/// auto m = rotsync::kinematics::parse_machine_toml(text, "my-machine.toml");
/// if (!m) std::puts(m.error().to_string().c_str());  // my-machine.toml:7:13: error: ...
/// \endcode

#include <string>
#include <string_view>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"

namespace rotsync::kinematics {

/// Parse and validate a machine description.
/// \param text   TOML text
/// \param source file name used in error locations
/// \return the machine, or ErrorCode::Parse (TOML syntax, unknown key, wrong type, missing
/// key) / InvalidArgument (a value out of range) with `where` = source:line:column of the
/// offending key and the key named in the message.
[[nodiscard]] Result<Machine> parse_machine_toml(std::string_view text, const std::string& source);

/// A machine as a commented TOML description that `parse_machine_toml` reads back to the
/// same machine (lengths exact, angles in degrees to 15 significant digits).
[[nodiscard]] std::string machine_to_toml(const Machine& m);

}  // namespace rotsync::kinematics
