#pragma once
// Options of the commands that read an NC program (simulate, compensate, tradeoff):
//   PROGRAM                 the program file
//   --dialect NAME          auto, fanuc, siemens, heidenhain or linuxcnc
//   --rapid-rate MM/MIN     G0 speed
//   --chord-tol MM          linearisation of arcs and machine-axis moves
#include <CLI/CLI.hpp>
#include <string>

#include "options.hpp"
#include "rotsync/nc/reader.hpp"

namespace rotsync::cli {

/// --dialect NAME of a program read: auto or a dialect; an unknown name is an error naming
/// --dialect and the names allowed.
[[nodiscard]] Result<nc::Dialect> parse_read_dialect(const std::string& text);

struct ProgramReadOptions {
  std::string program;
  std::string dialect = "auto";
  double rapid_rate = 24000;  ///< mm/min
  double chord_tol = 0.001;   ///< mm
  bool lenient = false;       ///< --lenient (each command words its help)
  /// PROGRAM and --dialect.
  void add_program_to(CLI::App& app);
  /// --rapid-rate and --chord-tol.
  void add_geometry_to(CLI::App& app);
  /// The reader's options: `dialect` (parse_read_dialect of `dialect`), the machine and IK.
  [[nodiscard]] nc::ReadOptions read_options(nc::Dialect d, const kinematics::Machine& m,
                                             const kinematics::IkOptions& ik) const;
};

}  // namespace rotsync::cli
