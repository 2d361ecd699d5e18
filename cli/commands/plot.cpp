// rotsync plot DIR: figures (PNG + SVG) of a results directory's time series.
#include <cstdio>
#include <memory>

#include "commands/commands.hpp"
#include "rotsync/report/plots.hpp"

namespace rotsync::cli {

int plot_dir(const std::string& dir) {
  auto w = report::plot_results_dir(dir);
  if (!w) return report_error(w.error());
  for (const auto& f : *w) std::printf("wrote %s.png and .svg\n", f.c_str());
  return k_exit_ok;
}

namespace {
void declare(CLI::App& sub, std::string& dir) {
  sub.description(
      "Figures (PNG, SVG) of a results directory: axes in the MCS, velocity and "
      "acceleration, contour error along the WCS path per scheme");
  sub.add_option("DIR", dir,
                 "Results directory: summary.json and its time series (CSV or npz), or a "
                 "trade-off's tradeoff.json (its figure drawn again)")
      ->type_name("DIR")
      ->required();
}
}  // namespace

void add_plot_command(CLI::App& app, Action& action) {
  add_command(app, action, "plot", plot_dir, declare);
}

}  // namespace rotsync::cli
