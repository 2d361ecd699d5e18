// Writers: the text each control needs, and its limits.
#include <gtest/gtest.h>

#include "rotsync/nc/reader.hpp"
#include "rotsync/nc/writer.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::nc {
namespace {

Path reversal(int blocks = 1) {
  testpiece::ReversalConfig t;
  t.blocks_per_half = blocks;
  return *testpiece::reversal_path(t, kinematics::paper_machine());
}

std::string write(Dialect d, const WriteOptions& o = {}) {
  auto r = write_program(reversal(), d, o);
  EXPECT_TRUE(r) << (r ? "" : r.error().to_string());
  return r ? *r : std::string();
}

bool has(const std::string& text, const std::string& s) {
  return text.find(s) != std::string::npos;
}

TEST(NcWriter, FanucUsesG434WithToolLengthOffsetAndCancelsWithG49) {
  WriteOptions o;
  o.tool = 7;
  o.work_offset = "G54";
  const std::string t = write(Dialect::Fanuc, o);
  EXPECT_TRUE(has(t, "\nN20 G54\nN30 T7 M6\nN40 G43.4 H7\nN50 G0 X121.286 Y-91.8 Z0 B0 C0\n")) << t;
  EXPECT_TRUE(has(t, "G1 Y0 C45 F9180\n")) << t;
  EXPECT_TRUE(has(t, " Y91.8 C0\nN"));
  EXPECT_TRUE(has(t, "G49\nN"));
  EXPECT_TRUE(has(t, "M30\n%\n"));
  EXPECT_TRUE(t.rfind("%\nO1000", 0) == 0);
}

TEST(NcWriter, SiemensUsesTraoriWithDirectRotaryPositions) {
  const std::string t = write(Dialect::Siemens);
  EXPECT_TRUE(has(t, "TRAORI\nN"));
  EXPECT_TRUE(has(t, "ORIAXES\n"));
  EXPECT_TRUE(has(t, "G1 Y0 C45 F9180\n"));
  EXPECT_TRUE(has(t, "TRAFOOF\nN"));
  EXPECT_TRUE(has(t, "; ROTSYNC DIALECT=siemens"));
}

TEST(NcWriter, HeidenhainUsesFunctionTcpmAndSignedWords) {
  WriteOptions o;
  o.tool = 3;
  o.spindle_rpm = 2000;
  const std::string t = write(Dialect::Heidenhain, o);
  EXPECT_TRUE(t.rfind("0 BEGIN PGM ROTSYNC MM\n", 0) == 0) << t;
  EXPECT_TRUE(has(t, "TOOL CALL 3 Z S2000\n"));
  EXPECT_TRUE(has(t, "FUNCTION TCPM F TCP AXIS POS PATHCTRL AXIS\n"));
  EXPECT_TRUE(has(t, " L X+121.286 Y-91.8 Z+0 B+0 C+0 R0 FMAX M3\n"));
  EXPECT_TRUE(has(t, " L Y+0 C+45 F9180\n"));
  EXPECT_TRUE(has(t, "FUNCTION RESET TCPM\n"));
  EXPECT_TRUE(has(t, "END PGM ROTSYNC MM\n"));
}

TEST(NcWriter, LinuxcncNegatesThePaperMachinesRotaryAngles) {
  const std::string t = write(Dialect::Linuxcnc);
  EXPECT_TRUE(has(t, "G1 Y0 C-45 F9180\n"));
  EXPECT_TRUE(has(t, "M2\n%\n"));
  EXPECT_FALSE(has(t, "G43.4"));
}

TEST(NcWriter, BlocksPerHalfGiveOneBlockPerSegment) {
  auto r = write_program(reversal(10), Dialect::Fanuc, WriteOptions{});
  ASSERT_TRUE(r);
  std::size_t g1_blocks = 0;
  for (std::size_t p = r->find("\nN"); p != std::string::npos; p = r->find("\nN", p + 1)) {
    const std::size_t e = r->find('\n', p + 1);
    const std::string line = r->substr(p + 1, e - p - 1);
    if (has(line, " Y")) ++g1_blocks;
  }
  EXPECT_EQ(g1_blocks, 21u);  // the rapid to the start and 2 × 10 feed blocks
}

TEST(NcWriter, DecimalsRoundValuesAndDropTrailingZeros) {
  WriteOptions o;
  o.decimals = 3;
  testpiece::ReversalConfig t;
  t.offset_mm = 100.123456;
  auto p = testpiece::reversal_path(t, kinematics::paper_machine());
  auto r = write_program(*p, Dialect::Fanuc, o);
  ASSERT_TRUE(r);
  EXPECT_TRUE(has(*r, "X100.123 "));
}

TEST(NcWriter, RapidsAndDwellsAreWrittenAndReadBack) {
  std::vector<PathPoint> pts(4);
  for (auto& p : pts) p.rotary = std::array<double, 2>{0.0, 0.0}, p.feed_mm_s = 10.0;
  pts[1].tip = Vec3(10, 0, 0);
  pts[1].dwell_s = 0.5;
  pts[2].tip = Vec3(10, 20, 0);
  pts[2].motion = Motion::Rapid;
  pts[3].tip = Vec3(0, 20, 0);
  const Path path = *make_path(pts);
  for (Dialect d : {Dialect::Fanuc, Dialect::Siemens, Dialect::Heidenhain, Dialect::Linuxcnc}) {
    auto text = write_program(path, d, WriteOptions{});
    ASSERT_TRUE(text);
    ReadOptions ro;
    ro.rapid_rate_mm_min = 12000;
    auto prog = read_program(*text, "w.nc", ro);
    ASSERT_TRUE(prog) << prog.error().to_string() << "\n" << *text;
    ASSERT_EQ(prog->path.size(), 4u) << *text;
    EXPECT_DOUBLE_EQ(prog->path.points[1].dwell_s, 0.5) << to_string(d);
    EXPECT_EQ(prog->path.points[2].motion, Motion::Rapid) << to_string(d);
    EXPECT_DOUBLE_EQ(prog->path.points[2].feed_mm_s, 200.0) << to_string(d);
    EXPECT_EQ(prog->path.points[3].motion, Motion::Feed) << to_string(d);
    EXPECT_DOUBLE_EQ(prog->path.points[3].feed_mm_s, 10.0) << to_string(d);
    EXPECT_NEAR((prog->path.points[3].tip - Vec3(0, 20, 0)).norm(), 0.0, 1e-12);
  }
}

TEST(NcWriter, RejectsWhatItCannotWrite) {
  EXPECT_EQ(write_program(reversal(), Dialect::Auto, {}).error().code, ErrorCode::InvalidArgument);
  WriteOptions o;
  o.decimals = 2;
  EXPECT_EQ(write_program(reversal(), Dialect::Fanuc, o).error().message,
            "decimals must be an integer in [3, 9] (got 2)");
  o = WriteOptions{};
  o.work_offset = "G54";
  EXPECT_EQ(write_program(reversal(), Dialect::Heidenhain, o).error().message,
            "work_offset for heidenhain is a preset number, e.g. 1 (got 'G54')");
  std::vector<PathPoint> pts(2);
  pts[1].tip = Vec3(1, 0, 0);
  pts[1].feed_mm_s = 1;
  EXPECT_EQ(write_program(*make_path(pts), Dialect::Fanuc, {}).error().code,
            ErrorCode::InvalidArgument);
  kinematics::Machine ac = kinematics::paper_machine();
  ac.name = "ac";
  ac.rotary[0].name = 'A';
  ac.rotary[0].direction = Vec3::UnitX();
  o = WriteOptions{};
  o.machine = ac;
  EXPECT_EQ(write_program(reversal(), Dialect::Linuxcnc, o).error().code, ErrorCode::Unsupported);
}

}  // namespace
}  // namespace rotsync::nc
