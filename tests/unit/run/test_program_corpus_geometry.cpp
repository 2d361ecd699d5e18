// The corpus' geometry programs (tests/data/programs/*_geometry.*, make_programs.py): a
// ring groove of radius 40 mm cut with each control's path-changing codes (G28/G53, SUPA,
// CR=, CIP, P turns). Their feed length is the groove's closed form and they end where the
// retracts in machine coordinates and to the reference point (the machine's default home,
// Z at its upper travel limit 500 mm) put the tool. Heidenhain's cuts the groove in a working
// plane tilted by PLANE SPATIAL SPB+20: its last cut point is Ry(20°)(40, 0, -3).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/run/program.hpp"

namespace rotsync::run {
namespace {

namespace fs = std::filesystem;
const fs::path k_dir = fs::path(ROTSYNC_SOURCE_DIR) / "tests" / "data" / "programs";
constexpr double k_pi_ = std::numbers::pi;

struct Case {
  const char* file;
  const char* machine;
  double feed_length_mm;  ///< closed form
  Vec3 end;               ///< the tip after the last retract
};

TEST(ProgramCorpusGeometry, RingGrooveLengthAndEndPointsAreTheClosedForms) {
  const double circle = 2 * k_pi_ * 40;
  const Case cases[] = {
      // 2 mm plunge, three helical full circles of 1 mm pitch, a flat circle; G53 Z450,
      // then G91 G28 X0 Y0: X Y at home (0, 0).
      {"fanuc_geometry.nc", "paper-bc", 2 + 3 * std::hypot(circle, 1.0) + circle, {0, 0, 450}},
      // Six half circles by CR=40 of 0.5 mm each, the flat circle as two CIP halves; the
      // last SUPA Z450 (TRAFOOF) over the end of the cut.
      {"siemens_geometry.mpf", "paper-bc", 2 + 6 * std::hypot(circle / 2, 0.5) + circle,
       {40, 0, 450}},
      // In the plane tilted by SPB+20 (lengths are kept): a 2 mm plunge, three levels of
      // 1 mm plunge + full circle. PLANE RESET TURN turns B back with the linear axes
      // standing: the tip is the machine axes' point, the plane's (40, 0, 2) untilted.
      {"heidenhain_geometry.h", "paper-bc", 2 + 3 * (1 + circle), {40, 0, 2}},
      // One helix of P3 turns 3 mm down, the flat circle; G91 G28 Z0 to Z 500.
      {"linuxcnc_geometry.ngc", "linuxcnc-xyzbc-trt", 2 + std::hypot(3 * circle, 3.0) + circle,
       {40, 0, 500}},
  };
  for (const Case& c : cases) {
    nc::ReadOptions opt;
    opt.machine = *kinematics::builtin_machine(c.machine);
    auto p = nc::read_program_file(k_dir / c.file, opt);
    ASSERT_TRUE(p.has_value()) << p.error().to_string();
    EXPECT_TRUE(p->warnings.empty()) << c.file << ": " << p->warnings.front().to_string();
    double feed = 0.0;
    const auto& pts = p->path.points;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (pts[i].motion == Motion::Feed) feed += (pts[i].tip - pts[i - 1].tip).norm();
    }
    // Chords within 0.001 mm at radius 40 are shorter than the arc by < 1e-5 of it.
    EXPECT_NEAR(feed, c.feed_length_mm, 1e-5 * c.feed_length_mm) << c.file;
    EXPECT_LE(feed, c.feed_length_mm + 1e-9) << c.file;
    EXPECT_LT((pts.back().tip - c.end).norm(), 1e-9) << c.file << ": " << pts.back().tip.transpose();
    if (std::string(c.file) == "heidenhain_geometry.h") {
      const double b = 20 * k_pi_ / 180;
      Vec3 last_cut = Vec3::Zero();
      for (const PathPoint& q : pts) {
        if (q.motion == Motion::Feed) last_cut = q.tip;
      }
      const Vec3 want(40 * std::cos(b) - 3 * std::sin(b), 0, -40 * std::sin(b) - 3 * std::cos(b));
      EXPECT_LT((last_cut - want).norm(), 1e-9) << last_cut.transpose();
    }
    SimConfig sim;
    auto r = simulate_program(*p, opt.machine, sim);
    ASSERT_TRUE(r.has_value()) << r.error().to_string();
    EXPECT_TRUE(std::isfinite(r->stats.max_abs_error_mm)) << c.file;
  }
}

}  // namespace
}  // namespace rotsync::run
