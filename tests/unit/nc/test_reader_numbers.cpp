// Reader: the numbers of words, against std::from_chars of the same text: every count of
// integer and fraction digits up to 29 (the reader's own conversion up to 15 significant
// digits, from_chars beyond), signs, mid-line and at the end of the line.
#include <gtest/gtest.h>

#include <charconv>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "reader_helpers.hpp"

namespace rotsync::nc {
namespace {

/// A decimal number of `int_digits` and `frac_digits` digits (none: no point), sign and
/// leading zeros as the generator draws them.
std::string number(std::mt19937& g, int int_digits, int frac_digits) {
  std::uniform_int_distribution<int> digit(0, 9), coin(0, 3);
  std::string s;
  if (const int sign = coin(g); sign < 2) s += sign == 0 ? '-' : '+';
  for (int i = 0; i < int_digits; ++i) s += static_cast<char>('0' + digit(g));
  if (frac_digits > 0 || coin(g) == 2) s += '.';
  for (int i = 0; i < frac_digits; ++i) s += static_cast<char>('0' + digit(g));
  return s;
}

double from_chars(const std::string& s) {
  std::string t = s[0] == '+' ? s.substr(1) : s;
  double v = 0.0;
  std::from_chars(t.data(), t.data() + t.size(), v);
  return v;
}

ReadOptions unbounded() {  // no travel limits: every word value up to 1e9 reads
  ReadOptions o;
  o.dialect = Dialect::Fanuc;
  for (auto& a : o.machine.linear) {
    a.min_mm = -std::numeric_limits<double>::infinity();
    a.max_mm = std::numeric_limits<double>::infinity();
  }
  return o;
}

/// A case's X and Z as written.
struct Case {
  std::string x, z;
};

/// The two points of each case in `text` read in dialect `d` (after the program's start:
/// points 1 + 2i and 2 + 2i); none, with a failure, if the program does not read or has
/// other points.
std::vector<std::pair<PathPoint, PathPoint>> case_points(const std::string& text, Dialect d,
                                                         std::size_t cases) {
  ReadOptions o = unbounded();
  o.dialect = d;
  const auto r = read_program(text, "t.nc", o);
  if (!r) {
    ADD_FAILURE() << r.error().to_string();
    return {};
  }
  if (r->path.size() != 1 + 2 * cases) {
    ADD_FAILURE() << r->path.size() << " points for " << cases << " cases";
    return {};
  }
  std::vector<std::pair<PathPoint, PathPoint>> out;
  for (std::size_t i = 1; i + 1 < r->path.size(); i += 2)
    out.emplace_back(r->path.points[i], r->path.points[i + 1]);
  return out;
}

TEST(NcReaderNumbers, EveryDigitCountReadsAsFromChars) {
  std::mt19937 g(20261224);
  std::vector<Case> cases;
  std::string text = "G0 X0 Y0 Z0\n";
  for (int id = 0; id <= 9; ++id) {
    for (int fd = 0; fd <= 20; ++fd) {
      if (id + fd == 0) continue;
      for (int rep = 0; rep < 3; ++rep) {
        // X mid-line (8 or more characters follow it), Z last on the line (fewer follow).
        Case c{number(g, id, fd), number(g, id, fd)};
        text += "G1 X" + c.x + " Y1 Z" + c.z + " F100\n";
        text += "G1 X1 Y2 Z" + c.z + "\n";
        cases.push_back(c);
      }
    }
  }
  const auto points = case_points(text, Dialect::Fanuc, cases.size());
  ASSERT_EQ(points.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [a, b] = points[i];
    EXPECT_EQ(a.tip.x(), from_chars(cases[i].x)) << cases[i].x;
    EXPECT_EQ(a.tip.z(), from_chars(cases[i].z)) << cases[i].z;
    EXPECT_EQ(b.tip.z(), from_chars(cases[i].z)) << cases[i].z;
  }
}

// Numbers last in the text (no line end after them) and before lone CR line ends: read as
// from_chars.
TEST(NcReaderNumbers, NumbersAtTheTextsEndAndBeforeLoneCrReadAsFromChars) {
  std::mt19937 g(20261225);
  for (int id = 0; id <= 9; ++id) {
    for (int fd = 0; fd <= 10; ++fd) {
      if (id + fd == 0) continue;
      const std::string x = number(g, id, fd), z = number(g, id, fd);
      const std::string text =
          "G0 X0 Y0 Z0\rG1 X" + x + " Z" + z + " F100\rG1 X1 Z" + z + "\r(5.5)\rG1 X2 Z" + z;
      const auto r = read_program(text, "t.nc", unbounded());
      ASSERT_TRUE(r.has_value()) << r.error().to_string();
      ASSERT_EQ(r->path.size(), 4u);
      EXPECT_EQ(r->path.points[1].tip.x(), from_chars(x)) << x;
      EXPECT_EQ(r->path.points[1].tip.z(), from_chars(z)) << z;
      EXPECT_EQ(r->path.points[2].tip.z(), from_chars(z)) << z;
      EXPECT_EQ(r->path.points[3].tip.z(), from_chars(z)) << z;
    }
  }
}

// Heidenhain L blocks: the words of a plain number (read straight from the line) as
// from_chars reads them, in either case, before a blank, a tab, a comment or the line's end;
// FMAX, M words and incremental IX beside them.
TEST(NcReaderNumbers, HeidenhainWordsReadAsFromChars) {
  std::mt19937 g(20261226);
  std::uniform_int_distribution<int> coin(0, 3);
  std::vector<Case> cases;
  std::string text = "0 BEGIN PGM T MM\n1 L X+0 Y+0 Z+0 FMAX\n";
  int ln = 2;
  for (int id = 0; id <= 9; ++id) {
    for (int fd = 0; fd <= 12; ++fd) {
      if (id + fd == 0) continue;
      Case c{number(g, id, fd), number(g, id, fd)};
      const char* x = coin(g) == 0 ? "x" : "X";
      const char* sep = coin(g) == 0 ? "\t" : " ";
      text += std::to_string(ln++) + " L " + x + c.x + sep + "Y+1 Z" + c.z + " F100 M3\n";
      text += std::to_string(ln++) + " L IX+1 Y+2 z" + c.z + (coin(g) == 0 ? ";c\n" : "\n");
      cases.push_back(c);
    }
  }
  text += std::to_string(ln) + " END PGM T MM\n";
  const auto points = case_points(text, Dialect::Heidenhain, cases.size());
  ASSERT_EQ(points.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto& [a, b] = points[i];
    EXPECT_EQ(a.tip.x(), from_chars(cases[i].x)) << cases[i].x;
    EXPECT_EQ(a.tip.y(), 1.0);
    EXPECT_EQ(a.tip.z(), from_chars(cases[i].z)) << cases[i].z;
    EXPECT_EQ(b.tip.x(), from_chars(cases[i].x) + 1.0) << cases[i].x;
    EXPECT_EQ(b.tip.z(), from_chars(cases[i].z)) << cases[i].z;
    EXPECT_EQ(a.feed_mm_s > 0.0, true);
  }
}

}  // namespace
}  // namespace rotsync::nc
