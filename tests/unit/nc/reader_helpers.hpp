#pragma once
// What the NC reader tests share: a program read from text (as "t.nc"), expected to read or to
// fail, and the path points of one program line.
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "rotsync/nc/reader.hpp"

namespace rotsync::nc::testing {

inline Result<Program> read(std::string_view text, Dialect d, bool lenient = false) {
  ReadOptions o;
  o.dialect = d;
  o.lenient = lenient;
  return read_program(text, "t.nc", o);
}

/// The program, which must read.
inline Program ok(std::string_view text, Dialect d) {
  auto r = read(text, d);
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error().to_string());
  return r ? std::move(r).value() : Program{};
}

/// "t.nc:LINE:COL: error: ..." of a program that must not read.
inline std::string err(std::string_view text, Dialect d, bool lenient = false) {
  auto r = read(text, d, lenient);
  EXPECT_FALSE(r.has_value()) << text;
  return r ? std::string() : r.error().line_string();
}

/// The last path point of program line `line`.
inline const PathPoint& last_of_line(const Program& p, int line) {
  const PathPoint* found = nullptr;
  for (const PathPoint& q : p.path.points) {
    if (q.source_line == line) found = &q;
  }
  EXPECT_NE(found, nullptr) << "no point of line " << line;
  static const PathPoint none{};
  return found ? *found : none;
}

inline void expect_near(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}

}  // namespace rotsync::nc::testing
