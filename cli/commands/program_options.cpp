#include "commands/program_options.hpp"

#include <fmt/format.h>

namespace rotsync::cli {

Result<nc::Dialect> parse_read_dialect(const std::string& text) {
  auto d = nc::parse_dialect(text);
  if (!d) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--dialect must be auto, fanuc, siemens, heidenhain or linuxcnc "
                            "(got '{}')",
                            text));
  }
  return *d;
}

void ProgramReadOptions::add_program_to(CLI::App& app) {
  app.add_option("program", program, "NC program file")->type_name("FILE")->required();
  add_text(app, "--dialect", dialect, "auto, fanuc, siemens, heidenhain or linuxcnc", "NAME");
}

void ProgramReadOptions::add_geometry_to(CLI::App& app) {
  add_number(app, "--rapid-rate", rapid_rate, "Rapid (G0) speed, mm/min, in [1, 1e6]", "MM/MIN");
  add_number(app, "--chord-tol", chord_tol,
             "Chord tolerance for arcs and machine-axis moves, mm, in [1e-6, 1]", "MM");
}

nc::ReadOptions ProgramReadOptions::read_options(nc::Dialect d, const kinematics::Machine& m,
                                                 const kinematics::IkOptions& ik) const {
  return nc::ReadOptions{.dialect = d,
                         .machine = m,
                         .lenient = lenient,
                         .rapid_rate_mm_min = rapid_rate,
                         .chord_tol_mm = chord_tol,
                         .ik = ik};
}

}  // namespace rotsync::cli
