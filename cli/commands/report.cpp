// rotsync report DIR -o FILE: the self-contained HTML report of a results directory.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands/commands.hpp"
#include "commands/measure_common.hpp"
#include "rotsync/report/analyze_report.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/html.hpp"

namespace rotsync::cli {

std::string machine_description_json(const kinematics::Machine& m) {
  return report::machine_parameters_json(m).dump(-1, ' ', false,
                                                 nlohmann::json::error_handler_t::replace);
}

int write_report(const std::string& dir, const std::string& file, const std::string& machine_json) {
  auto html = report::html_report(dir, machine_json);
  if (!html) return report_error(html.error());
  if (auto w = report::write_file_atomic(file, *html); !w) return report_error(w.error());
  std::printf("wrote %s\n", file.c_str());
  return k_exit_ok;
}

namespace {
/// The directory of a result: DIR itself, or the folder of a result file.
std::filesystem::path report_dir(const std::string& dir) {
  const std::filesystem::path p(dir);
  return std::filesystem::is_regular_file(p) ? p.parent_path() : p;
}

struct ReportOptions {
  std::string dir, out;  ///< empty: DIR/report.html
  MachineOptions machine;
  const CLI::Option* machine_opt = nullptr;  ///< whether --machine was given
};

int run(const ReportOptions& o) {
  std::string mj;
  if (o.machine_opt->count() > 0) {
    auto mm = resolve_machine(o.machine);
    if (!mm) return report_error(mm.error());
    mj = machine_description_json(*mm);
  }
  const std::string out = o.out.empty() ? (report_dir(o.dir) / "report.html").string() : o.out;
  return write_report(o.dir, out, mj);
}

void declare(CLI::App& sub, ReportOptions& o) {
  sub.description(
      "Self-contained HTML report (zoomable charts, summary, parameters, machine) of a "
      "results directory");
  sub.add_option("DIR", o.dir,
                 "Result: a directory with summary.json and its time series (CSV or npz), "
                 "tradeoff.json, surface_summary.json or identify.json, or such a file")
      ->type_name("DIR")
      ->required();
  sub.add_option("-o,--output", o.out, "HTML file to write (default: DIR/report.html)")
      ->type_name("FILE");
  o.machine_opt = sub.add_option("--machine", o.machine.machine,
                                 "Machine of the runs (default: the one recorded in "
                                 "parameters.json)")
                      ->type_name("NAME|FILE");
}

}  // namespace

void add_report_command(CLI::App& app, Action& action) {
  add_command(app, action, "report", run, declare);
}

}  // namespace rotsync::cli
