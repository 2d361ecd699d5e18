// PathPoint's storage: OptionalRotary against std::optional<std::array<double, 2>>, the type
// whose interface it keeps in 16 bytes (every value held bit for bit, NaNs and infinities
// included, and none told apart from all of them), and the size of a point.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "rotsync/path.hpp"

namespace rotsync {
namespace {

using Pair = std::array<double, 2>;

std::vector<double> awkward_values() {
  using L = std::numeric_limits<double>;
  return {0.0,
          -0.0,
          1.0,
          -k_pi,
          L::denorm_min(),
          L::max(),
          L::infinity(),
          -L::infinity(),
          L::quiet_NaN(),
          -L::quiet_NaN(),
          L::signaling_NaN(),
          std::bit_cast<double>(std::uint64_t{0x7FF4'0000'0052'0751}),   // a payload off by one
          std::bit_cast<double>(std::uint64_t{0xFFF4'0000'0052'0752})};  // the sign flipped
}

TEST(OptionalRotary, HoldsEveryValueBitForBitAsStdOptionalDoes) {
  for (const double a : awkward_values()) {
    for (const double b : {0.0, -1.5, std::numeric_limits<double>::quiet_NaN()}) {
      const std::optional<Pair> want = Pair{a, b};
      const OptionalRotary r = want;
      ASSERT_TRUE(r.has_value()) << std::bit_cast<std::uint64_t>(a);
      EXPECT_TRUE(static_cast<bool>(r));
      const std::optional<Pair> back = r;
      ASSERT_TRUE(back.has_value());
      EXPECT_EQ(std::bit_cast<std::uint64_t>((*back)[0]), std::bit_cast<std::uint64_t>(a));
      EXPECT_EQ(std::bit_cast<std::uint64_t>((*back)[1]), std::bit_cast<std::uint64_t>(b));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(r->at(0)), std::bit_cast<std::uint64_t>(a));
    }
  }
}

TEST(OptionalRotary, NoneConvertsToAndFromStdNullopt) {
  const OptionalRotary none;
  EXPECT_FALSE(none.has_value());
  EXPECT_FALSE(static_cast<bool>(none));
  EXPECT_TRUE(none == std::nullopt);
  EXPECT_FALSE(std::optional<Pair>(none).has_value());
  EXPECT_THROW((void)none.value(), std::bad_optional_access);
  EXPECT_EQ(none.value_or(Pair{1.0, 2.0}), (Pair{1.0, 2.0}));
  const OptionalRotary from_nullopt = std::optional<Pair>{};
  EXPECT_FALSE(from_nullopt.has_value());
  OptionalRotary r = Pair{0.25, -0.5};
  EXPECT_FALSE(r == none);
  EXPECT_EQ(r.value(), (Pair{0.25, -0.5}));
  r.reset();
  EXPECT_TRUE(r == none);
  r.emplace(Pair{1.0, 0.0});
  EXPECT_EQ(*r, (Pair{1.0, 0.0}));
  r = std::nullopt;
  EXPECT_FALSE(r.has_value());
}

TEST(OptionalRotary, APointWithANanAngleIsStillRefusedAsNotFinite) {
  std::vector<PathPoint> pts(2);
  pts[1].tip = Vec3(1.0, 0.0, 0.0);
  pts[1].feed_mm_s = 10.0;
  for (PathPoint& p : pts) p.rotary = Pair{0.0, 0.0};
  pts[1].rotary = Pair{std::numeric_limits<double>::quiet_NaN(), 0.0};
  const auto path = make_path(pts);
  ASSERT_FALSE(path.has_value());
  EXPECT_NE(path.error().message.find("rotary angle is not finite"), std::string::npos)
      << path.error().message;
}

TEST(PathPoint, IsAtMost104Bytes) {
  // 120 with std::optional's 24 bytes, a 4-byte Motion and the fields in declaration order
  // of old; a path of 10^6 points is written and read several times as it is built.
  EXPECT_LE(sizeof(PathPoint), 104U);
  EXPECT_EQ(sizeof(OptionalRotary), 16U);
}

}  // namespace
}  // namespace rotsync
