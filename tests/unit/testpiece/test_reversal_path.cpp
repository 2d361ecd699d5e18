#include <gtest/gtest.h>

#include "rotsync/testpiece/reversal.hpp"

using namespace rotsync;

TEST(ReversalPath, DefaultIsThePapersLineWithCRampingToThePeakAtTheMiddle) {
  testpiece::ReversalConfig c;
  c.blocks_per_half = 4;
  const auto m = kinematics::paper_machine();
  auto p = testpiece::reversal_path(c, m);
  ASSERT_TRUE(p);
  ASSERT_EQ(p->size(), 9u);
  EXPECT_NEAR(p->length_mm(), 183.6, 1e-12);
  for (const PathPoint& q : p->points) {
    EXPECT_DOUBLE_EQ(q.tip.x(), 121.286);
    EXPECT_DOUBLE_EQ(q.tip.z(), 0.0);
    // C = peak · (1 − |y| / 91.8), linear in path length, B = 0.
    EXPECT_NEAR((*q.rotary)[1], deg_to_rad(45.0) * (1.0 - std::abs(q.tip.y()) / 91.8), 1e-12);
    EXPECT_EQ((*q.rotary)[0], 0.0);
  }
  EXPECT_NEAR(p->points.front().tip.y(), -91.8, 1e-12);
  EXPECT_NEAR(p->points.back().tip.y(), 91.8, 1e-12);
}

TEST(ReversalPath, LineIsCentredOnTheAxisForAnyLengthUnlessAStartIsGiven) {
  // The paper's text reading: 160 mm, which centred runs from -80 to +80 mm (as the CLI's
  // default -length/2 does).
  const auto m = kinematics::paper_machine();
  testpiece::ReversalConfig c;
  c.length_mm = 160.0;
  auto p = testpiece::reversal_path(c, m);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->points.front().tip.y(), -80.0, 1e-12);
  EXPECT_NEAR(p->points.back().tip.y(), 80.0, 1e-12);
  EXPECT_NEAR(p->points[1].tip.y(), 0.0, 1e-12);  // the reversal on the WCS X axis
  EXPECT_DOUBLE_EQ(c.y_start(), -80.0);
  c.y_start_mm = -10.0;  // an explicit start moves the line along the feed
  p = testpiece::reversal_path(c, m);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->points.front().tip.y(), -10.0, 1e-12);
  EXPECT_NEAR(p->points.back().tip.y(), 150.0, 1e-12);
}

TEST(ReversalPath, BVariantRunsAlongXAtZ0WithB) {
  testpiece::ReversalConfig c;
  c.axis = 'B';
  auto p = testpiece::reversal_path(c, kinematics::paper_machine());
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->points[1].tip.z(), 121.286, 1e-12);
  EXPECT_NEAR(p->points[1].tip.x(), 0.0, 1e-12);
  EXPECT_NEAR((*p->points[1].rotary)[0], deg_to_rad(45.0), 1e-12);
  // The tool tilts relative to the workpiece: orientation (sin B, 0, cos B)... in the WCS.
  EXPECT_NEAR(std::abs(p->points[1].orientation.x()), std::sin(deg_to_rad(45.0)), 1e-12);
}

TEST(ReversalPath, ValidateNamesTheFieldInTheLibrarysTerms) {
  const auto m = kinematics::paper_machine();
  testpiece::ReversalConfig c;
  c.peak_deg = 0.0;
  auto v = testpiece::validate(c, m);
  ASSERT_FALSE(v);
  EXPECT_EQ(v.error().field, "peak_deg");
  EXPECT_NE(v.error().message.find("peak_deg"), std::string::npos);
  EXPECT_EQ(v.error().message.find("--"), std::string::npos) << "no CLI flag: " << v.error().message;
  c = {};
  c.feed_mm_min = -1;
  EXPECT_EQ(testpiece::validate(c, m).error().field, "feed_mm_min");
}
