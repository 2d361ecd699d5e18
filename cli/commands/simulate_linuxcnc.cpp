// rotsync simulate --control linuxcnc --ini FILE: the LinuxCNC control model.
#include "commands/simulate_linuxcnc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "options.hpp"
#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/nc/linuxcnc_program.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/linuxcnc_log.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/run/linuxcnc.hpp"
#include "rotsync/sim/linuxcnc.hpp"
#include "rotsync/version.hpp"

namespace rotsync::cli {

int run_simulate_linuxcnc(const LinuxcncSimulateArgs& a) {
  auto cfg = nc::read_linuxcnc_ini(a.ini);
  if (!cfg) {
    Error e = cfg.error();
    if (e.code == ErrorCode::Io) e.message = "--ini: " + e.message;
    return report_error(e);
  }
  auto prog = run::read_linuxcnc_program_file_at_home(a.program, *cfg, a.machine);
  if (!prog) return report_error(prog.error());

  const std::filesystem::path target(a.out);
  auto out_dir = report::OutputDir::create(target, "--out");  // one set: see docs/errors.md
  if (!out_dir) return report_error(out_dir.error());
  const std::filesystem::path dir = out_dir->path();  // temporary until committed
  auto series_opts = a.run.series_options();
  if (!series_opts) return report_error(series_opts.error());
  const std::string stem = report::output_stem(a.program);
  auto series =
      report::LinuxcncLogWriter::open(dir, fmt::format("simulate_{}_linuxcnc", stem), *series_opts);
  if (!series) return report_error(series.error());
  std::function<void(const sim::LinuxcncSample&)> sink;  // none without a series file
  if (!series->file_name().empty()) sink = [&](const sim::LinuxcncSample& s) { series->add(s); };
  auto r = run::simulate_linuxcnc_program(*prog, *cfg, a.machine, sink,
                                          run::k_default_linuxcnc_settle_cycles, a.max_cycles);
  if (!r) return report_error(r.error());
  if (auto w = series->commit(); !w) return report_error(w.error());
  const std::string& csv = series->file_name();

  nlohmann::json warnings = nlohmann::json::array();
  for (const auto& d : r->run.warnings) warnings.push_back(d.to_string());
  nlohmann::json j;
  j["control"] = "linuxcnc";
  j["program"] = a.program;
  j["ini"] = a.ini;
  j["kinematics"] = r->kinematics;
  j["servo_period_s"] = cfg->servo_period_s;
  j["segments"] = r->run.segments;
  j["cycles"] = r->run.cycles;
  j["motion_time_s"] = r->run.motion_time_s;
  j["peak_path_speed_mm_per_s"] = r->peak_path_speed;
  if (!csv.empty()) j[std::string(report::series_key(csv))] = csv;
  j["warnings"] = warnings;
  j["rotsync_version"] = std::string(k_version);
  if (auto c = report::write_file_atomic(
          dir / "summary.json",
          nlohmann::json::array({j}).dump(2, ' ', false, nlohmann::json::error_handler_t::replace) +
              "\n");
      !c) {
    return report_error(c.error());
  }
  if (auto c = out_dir->commit(); !c) return report_error(c.error());
  for (const auto& d : r->run.warnings) std::fprintf(stderr, "%s\n", d.to_string().c_str());
  std::printf(
      "%s: LinuxCNC 2.9 model (%s), %zu lines, %zu segments, motion %.3f s (%zu cycles "
      "of %.3f ms), peak speed %.3f mm/s\n",
      a.program.c_str(), a.ini.c_str(), prog->lines, r->run.segments, r->run.motion_time_s,
      r->run.cycles, cfg->servo_period_s * 1e3, r->peak_path_speed);
  if (csv.empty()) {
    std::printf("wrote summary.json to %s\n", target.c_str());
  } else {
    std::printf("wrote %s and %s to %s\n", csv.c_str(), "summary.json", target.c_str());
  }
  return k_exit_ok;
}

}  // namespace rotsync::cli
