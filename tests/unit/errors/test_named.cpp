// The core's text helpers (include/rotsync/named.hpp, parse.hpp): an enumeration's words
// looked up in one table both ways, and an item cut at its separator.
#include <gtest/gtest.h>

#include <string>
#include <string_view>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/named.hpp"
#include "rotsync/nc/dialect.hpp"
#include "rotsync/parse.hpp"

namespace {

using rotsync::Named;

enum class Colour { Red, Green, Blue };
constexpr Named<Colour> k_colours[] = {{Colour::Red, "red"}, {Colour::Green, "green"}};

TEST(Named, NameOfAValueAndValueOfANameComeFromTheOneTable) {
  EXPECT_EQ(rotsync::name_of(k_colours, Colour::Green), "green");
  EXPECT_EQ(rotsync::name_of(k_colours, Colour::Blue), "?");  // not in the table
  EXPECT_EQ(rotsync::name_of(k_colours, Colour::Blue, "none"), "none");
  EXPECT_EQ(rotsync::parse_named(k_colours, "red"), Colour::Red);
  EXPECT_FALSE(rotsync::parse_named(k_colours, "blue").has_value());
  EXPECT_FALSE(rotsync::parse_named(k_colours, "Red").has_value());  // words are exact
}

TEST(Named, EveryDialectAndBranchNameReadsBackAsItsValue) {
  // The words of docs/options.md (--dialect, --branch).
  for (std::string_view w : {"auto", "fanuc", "siemens", "heidenhain", "linuxcnc"}) {
    const auto d = rotsync::nc::parse_dialect(w);
    ASSERT_TRUE(d.has_value()) << w;
    EXPECT_EQ(rotsync::nc::to_string(*d), w);
  }
  EXPECT_FALSE(rotsync::nc::parse_dialect("iso").has_value());
  for (const char* w : {"continuity", "sym+", "sym-", "shortest"}) {
    const auto b = rotsync::kinematics::parse_branch(w);
    ASSERT_TRUE(b.has_value()) << w;
    EXPECT_STREQ(rotsync::kinematics::to_string(*b), w);
  }
  EXPECT_FALSE(rotsync::kinematics::parse_branch("nearest").has_value());
}

TEST(SplitOnce, CutsAtTheFirstSeparatorOnly) {
  const auto p = rotsync::split_once("kv=30=x", '=');
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->first, "kv");
  EXPECT_EQ(p->second, "30=x");
  const auto e = rotsync::split_once("fir:", ':');
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->first, "fir");
  EXPECT_EQ(e->second, "");
  EXPECT_FALSE(rotsync::split_once("kv", '=').has_value());
}

TEST(SplitOnce, AnItemWithoutEqualsSignIsAnErrorQuotingItAndWhatIsAllowed) {
  const auto r = rotsync::split_key_value("kv", "keys kv, ff");
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().message, "'kv' is not key=value; allowed: keys kv, ff");
  const auto ok = rotsync::split_key_value("ff=0.5", "keys kv, ff");
  ASSERT_TRUE(ok.has_value());
  EXPECT_EQ(ok->first, "ff");
  EXPECT_EQ(ok->second, "0.5");
}

}  // namespace
