// rotsync analyze: a logged run of a test (axis encoders or controller log) converted to the
// WCS and compared with the nominal path, optionally beside the simulation of the same test
// (run::analyze; the options in analyze_options.cpp).
#include "rotsync/run/analyze.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands/analyze_options.hpp"
#include "commands/commands.hpp"
#include "rotsync/report/analyze_report.hpp"

namespace rotsync::cli {
namespace {

int run(const AnalyzeOptions& o) {
  auto q = o.request();
  if (!q) return report_error(q.error());
  auto rep = o.run.call("analyze", *q, [](const auto& r) { return run::analyze(r); });
  if (!rep) return report_error(o.in_option_terms(rep.error()));
  for (const std::string& w : rep->log_warnings)
    std::fprintf(stderr, "rotsync: warning: %s\n", w.c_str());
  std::fputs(report::analyze_table(*rep).c_str(), stdout);
  const std::filesystem::path target(o.out);
  std::printf("wrote %s\n", (target / "summary.json").c_str());
  for (const auto& f : rep->figures) std::printf("wrote %s.png and .svg\n", (target / f).c_str());
  if (!o.report_file.empty()) {
    return write_report(target.string(), o.report_file, machine_description_json(rep->machine));
  }
  return k_exit_ok;
}

void declare(CLI::App& sub, AnalyzeOptions& o) {
  sub.description("Convert a logged run to the WCS and compare it with the nominal path (Fig. 4)");
  o.add_to(sub);
}

}  // namespace

void add_analyze_command(CLI::App& app, Action& action) {
  add_command(app, action, "analyze", run, declare);
}

}  // namespace rotsync::cli
