#include "commands/singularity_options.hpp"

#include <cmath>

#include <fmt/format.h>

namespace rotsync::cli {

void SingularityTestOptions::add_to(CLI::App& app) {
  app.add_option("--feed", feed, "Tool feed in the WCS, mm/min, in [0.001, 1e5]")
      ->type_name("MM/MIN")->capture_default_str();
  app.add_option("--tilt", tilt, "Tool tilt from Z in both halves, deg, in [1e-6, 10]")
      ->type_name("DEG")->capture_default_str();
  app.add_option("--length", length, "Path length along X (centred on X = 0), mm, in [0.001, 1e4]")
      ->type_name("MM")
      ->capture_default_str();
  app.add_option("--y", y, "WCS Y of the path (its distance from the C axis), mm, in [-1e4, 1e4]")
      ->type_name("MM")
      ->capture_default_str();
  app.add_option("--ball-radius", ball_radius, "Ball end mill radius, mm, in [0, 100]")
      ->type_name("MM")->capture_default_str();
  app.add_option("--transition", transition,
                 "Length of the orientation transition centred on X = 0, mm, in (0, length/2]")
      ->type_name("MM")
      ->capture_default_str();
  app.add_option("--transition-blocks", transition_blocks,
                 "Blocks of the transition, 0 .. 1e6 (0 = a quarter of the feed per cycle each)")
      ->type_name("N")
      ->capture_default_str();
  ik_choice.add_to(app);
}

Result<testpiece::SingularityConfig> SingularityTestOptions::config() const {
  testpiece::SingularityConfig t;
  auto num = [](const std::string& opt, const std::string& text, const std::string& allowed,
                double& dst) -> Result<void> {
    auto v = parse_number(opt, text, allowed);
    if (!v) return Unexpected{v.error()};
    dst = *v;
    return {};
  };
  double blocks = 0.0;
  for (auto r : {num("--feed", feed, "a feed in (0, 1e5] mm/min", t.feed_mm_min),
                 num("--tilt", tilt, "an angle in (0, 10] deg", t.tilt_deg),
                 num("--length", length, "a length in (0, 1e4] mm", t.length_mm),
                 num("--y", y, "a position in [-1e4, 1e4] mm", t.y_mm),
                 num("--ball-radius", ball_radius, "a radius in [0, 100] mm", t.ball_radius_mm),
                 num("--transition", transition, "a length in (0, length/2] mm", t.transition_mm),
                 num("--transition-blocks", transition_blocks, "an integer in [0, 1e6]", blocks)}) {
    if (!r) return Unexpected{r.error()};
  }
  if (blocks != std::floor(blocks) || blocks < 0 || blocks > 1e6) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--transition-blocks must be an integer in [0, 1e6] (got {})",
                            transition_blocks));
  }
  t.transition_blocks = static_cast<int>(blocks);
  ROTSYNC_TRY(testpiece::validate(t));
  return t;
}

Result<kinematics::IkOptions> SingularityTestOptions::ik() const { return ik_choice.ik(); }

}  // namespace rotsync::cli
