// rotsync machines: list the built-in machines, show one, or write them as TOML files.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands/commands.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine_file.hpp"
#include "rotsync/report/atomic_file.hpp"

namespace rotsync::cli {
namespace {

struct MachinesOptions {
  std::string show;       // NAME|FILE: print its TOML description
  std::string write_dir;  // write every built-in as DIR/NAME.toml
};

int run(const MachinesOptions& o) {
  if (!o.show.empty()) {
    MachineOptions mo;
    mo.machine = o.show;
    auto m = mo.resolve();
    if (!m) return report_error(m.error());
    std::fputs(kinematics::machine_to_toml(*m).c_str(), stdout);
    return k_exit_ok;
  }
  const auto all = kinematics::builtin_machines();
  if (!o.write_dir.empty()) {
    const std::filesystem::path dir(o.write_dir);
    if (auto w = report::ensure_writable_dir(dir, "--write-toml"); !w)
      return report_error(w.error());
    report::OutputSet set;  // all the files or none
    for (const auto& m : all) {
      if (auto w =
              report::write_file_atomic(dir / (m.name + ".toml"), kinematics::machine_to_toml(m));
          !w) {
        return report_error(w.error());
      }
    }
    if (auto c = set.commit(); !c) return report_error(c.error());
    std::printf("wrote %zu machine files to %s\n", all.size(), dir.c_str());
    return k_exit_ok;
  }
  std::printf("%-24s %-12s %-5s %s\n", "name", "type", "axes", "description");
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto& m = all[i];
    const auto n = m.axis_names();
    std::printf("%-24s %-12s %-5s %s%s\n", m.name.c_str(), to_string(kinematics::kinematic_type(m)),
                (n[0] + n[1] + n[2] + n[3] + n[4]).c_str(), m.description.c_str(),
                i == 0 ? " (default)" : "");
  }
  return k_exit_ok;
}

void declare(CLI::App& sub, MachinesOptions& o) {
  sub.description("List the built-in machines (name, type, axes, description)");
  sub.add_option("--show", o.show,
                 "Print the TOML description of a built-in NAME or a machine FILE.toml")
      ->type_name("NAME|FILE");
  sub.add_option("--write-toml", o.write_dir, "Write every built-in machine as DIR/NAME.toml")
      ->type_name("DIR");
}

}  // namespace

void add_machines_command(CLI::App& app, Action& action) {
  add_command(app, action, "machines", run, declare);
}

}  // namespace rotsync::cli
