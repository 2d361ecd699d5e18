#include "rotsync/kinematics/catalog.hpp"

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "rotsync/kinematics/machine_file.hpp"

namespace rotsync::kinematics {
namespace detail {
/// The shipped description machines/<name> (generated/builtin_machines.cpp, compiled from
/// the files by cmake/embed_files.cmake); empty for a file it does not hold.
std::string_view builtin_machine_toml(std::string_view name);
}  // namespace detail

namespace {

/// The built-in machines, in the order `rotsync machines` lists them; the first is the
/// default. Each is the shipped description machines/<name>.toml, the file a user copies to
/// describe their own machine (docs/machines.md).
constexpr std::string_view k_names[] = {
    "paper-bc", "linuxcnc-xyzbc-trt", "linuxcnc-xyzbc-trt-offsets",
    "ac-table", "bc-head-head",       "bc-head-table"};

Machine shipped(std::string_view name) {
  const std::string file = std::string(name) + ".toml";
  auto m = parse_machine_toml(detail::builtin_machine_toml(file), "machines/" + file);
  // The shipped files are read by the tests (MachineFile.*): a failure is a build defect.
  if (!m) throw std::logic_error("built-in machine: " + m.error().to_string());
  return *std::move(m);
}

}  // namespace

std::vector<Machine> builtin_machines() {
  std::vector<Machine> all;
  for (std::string_view name : k_names) all.push_back(shipped(name));
  return all;
}

Result<Machine> builtin_machine(const std::string& name) {
  std::string known;
  for (std::string_view n : k_names) {
    if (n == name) return shipped(n);
    known += (known.empty() ? "" : ", ") + std::string(n);
  }
  return fail(ErrorCode::InvalidArgument, "unknown machine '" + name + "'; built-in: " + known);
}

}  // namespace rotsync::kinematics
