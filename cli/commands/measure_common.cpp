#include "commands/measure_common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>

#include "rotsync/kinematics/catalog.hpp"

namespace rotsync::cli {

Result<kinematics::Machine> resolve_machine(const MachineOptions& o) { return o.resolve(); }

void ReversalTestOptions::add_to(CLI::App& app, const std::string& feed_help) {
  as_list(app.add_option("--feed", feed, feed_help + ", each in [0.001, 1e6]"))
      ->type_name("MM/MIN")
      ->check(finite_number())
      ->default_str(join_numbers(feed));
  add_number(app, "--x0", x0, "Offset X0 of the line from the rotary axis, mm, in [-1e4, 1e4]",
             "MM");
  add_number(app, "--y-start", y_start,
             "Start of the line along the feed direction, mm, in [-1e5, 1e5] (default: "
             "-length/2)",
             "MM");
  add_number(app, "--length", length, "Length of the line, mm, in [0.001, 1e5]", "MM");
  add_number(app, "--peak", peak, "Rotary angle at the reversal, deg, 1e-6 <= |peak| <= 180",
             "DEG");
  add_text(app, "--axis", axis, "Reversing rotary axis: C, A or B", "AXIS");
  add_whole(app, "--blocks", blocks,
            "Straight blocks per half of the path, >= 1 (the path at most 1e6 points)", "N");
  app.add_flag(
      "--allow-travel", allow_travel,
      "Clamp a --peak beyond the reversing axis's travel to the travel's end (with a warning) "
      "instead of refusing it");
}

Result<testpiece::ReversalConfig> ReversalTestOptions::config(
    double feed_mm_min, const kinematics::Machine& m, std::vector<std::string>* warnings) const {
  testpiece::ReversalConfig t;
  if (axis.size() != 1) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--axis must be C, A or B (got '{}')", axis));
  }
  t.axis = axis[0];
  t.feed_mm_min = feed_mm_min;
  t.offset_mm = x0;
  t.length_mm = length;
  t.peak_deg = peak;
  t.blocks_per_half = blocks;
  if (y_start) t.y_start_mm = *y_start;  // else centred, -length/2 (ReversalConfig's default)
  if (allow_travel) {
    if (auto w = testpiece::clamp_peak_to_travel(t, m); w && warnings) {
      warnings->push_back(in_cli_terms(std::move(*w), "peak_deg") + " (--allow-travel)");
    }
  }
  if (auto v = testpiece::validate(t, m); !v) return Unexpected{in_cli_terms(v.error())};
  return t;
}

Result<Vec3> parse_vec3(const std::string& option, const std::string& text) {
  auto v = parse_number_list(option, text, "three numbers x,y,z");
  if (!v) return Unexpected{v.error()};
  if (v->size() != 3) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("{} needs three numbers x,y,z (got '{}')", option, text));
  }
  return Vec3((*v)[0], (*v)[1], (*v)[2]);
}

bool stderr_is_terminal() { return isatty(STDERR_FILENO) != 0; }

}  // namespace rotsync::cli
