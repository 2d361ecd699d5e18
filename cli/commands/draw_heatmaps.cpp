// rotsync draw-heatmaps FILE (hidden): what a sweep's helper processes run, drawing their share
// of the heat maps from the JSON the sweep hands them (run::draw_heatmap_file).
#include <memory>
#include <string>

#include "commands/commands.hpp"
#include "options.hpp"
#include "rotsync/run/sweep.hpp"

namespace rotsync::cli {

void add_draw_heatmaps_command(CLI::App& app, Action& action) {
  auto file = std::make_shared<std::string>();
  CLI::App* draw =
      app.add_subcommand("draw-heatmaps", "Draw the heat maps of a sweep's helper file");
  draw->group("");
  draw->add_option("FILE", *file, "Heat maps as JSON (report::heatmaps_json)")->required();
  draw->callback([file, &action] {
    action = [file] {
      auto n = run::draw_heatmap_file(*file);
      return n ? k_exit_ok : report_error(n.error());
    };
  });
}

}  // namespace rotsync::cli
