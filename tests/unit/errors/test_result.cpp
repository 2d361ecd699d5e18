// Result<T> and Result<void> (include/rotsync/error.hpp): the Error is held behind a
// pointer, so that a successful call builds and destroys none; a failure keeps its Error
// through copies and moves, and ROTSYNC_TRY passes it on unchanged.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "rotsync/error.hpp"

namespace {

using rotsync::Error;
using rotsync::ErrorCode;
using rotsync::Result;

Result<void> check_positive(double x) {
  if (!(x > 0.0)) return rotsync::fail(ErrorCode::InvalidArgument, "x must be > 0");
  return {};
}

Result<double> half_of_positive(double x) {
  ROTSYNC_TRY(check_positive(x));
  return x / 2.0;
}

TEST(Result, SuccessHoldsNoErrorObject) {
  // Was: Result<void> held an Error by value, so every successful call built and destroyed
  // one (two strings, a vector): 117 M instructions in ~Error reading a 0.1 mm program.
  static_assert(sizeof(Result<void>) == sizeof(void*));
  static_assert(sizeof(Result<double>) <= 2 * sizeof(double));
  static_assert(sizeof(Result<bool>) <= 2 * sizeof(void*));
  const Result<void> ok;
  EXPECT_TRUE(ok.has_value());
  EXPECT_TRUE(ok.error().message.empty());  // an empty Error, as before
  EXPECT_NO_THROW(ok.value_or_throw());
}

TEST(Result, FailureKeepsItsErrorThroughCopiesAndMoves) {
  Error e{ErrorCode::Parse, "bad word", {"p.nc", 3, 7}};
  e.more.push_back(Error{ErrorCode::Parse, "second", {"p.nc", 9, 1}});
  const Result<void> failed = rotsync::Unexpected{e};
  ASSERT_FALSE(failed.has_value());
  const Result<void> copy = failed;  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_EQ(copy.error().to_string(), "p.nc:3:7: error: bad word\np.nc:9:1: error: second");
  EXPECT_EQ(failed.error().to_string(), copy.error().to_string());  // the original unchanged
  Result<void> moved = std::move(const_cast<Result<void>&>(copy));
  EXPECT_EQ(moved.error().where.column, 7);
  moved = Result<void>{};
  EXPECT_TRUE(moved.has_value());
  moved = failed;
  EXPECT_EQ(moved.error().message, "bad word");

  Result<std::vector<int>> v = rotsync::Unexpected{e};
  const Result<std::vector<int>> v2 = v;
  EXPECT_EQ(v2.error().more.size(), 1U);
  Error taken = std::move(v).error();
  EXPECT_EQ(taken.where.line, 3);
}

TEST(Result, TryPassesTheErrorOnAndValuesThrough) {
  const auto good = half_of_positive(3.0);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(*good, 1.5);
  const auto bad = half_of_positive(-1.0);
  ASSERT_FALSE(bad.has_value());
  EXPECT_EQ(bad.error().message, "x must be > 0");
  EXPECT_EQ(bad.error().code, ErrorCode::InvalidArgument);
  try {
    (void)half_of_positive(0.0).value_or_throw();
    ADD_FAILURE() << "no exception";
  } catch (const rotsync::Exception& x) {
    EXPECT_EQ(std::string(x.what()), "error: x must be > 0");
    EXPECT_EQ(x.error().code, ErrorCode::InvalidArgument);
  }
  EXPECT_EQ(half_of_positive(8.0).value_or_throw(), 4.0);
}

}  // namespace
