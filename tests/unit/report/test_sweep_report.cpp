// The sweep's outputs from a hand-made table: one colour scale per quantity for every
// machine and scheme, centred on 0 (a step of −470 µm is as saturated as +470 µm, in the
// opposite hue), a constant field one colour, CSV fields quoted and empty where absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rotsync/report/sweep_report.hpp"

namespace rotsync::report {
namespace {

SweepTable two_machines() {
  SweepTable t;
  t.machines = {"m1", "m2"};
  t.filters = {"0.1,0.064", "0.05"};
  t.feeds_mm_min = {3060, 9180};
  t.schemes = {smoothing::Scheme::Mcs, smoothing::Scheme::Wcs};
  for (std::size_t m = 0; m < 2; ++m)
    for (std::size_t f = 0; f < 2; ++f)
      for (std::size_t v = 0; v < 2; ++v)
        for (std::size_t s = 0; s < 2; ++s) {
          SweepTable::Cell c{m, f, v, s, {}};
          c.run.machine = t.machines[m];
          c.run.filter_label = t.filters[f];
          c.run.scheme = t.schemes[s];
          c.run.test.feed_mm_min = t.feeds_mm_min[v];
          // MCS: the paper's step, of opposite signs on the two machines; WCS: exactly 0.
          const double step = s == 0 ? (m == 0 ? -0.47 : 0.47) * (v + 1) / 2.0 / (f + 1) : 0.0;
          c.run.summary.step_mm = step;
          c.run.summary.plateau_before_mm = -step / 2;
          c.run.summary.plateau_after_mm = step / 2;
          c.run.summary.max_abs_error_mm = std::abs(step) * 0.76;
          t.cells.push_back(c);
        }
  return t;
}

TEST(SweepReport, HeatMapsShareOneScaleCentredOnZero) {
  const auto maps = sweep_heatmaps(two_machines());
  ASSERT_EQ(maps.size(), 2u * 2u * 2u);  // (max error, step) x machines x schemes
  for (const auto& h : maps) {
    const HeatScale s = heatmap_scale(h.map);
    const bool step = h.file_base.find("_step_") != std::string::npos;
    // The largest |value| of the quantity over the whole sweep: 470 um, 0.76 x 470 um.
    EXPECT_NEAR(s.half_range, step ? 470.0 : 0.76 * 470.0, 1e-9) << h.file_base;
    const bool mcs = h.file_base.find("_mcs_") != std::string::npos;
    if (step) {
      EXPECT_EQ(s.bar_lo, -s.bar_hi) << h.file_base;  // a signed quantity: ±, whatever the data
    } else {
      EXPECT_EQ(s.bar_lo, 0.0) << h.file_base;
    }
    EXPECT_EQ(s.constant, !mcs) << h.file_base;  // WCS: all 0, one colour (white)
    for (const auto& row : h.map.z)
      for (double v : row) {
        if (!mcs) EXPECT_EQ(heatmap_colour(s, v), 0.5);
      }
  }
  // −470 um and +470 um: the two ends of the colour map, 0 its centre.
  const HeatScale s = heatmap_scale(maps[4].map);
  EXPECT_EQ(heatmap_colour(s, -470.0), 0.0);
  EXPECT_EQ(heatmap_colour(s, 470.0), 1.0);
  EXPECT_EQ(heatmap_colour(s, 0.0), 0.5);
  EXPECT_NEAR(heatmap_colour(s, -235.0), 0.25, 1e-15);
}

TEST(SweepReport, AConstantFieldIsOneColourWhateverItsValue) {
  HeatMap h;
  h.z = {{5.0, 5.0}, {5.0, std::nan("")}};
  const HeatScale s = heatmap_scale(h);
  EXPECT_TRUE(s.constant);
  EXPECT_EQ(heatmap_colour(s, 5.0), 1.0);
  h.z = {{0.0, 0.0}};
  EXPECT_TRUE(heatmap_scale(h).constant);
  EXPECT_EQ(heatmap_colour(heatmap_scale(h), 0.0), 0.5);
}

TEST(SweepReport, CsvRowsAreNumbersWithEmptyAbsentsAndQuotedText) {
  SweepTable t = two_machines();
  t.cells.resize(2);
  t.cells[1].run.summary.step_mm.reset();
  t.cells[1].run.summary.plateau_before_mm.reset();
  t.cells[1].run.summary.plateau_after_mm.reset();
  t.cells[1].run.warnings = {"C peak 45 deg clamped to the travel, 30 deg", "say \"x\""};
  const std::string csv = sweep_csv(t);
  std::istringstream in(csv);
  std::string header, r0, r1;
  std::getline(in, header);
  std::getline(in, r0);
  std::getline(in, r1);
  EXPECT_EQ(header.substr(0, 31), "machine,axis,filter,scheme,feed");
  EXPECT_EQ(r0.substr(0, 33), "m1,C,\"0.1,0.064\",mcs,3060,0,121.2");
  EXPECT_NE(r0.find(",0.1175,-0.1175,-0.235,0,0,,"), std::string::npos) << r0;
  EXPECT_NE(r1.find(",wcs,3060,"), std::string::npos) << r1;
  EXPECT_NE(r1.find(",,,,"), std::string::npos) << r1;  // no plateaus, spreads, step
  EXPECT_TRUE(r1.ends_with(",\"C peak 45 deg clamped to the travel, 30 deg; say \"\"x\"\"\""))
      << r1;
}

}  // namespace
}  // namespace rotsync::report
