#include "rotsync/kinematics/catalog.hpp"

namespace rotsync::kinematics {

std::vector<Machine> builtin_machines() { return {paper_machine()}; }

Result<Machine> builtin_machine(const std::string& name) {
  std::string known;
  for (Machine& m : builtin_machines()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  return fail(ErrorCode::InvalidArgument,
              "--machine: unknown machine '" + name + "' (built-in: " + known + ")");
}

}  // namespace rotsync::kinematics
