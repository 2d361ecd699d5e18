// Machine description files: round trip with the built-ins, errors with locations.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine_file.hpp"

namespace rotsync::kinematics {
namespace {

void expect_same(const Machine& a, const Machine& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(kinematic_type(a), kinematic_type(b));
  EXPECT_DOUBLE_EQ(a.tool_length_mm, b.tool_length_mm);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(a.linear[i].min_mm, b.linear[i].min_mm);
    EXPECT_EQ(a.linear[i].max_mm, b.linear[i].max_mm);
    EXPECT_EQ(a.linear[i].max_velocity_mm_s, b.linear[i].max_velocity_mm_s);
    EXPECT_EQ(a.linear[i].max_accel_mm_s2, b.linear[i].max_accel_mm_s2);
    EXPECT_EQ(a.linear[i].max_jerk_mm_s3, b.linear[i].max_jerk_mm_s3);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const RotaryAxis &x = a.rotary[i], &y = b.rotary[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.mount, y.mount);
    EXPECT_LT((x.direction - y.direction).norm(), 1e-15);
    EXPECT_EQ(x.centre, y.centre);
    EXPECT_EQ(std::isfinite(x.min_rad), std::isfinite(y.min_rad));
    EXPECT_EQ(std::isfinite(x.max_rad), std::isfinite(y.max_rad));
    if (std::isfinite(x.min_rad)) EXPECT_NEAR(x.min_rad, y.min_rad, 1e-14);
    if (std::isfinite(x.max_rad)) EXPECT_NEAR(x.max_rad, y.max_rad, 1e-14);
    EXPECT_NEAR(x.max_velocity_rad_s, y.max_velocity_rad_s, 1e-12);
    EXPECT_NEAR(x.max_accel_rad_s2, y.max_accel_rad_s2, 1e-10);
    EXPECT_NEAR(x.max_jerk_rad_s3, y.max_jerk_rad_s3, 1e-9);
  }
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(MachineFile, TheBuiltinsAreTheShippedFilesEveryOne) {
  // The catalogue is machines/*.toml compiled in: every shipped file is a built-in machine
  // of its file name, read back to what the file says, and none is left out.
  std::set<std::string> files;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(ROTSYNC_SOURCE_DIR) + "/machines")) {
    if (e.path().extension() == ".toml") files.insert(e.path().stem().string());
  }
  std::set<std::string> names;
  for (const Machine& m : builtin_machines()) {
    names.insert(m.name);
    const std::string path = std::string(ROTSYNC_SOURCE_DIR) + "/machines/" + m.name + ".toml";
    const std::string text = read(path);
    ASSERT_FALSE(text.empty()) << path;
    auto parsed = parse_machine_toml(text, path);
    ASSERT_TRUE(parsed) << parsed.error().to_string();
    expect_same(*parsed, m);
    // The shipped file is what the writer writes: a user's copy starts from the same text.
    EXPECT_EQ(machine_to_toml(m), text) << path;
  }
  EXPECT_EQ(names, files);
  EXPECT_EQ(builtin_machines().front().name, "paper-bc");  // the default
}

TEST(MachineFile, ThePapersBuiltinHasThePapersGeometry) {
  // paper-bc is the model of the paper (Fig. 2: B about -Y carrying C about -Z, both through
  // the WCS origin, no tool length), with travel and dynamic limits added.
  const Machine file = *builtin_machine("paper-bc");
  const Machine paper = paper_machine();
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(file.rotary[i].name, paper.rotary[i].name);
    EXPECT_EQ(file.rotary[i].mount, paper.rotary[i].mount);
    EXPECT_EQ(file.rotary[i].direction, paper.rotary[i].direction);
    EXPECT_EQ(file.rotary[i].centre, paper.rotary[i].centre);
  }
  EXPECT_EQ(file.tool_length_mm, paper.tool_length_mm);
}

TEST(MachineFile, TheTrunnionsAAxisRunsThroughItsDocumentedPoint) {
  // ac-table: "A about +X through (0, 0, -80) mm": a workpiece point on that line keeps its
  // joint position whatever A, one off it does not.
  const Machine m = *builtin_machine("ac-table");
  const Vec3 on(25.0, 0.0, -80.0), off(25.0, 0.0, -70.0);
  for (double a : {-1.5, -0.4, 0.3}) {
    EXPECT_LT((linear_for(m, on, a, 0.0) - linear_for(m, on, 0.0, 0.0)).norm(), 1e-9);
    EXPECT_GT((linear_for(m, off, a, 0.0) - linear_for(m, off, 0.0, 0.0)).norm(), 1.0);
  }
}

TEST(MachineFile, WrittenDescriptionReadsBackToTheSameMachine) {
  for (const Machine& m : builtin_machines()) {
    auto parsed = parse_machine_toml(machine_to_toml(m), "x.toml");
    ASSERT_TRUE(parsed) << parsed.error().to_string();
    expect_same(*parsed, m);
  }
}

const char* k_minimal = R"(name = "mini"
type = "table-table"
[[rotary]]
name = "B"
mount = "table"
direction = "-Y"
[[rotary]]
name = "C"
mount = "table"
direction = [0, 0, -1]
)";

TEST(MachineFile, MinimalFileGivesThePaperKinematicsWithoutLimits) {
  auto m = parse_machine_toml(k_minimal, "mini.toml");
  ASSERT_TRUE(m) << m.error().to_string();
  const Machine p = paper_machine();
  Axes5 a;
  a.v = {1.0, 2.0, 3.0, 0.4, -1.1};
  EXPECT_LT((forward(*m, a).tip - forward(p, a).tip).norm(), 1e-12);
  EXPECT_FALSE(std::isfinite(m->rotary[1].max_rad));
  EXPECT_EQ(m->linear[0].max_velocity_mm_s, 0.0);
}

struct BadCase {
  std::string replace_from, replace_to;
  int line, column;
  std::string key;
};

TEST(MachineFile, ErrorsNameFileLineColumnAndKey) {
  const std::vector<BadCase> cases = {
      {"direction = \"-Y\"", "direction = \"-W\"", 6, 13, "rotary[0].direction"},
      {"direction = [0, 0, -1]", "direction = [0, 0, -2]", 10, 13, "rotary[1].direction"},
      {"mount = \"table\"\ndirection = [0", "mount = \"arm\"\ndirection = [0", 9, 9,
       "rotary[1].mount"},
      {"type = \"table-table\"", "type = \"head-head\"", 2, 8, "type"},
      {"name = \"B\"", "name = \"B\"\nspeed = 3", 5, 9, "rotary[0].speed"},
      {"name = \"C\"", "name = \"Q\"", 8, 8, "rotary[1].name"},
  };
  for (const BadCase& c : cases) {
    std::string text = k_minimal;
    const auto at = text.find(c.replace_from);
    ASSERT_NE(at, std::string::npos) << c.replace_from;
    text.replace(at, c.replace_from.size(), c.replace_to);
    auto m = parse_machine_toml(text, "bad.toml");
    ASSERT_FALSE(m) << c.key;
    EXPECT_EQ(m.error().where.file, "bad.toml");
    EXPECT_EQ(m.error().where.line, c.line) << m.error().to_string();
    EXPECT_EQ(m.error().where.column, c.column) << m.error().to_string();
    EXPECT_NE(m.error().message.find("'" + c.key + "'"), std::string::npos)
        << m.error().to_string();
  }
}

TEST(MachineFile, SyntaxErrorIsParseErrorWithLocation) {
  auto m = parse_machine_toml("name = \"x\"\ntype = = 3\n", "syn.toml");
  ASSERT_FALSE(m);
  EXPECT_EQ(m.error().code, ErrorCode::Parse);
  EXPECT_EQ(m.error().where.line, 2);
  EXPECT_GT(m.error().where.column, 0);
}

TEST(MachineFile, MissingRotaryTablesIsAnError) {
  auto m = parse_machine_toml("name = \"x\"\ntype = \"table-table\"\n", "r.toml");
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("'rotary'"), std::string::npos);
}

TEST(MachineFile, NonAsciiOutsideStringsIsAParseErrorNotUndefinedBehaviour) {
  // Was: toml++ 3.3 reached its TOML_UNREACHABLE on a bare key "_Є" (U+0404), found by
  // fuzz_machine_file. TOML allows non-ASCII characters only in strings and comments.
  const std::pair<std::string, std::pair<int, int>> bad[] = {
      {"_\xD0\x84\n", {1, 2}},
      {"name = \"x\" \xC2\xA1\n", {1, 12}},
      {"# \xC3\xA4\nname = \"\xC3\xA4\\\"\" \xE2\x80\x83= 1\n", {2, 14}},
      {"a = \"\"\"\n\xC3\xA4\n\"\"\"\nb = '\xC3\xA4' \xD0\x84\n", {4, 9}},
  };
  for (const auto& [text, at] : bad) {
    auto m = parse_machine_toml(text, "u.toml");
    ASSERT_FALSE(m) << text;
    EXPECT_EQ(m.error().code, ErrorCode::Parse) << text;
    EXPECT_EQ(m.error().where.line, at.first) << m.error().to_string();
    EXPECT_EQ(m.error().where.column, at.second) << m.error().to_string();
    EXPECT_NE(m.error().message.find("non-ASCII"), std::string::npos) << m.error().to_string();
  }
  // In strings and comments they are text: the file reads.
  std::string ok = k_minimal;
  ok.insert(0, "# Fr\xC3\xA4smaschine \xD0\x84 \"\n");
  const auto at = ok.find("name = \"");
  ASSERT_NE(at, std::string::npos);
  ok.insert(at + 8, "\xC3\xA4\xD0\x84 '#' ");
  auto m = parse_machine_toml(ok, "ok.toml");
  ASSERT_TRUE(m) << m.error().to_string();
  EXPECT_EQ(m->name.substr(0, 4), "\xC3\xA4\xD0\x84");
}

}  // namespace
}  // namespace rotsync::kinematics
