// The options of `rotsync analyze`: their declarations, what parameters.json records of
// them, and the library's errors in their terms (the request they describe:
// analyze_request.cpp).
#include "commands/analyze_options.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace rotsync::cli {

void AnalyzeOptions::add_to(CLI::App& sub) {
  sub.add_option("LOG", log, "Log file (CSV or whitespace-separated)")
      ->type_name("FILE")
      ->required();
  sub.add_option("--test", test,
                 "Nominal path: the test 'reversal' (its options as in 'rotsync reversal'; the "
                 "default without --polyline or --program)")
      ->type_name("NAME");
  sub.add_option("--polyline", polyline, "Nominal path: WCS points 'x,y,z;x,y,z;...', mm")
      ->type_name("POINTS");
  sub.add_option("--error-dir", error_dir, "WCS direction of the signed contour error, x,y,z")
      ->type_name("X,Y,Z");
  sub.add_option("--program", program,
                 "Nominal path from an NC program (any dialect `rotsync simulate` reads)")
      ->type_name("FILE");
  add_text(sub, "--preset", preset,
           "Column preset: auto (the layout recognised from the header, docs/traces.md), "
           "linuxcnc (t,X,Y,Z,B,C,line) or csv (rotsync series)",
           "NAME");
  sub.add_option("--columns", columns,
                 "Column mapping over the preset: KEY=[-]COLUMN[:UNIT][:scale=K][:offset=V],...")
      ->type_name("LIST");
  add_number(sub, "--period", period,
             "Fixed sampling period, s, in (0, 10] (instead of a time column)", "S");
  add_text(sub, "--delimiter", delimiter, "auto, comma, semicolon or whitespace", "NAME");
  add_text(sub, "--t0", t0, "Log time of the test's t = 0, s, or auto (motion start)", "S|auto");
  sub.add_option("--lines", lines, "Keep only rows whose program line is in A-B (line column)")
      ->type_name("A-B");
  sub.add_option(
         "--skip-rows", skip_rows,
         "Lines to skip before the header, or auto (a preamble before the header is detected)")
      ->type_name("N|auto")
      ->default_str("auto");
  sub.add_option(
         "--constant", constant,
         "Axes that were not logged, at a fixed value: AXIS=VALUE,... (mm, deg), e.g. Z=0,B=0")
      ->type_name("LIST");
  sub.add_option("--t-range", t_range,
                 "Keep only rows with log time in T0:T1, s (either end may be empty)")
      ->type_name("T0:T1");
  sub.add_flag(
      "--all-rows", all_rows,
      "With --program: keep every row (default: only the rows of feed moves, from motion start)");
  add_number(sub, "--tool-length", tool_length,
             "Tool length for the forward kinematics of the logged axes, mm, within ±1e5 "
             "(default: the machine's)",
             "MM");
  sub.add_option("--simulate", simulate, "Also simulate the test: mcs, wcs or both")
      ->type_name("SCHEME");
  add_output_dir(sub, out);
  sub.add_flag("--plots", plots, "Also draw the figures (PNG, SVG) into the output directory");
  sub.add_option("--report", report_file, "Also write the HTML report to this file")
      ->type_name("FILE");
  rev.add_to(sub, "Feed of the logged run, mm/min");
  smoothing.add_to(sub);
  machine.add_to(sub);
  machine_opt = sub.get_option("--machine");
  sub.add_option("--control", control,
                 "Also predict the run with a control model: linuxcnc (needs --ini, --program)")
      ->type_name("NAME");
  sub.add_option("--ini", ini, "LinuxCNC INI file of --control linuxcnc")->type_name("FILE");
  run.add_to(sub, true, false);
}

/// --skip-rows: auto (none) or a whole number (its range is the mapping's).
Result<std::optional<int>> AnalyzeOptions::skip_rows_value() const {
  const std::string& text = skip_rows;
  if (text.empty() || text == "auto") return std::optional<int>{};
  auto n = parse_number("--skip-rows", text, "auto or a whole number of lines");
  if (!n) return Unexpected{n.error()};
  if (*n != std::floor(*n) || !(std::abs(*n) <= std::numeric_limits<int>::max())) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--skip-rows must be auto or a whole number of lines (got {})", text));
  }
  return std::optional<int>{static_cast<int>(*n)};
}

Result<analysis::Delimiter> AnalyzeOptions::delimiter_value() const {
  const std::string& text = delimiter;
  if (text == "auto") return analysis::Delimiter::Auto;
  if (text == "comma") return analysis::Delimiter::Comma;
  if (text == "semicolon") return analysis::Delimiter::Semicolon;
  if (text == "whitespace") return analysis::Delimiter::Whitespace;
  return fail(
      ErrorCode::InvalidArgument,
      fmt::format("--delimiter must be auto, comma, semicolon or whitespace (got '{}')", text));
}

report::AnalyzeParameters AnalyzeOptions::parameters() const {
  return {log,           preset,          columns, period,     t0,          lines,
          skip_rows,     constant,        t_range, all_rows,   tool_length, test,
          polyline,      rev.feed,        rev.x0,  rev.length, rev.peak,    rev.axis,
          smoothing.fir, smoothing.cycle, simulate};
}

Error AnalyzeOptions::in_option_terms(Error e) const {
  const std::pair<std::string_view, std::string> prefix[] = {{"preset", "--preset"},
                                                             {"columns", "--columns"},
                                                             {"constant", "--constant"},
                                                             {"linuxcnc_ini", "--ini"},
                                                             {"t_range", "--t-range " + t_range},
                                                             {"lines", "--lines " + lines}};
  for (const auto& [field, option] : prefix) {
    if (e.field == field) {
      e.field.clear();
      return with_option(option, std::move(e));
    }
  }
  return e;
}

}  // namespace rotsync::cli
