#include "commands/singularity_options.hpp"

namespace rotsync::cli {

void SingularityTestOptions::add_to(CLI::App& app) {
  add_number(app, "--feed", feed, "Tool feed in the WCS, mm/min, in [0.001, 1e5]", "MM/MIN");
  add_number(app, "--tilt", tilt, "Tool tilt from Z in both halves, deg, in [1e-6, 10]", "DEG");
  add_number(app, "--length", length, "Path length along X (centred on X = 0), mm, in [0.001, 1e4]",
             "MM");
  add_number(app, "--y", y, "WCS Y of the path (its distance from the C axis), mm, in [-1e4, 1e4]",
             "MM");
  add_number(app, "--ball-radius", ball_radius, "Ball end mill radius, mm, in [0, 100]", "MM");
  add_number(app, "--transition", transition,
             "Length of the orientation transition centred on X = 0, mm, in (0, length/2]", "MM");
  add_whole(app, "--transition-blocks", transition_blocks,
            "Blocks of the transition, 0 .. 1e6 (0 = a quarter of the feed per cycle each)", "N");
  ik_choice.add_to(app);
}

Result<testpiece::SingularityConfig> SingularityTestOptions::config() const {
  const testpiece::SingularityConfig t{.feed_mm_min = feed,
                                       .tilt_deg = tilt,
                                       .length_mm = length,
                                       .y_mm = y,
                                       .ball_radius_mm = ball_radius,
                                       .transition_mm = transition,
                                       .transition_blocks = transition_blocks};
  ROTSYNC_TRY(testpiece::validate(t));
  return t;
}

Result<kinematics::IkOptions> SingularityTestOptions::ik() const { return ik_choice.ik(); }

}  // namespace rotsync::cli
