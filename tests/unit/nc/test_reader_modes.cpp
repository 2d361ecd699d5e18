// The modes a post-processor writes (docs/nc-dialects.md, "Modes"): read without lenient
// reading, applied (exact stops at block ends, the program's tolerances) or named in
// Program::modes; a mode not modelled is a warning naming its line. And the text-level
// regressions of issue 27: a UTF-8 byte order mark, CR-only line ends, block numbers beyond
// an int.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "reader_helpers.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine.hpp"

namespace rotsync::nc {
namespace {

using testing::err;
using testing::ok;
using testing::read;

constexpr double k_deg = std::numbers::pi / 180.0;

/// True if a mode of the program starts with `prefix`, at `line` (0: any line).
bool has_mode(const Program& p, const std::string& prefix, int line = 0) {
  for (const auto& m : p.modes) {
    if (m.message.rfind(prefix, 0) == 0 && (line == 0 || m.where.line == line)) return true;
  }
  return false;
}

/// Number of path points marked as an exact stop, the first point left out.
int exact_stops(const Program& p) {
  int n = 0;
  for (std::size_t i = 1; i < p.path.size(); ++i) n += p.path.points[i].exact_stop ? 1 : 0;
  return n;
}

// --- issue 27: the text of the file

TEST(NcReaderText, Utf8ByteOrderMarkIsNotPartOfTheFirstLine) {
  const std::string body = "G0 X0 Y0\nG1 X10 F600\nG1 Y5\n";
  const Program plain = ok(body, Dialect::Fanuc);
  const Program bom = ok("\xEF\xBB\xBF" + body, Dialect::Fanuc);
  ASSERT_EQ(bom.path.size(), plain.path.size());
  for (std::size_t i = 0; i < plain.path.size(); ++i) {
    EXPECT_EQ(bom.path.points[i].tip, plain.path.points[i].tip);
    EXPECT_EQ(bom.path.points[i].source_line, plain.path.points[i].source_line);
  }
  // Columns on line 1 count from after the mark, as an editor shows them.
  EXPECT_EQ(err("\xEF\xBB\xBFG0 X0 Q#\n", Dialect::Fanuc), err("G0 X0 Q#\n", Dialect::Fanuc));
  // Detected as what the text says: a Heidenhain program starting with the mark.
  const Program h =
      ok("\xEF\xBB\xBF"
         "0 BEGIN PGM T MM\n1 L X+0 FMAX\n2 L X+1 F100\n3 END PGM T MM\n",
         Dialect::Auto);
  EXPECT_EQ(h.dialect, Dialect::Heidenhain);
}

TEST(NcReaderText, CrOnlyLineEndsSeparateLines) {
  const Program lf = ok("G0 X0 Y0\nG1 X10 F600\nG1 Y5\n", Dialect::Fanuc);
  for (const char* text : {"G0 X0 Y0\rG1 X10 F600\rG1 Y5\r", "G0 X0 Y0\r\nG1 X10 F600\r\nG1 Y5\r\n",
                           "G0 X0 Y0\rG1 X10 F600\r\nG1 Y5\n"}) {
    const Program p = ok(text, Dialect::Fanuc);
    EXPECT_EQ(p.lines, 3u) << text;
    ASSERT_EQ(p.path.size(), lf.path.size()) << text;
    for (std::size_t i = 0; i < lf.path.size(); ++i) {
      EXPECT_EQ(p.path.points[i].tip, lf.path.points[i].tip);
      EXPECT_EQ(p.path.points[i].source_line, lf.path.points[i].source_line);
    }
  }
  // An error on the third CR-only line names line 3.
  EXPECT_EQ(err("G0 X0\rG1 X1 F100\rG1 X2 Q#\r", Dialect::Fanuc).substr(0, 7), "t.nc:3:");
}

TEST(NcReaderText, BlockNumberBeyondAnIntIsALocatedErrorNotAWrap) {
  const std::string e = err("G0 X0\nN99999999999 G1 X1 F100\n", Dialect::Fanuc);
  EXPECT_EQ(e.substr(0, 9), "t.nc:2:1:") << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  const std::string h = err("0 BEGIN PGM T MM\n99999999999 L X+0 FMAX\n", Dialect::Heidenhain);
  EXPECT_EQ(h.substr(0, 9), "t.nc:2:1:") << h;
  // The largest int still reads, as itself.
  const Program p = ok("G0 X0\nN2147483647 G1 X1 F100\n", Dialect::Fanuc);
  EXPECT_EQ(p.path.points.back().block_number, 2147483647);
}

// --- Siemens

// A header as NX and hyperMILL posts write it for an 840D sl: every code reads without
// lenient reading and without a warning.
constexpr const char* k_siemens_header =
    "; NX post, 840D sl\n"                                         // 1
    "N10 G40 G17 G710 G94 G90 G60 G601 FNORM\n"                    // 2
    "N20 WORKPIECE(,\"\",,\"BOX\",112,0,-50,-80,-50,-50,50,50)\n"  // 3
    "N30 MSG(\"TOOL (D10) ; BALL\")\n"                             // 4
    "N40 T=\"BALL_D10\" D1\n"                                      // 5
    "N50 M6\n"                                                     // 6
    "N60 G500 D1\n"                                                // 7
    "N70 S12000 M3 M8\n"                                           // 8
    "N80 SOFT FFWON BRISK\n"                                       // 9
    "N90 TRAORI ORIWKS ORIAXES\n"                                  // 10
    "N100 STOPRE\n"                                                // 11
    "N110 G0 X0 Y0 Z50 B0 C0\n"                                    // 12
    "N120 G1 Z0 F1000\n"                                           // 13
    "N130 X10\n"                                                   // 14
    "N140 Y10\n"                                                   // 15
    "N150 CYCLE832(0.01,_ORI_FINISH,1)\n"                          // 16
    "N160 G642 COMPCAD\n"                                          // 17
    "N170 X20\n"                                                   // 18
    "N180 Y20\n"                                                   // 19
    "N190 CYCLE832()\n"                                            // 20
    "N200 TRAFOOF\n"                                               // 21
    "N210 G0 Z100\n"                                               // 22
    "N220 M30\n";                                                  // 23

TEST(NcReaderModes, SiemensPostHeaderReadsWithoutLenientAndNamesItsModes) {
  const Program p = ok(k_siemens_header, Dialect::Siemens);
  EXPECT_TRUE(p.warnings.empty()) << p.warnings.front().to_string();
  for (const auto& [code, line] : {std::pair<std::string, int>{"G60", 2},
                                   {"G601", 2},
                                   {"FNORM", 2},
                                   {"WORKPIECE", 3},
                                   {"T=\"BALL_D10\"", 5},
                                   {"SOFT", 9},
                                   {"FFWON", 9},
                                   {"BRISK", 9},
                                   {"ORIWKS", 10},
                                   {"ORIAXES", 10},
                                   {"STOPRE", 11},
                                   {"CYCLE832(0.01,_ORI_FINISH,1)", 16},
                                   {"G642", 17},
                                   {"COMPCAD", 17},
                                   {"CYCLE832()", 20}}) {
    EXPECT_TRUE(has_mode(p, code, line)) << code << " at line " << line;
  }
  // G60: the blocks before CYCLE832 end at rest; after it (G642) they blend.
  EXPECT_TRUE(testing::last_of_line(p, 13).exact_stop);
  EXPECT_TRUE(testing::last_of_line(p, 14).exact_stop);
  EXPECT_TRUE(testing::last_of_line(p, 15).exact_stop);
  EXPECT_FALSE(testing::last_of_line(p, 18).exact_stop);
  // (line 19 ends at rest before the rapid of line 22, as every rapid's start)
  // CYCLE832's tolerances are the program's, for the planned scheme.
  ASSERT_TRUE(p.tolerance_mm.has_value());
  EXPECT_DOUBLE_EQ(*p.tolerance_mm, 0.01);
  ASSERT_TRUE(p.rotary_tolerance_rad.has_value());
  EXPECT_NEAR(*p.rotary_tolerance_rad, 1.0 * k_deg, 1e-15);
}

TEST(NcReaderModes, StopreEndsTheBlockBeforeItAtRest) {
  const Program p = ok("G64\nG0 X0 Y0\nG1 X10 F600\nSTOPRE\nG1 X20\nG1 X30\n", Dialect::Siemens);
  EXPECT_TRUE(testing::last_of_line(p, 3).exact_stop);
  EXPECT_FALSE(testing::last_of_line(p, 5).exact_stop);
}

TEST(NcReaderModes, Cycle832InItsDocumentedForms) {
  struct Case {
    const char* call;
    double tol_mm;    // < 0: none (deselection)
    double otol_deg;  // < 0: none
  } cases[] = {
      {"CYCLE832(0.01,_ORI_FINISH,1)", 0.01, 1.0},
      {"CYCLE832(0.05,_FINISH,1)", 0.05, -1},
      {"CYCLE832(0.1,_ROUGH,1)", 0.1, -1},
      {"CYCLE832(0.02,_ORI_SEMIFIN,0.5)", 0.02, 0.5},
      {"CYCLE832(0.02,11,0.5)", 0.02, 0.5},
      {"CYCLE832(0.03,1,1)", 0.03, -1},
      {"CYCLE832(0.004, 4, 1)", 0.004, -1},
      {"CYCLE832(R1*2,_FINISH,1)", 0.01, -1},
      {"CYCLE832()", -1, -1},
      {"CYCLE832(0,_OFF,1)", -1, -1},
      {"CYCLE832(0.01,_OFF,1)", -1, -1},
  };
  for (const Case& c : cases) {
    const std::string text =
        std::string("R1=0.005\n") + c.call + "\nG0 X0 Y0\nG1 X10 F600\nG1 Y10\n";
    const Program p = ok(text, Dialect::Siemens);
    EXPECT_TRUE(has_mode(p, std::string(c.call).substr(0, 9), 2)) << c.call;
    EXPECT_EQ(p.tolerance_mm.has_value(), c.tol_mm >= 0) << c.call;
    if (p.tolerance_mm && c.tol_mm >= 0) EXPECT_NEAR(*p.tolerance_mm, c.tol_mm, 1e-15) << c.call;
    EXPECT_EQ(p.rotary_tolerance_rad.has_value(), c.otol_deg >= 0) << c.call;
    if (p.rotary_tolerance_rad && c.otol_deg >= 0) {
      EXPECT_NEAR(*p.rotary_tolerance_rad, c.otol_deg * k_deg, 1e-15) << c.call;
    }
    EXPECT_EQ(exact_stops(p), 0) << c.call;  // continuous path either way
  }
  // Errors name the argument.
  EXPECT_EQ(err("CYCLE832(0.01,_FAST,1)\nG0 X0\n", Dialect::Siemens).substr(0, 10), "t.nc:1:15:");
  EXPECT_EQ(err("CYCLE832(20,_FINISH,1)\nG0 X0\n", Dialect::Siemens).substr(0, 10), "t.nc:1:10:");
  EXPECT_EQ(err("CYCLE832(0.01,7,1)\nG0 X0\n", Dialect::Siemens).substr(0, 10), "t.nc:1:15:");
  EXPECT_EQ(err("CYCLE832(0.01,_FINISH,1\nG0 X0\n", Dialect::Siemens).substr(0, 9), "t.nc:1:1:");
  EXPECT_EQ(err("CYCLE832\nG0 X0\n", Dialect::Siemens).substr(0, 9), "t.nc:1:1:");
}

TEST(NcReaderModes, SiemensExactStopAndContinuousPathCodes) {
  // G60 modal: every block end; G9 once; G64 and G641..G645 end it.
  const Program g60 = ok("G60\nG0 X0 Y0\nG1 X10 F600\nG1 Y10\nG1 X0\n", Dialect::Siemens);
  EXPECT_EQ(exact_stops(g60), 3);  // the three feed blocks (the rapid's end is the start)
  for (const char* code : {"G64", "G641", "G642", "G643", "G644", "G645"}) {
    const Program p =
        ok(std::string("G60\nG0 X0 Y0\n") + code + "\nG1 X10 F600\nG1 Y10\n", Dialect::Siemens);
    EXPECT_FALSE(testing::last_of_line(p, 4).exact_stop) << code;
    EXPECT_TRUE(has_mode(p, code, 3)) << code;
  }
  const Program g9 = ok("G64\nG0 X0 Y0\nG1 X10 F600\nG9 G1 Y10\nG1 X0\n", Dialect::Siemens);
  EXPECT_FALSE(testing::last_of_line(g9, 3).exact_stop);
  EXPECT_TRUE(testing::last_of_line(g9, 4).exact_stop);
  EXPECT_FALSE(testing::last_of_line(g9, 5).exact_stop);
  // ADIS under G641, CTOL and OTOL under G642: the program's tolerances.
  const Program adis = ok("G641 ADIS=0.05\nG0 X0 Y0\nG1 X10 F600\nG1 Y10\n", Dialect::Siemens);
  ASSERT_TRUE(adis.tolerance_mm.has_value());
  EXPECT_DOUBLE_EQ(*adis.tolerance_mm, 0.05);
  const Program ctol =
      ok("CTOL=0.02 OTOL=0.3\nG642\nG0 X0 Y0\nG1 X10 F600\nG1 Y10\n", Dialect::Siemens);
  ASSERT_TRUE(ctol.tolerance_mm && ctol.rotary_tolerance_rad);
  EXPECT_DOUBLE_EQ(*ctol.tolerance_mm, 0.02);
  EXPECT_NEAR(*ctol.rotary_tolerance_rad, 0.3 * k_deg, 1e-15);
  // G642 without a tolerance set: none of the program's (the machine data's).
  const Program g642 = ok("G642\nG0 X0 Y0\nG1 X10 F600\n", Dialect::Siemens);
  EXPECT_FALSE(g642.tolerance_mm.has_value());
  // Under G60 the tolerance is not in force.
  const Program stopped =
      ok("CYCLE832(0.01,_FINISH,1)\nG60\nG0 X0 Y0\nG1 X10 F600\n", Dialect::Siemens);
  EXPECT_FALSE(stopped.tolerance_mm.has_value());
  EXPECT_EQ(err("ADIS=-1\nG0 X0\n", Dialect::Siemens).substr(0, 9), "t.nc:1:1:");
  EXPECT_EQ(err("G0 X0\nCTOL=11\n", Dialect::Siemens).substr(0, 9), "t.nc:2:1:");
}

TEST(NcReaderModes, ModesNotModelledAreWarningsNamingTheLine) {
  const Program p = ok("G0 X0 Y0\nFLIN\nG1 X10 F600\nFCUB ORIVECT\nG602\nG603\n", Dialect::Siemens);
  ASSERT_EQ(p.warnings.size(), 5u);
  const int lines[] = {2, 4, 4, 5, 6};
  const char* words[] = {"FLIN", "FCUB", "ORIVECT", "G602", "G603"};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(p.warnings[k].where.line, lines[k]);
    EXPECT_EQ(p.warnings[k].message.rfind(words[k], 0), 0u) << p.warnings[k].message;
  }
}

TEST(NcReaderModes, SeveralTolerancesTheSmallestWithAWarning) {
  const Program p =
      ok("CYCLE832(0.1,_ROUGH,1)\nG0 X0 Y0\nG1 X10 F600\nCYCLE832(0.01,_FINISH,1)\n"
         "G1 Y10\n",
         Dialect::Siemens);
  ASSERT_TRUE(p.tolerance_mm.has_value());
  EXPECT_DOUBLE_EQ(*p.tolerance_mm, 0.01);
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_EQ(p.warnings[0].where.line, 3);  // the larger one's feed move
}

TEST(NcReaderModes, SiemensToolNamesAndNumbers) {
  const Program p = ok("T=\"BALL_D10\" D1\nT=5\nT7\nG0 X0\nG1 X1 F100\n", Dialect::Siemens);
  EXPECT_TRUE(has_mode(p, "T=\"BALL_D10\"", 1));
  EXPECT_TRUE(has_mode(p, "T5", 2));
  EXPECT_TRUE(has_mode(p, "T7", 3));
  EXPECT_EQ(err("T=\"BALL_D10 D1\nG0 X0\n", Dialect::Siemens).substr(0, 9), "t.nc:1:3:");
}

// --- Fanuc, Heidenhain, LinuxCNC

TEST(NcReaderModes, FanucLookAheadExactStopAndTool) {
  const Program p =
      ok("G05.1 Q1 R5\nG08 P1\nT1 M6\nG61\nG0 X0 Y0\nG1 X10 F600\nG64\nG1 Y10\nG1 X0\n"
         "G05.1 Q0\n",
         Dialect::Fanuc);
  EXPECT_TRUE(has_mode(p, "G5.1 Q1 R5: AI contour control on", 1));
  EXPECT_TRUE(has_mode(p, "G8 P1: look-ahead on", 2));
  EXPECT_TRUE(has_mode(p, "T1", 3));
  EXPECT_TRUE(has_mode(p, "G61: exact stop", 4));
  EXPECT_TRUE(has_mode(p, "G5.1 Q0: AI contour control off", 10));
  EXPECT_TRUE(testing::last_of_line(p, 6).exact_stop);
  EXPECT_FALSE(testing::last_of_line(p, 8).exact_stop);
  EXPECT_FALSE(p.tolerance_mm.has_value());  // Fanuc programs set none
}

TEST(NcReaderModes, HeidenhainCycle32AndToolCall) {
  const Program p =
      ok("0 BEGIN PGM T MM\n"
         "1 TOOL CALL 5 Z S12000 F1500 DL+0 DR+0\n"
         "2 CYCL DEF 32.0 TOLERANCE\n"
         "3 CYCL DEF 32.1 T0.02\n"
         "4 CYCL DEF 32.2 HSC-MODE:0 TA0.5\n"
         "5 L X+0 Y+0 R0 FMAX\n"
         "6 L X+10 R0\n"  // no F: the TOOL CALL's
         "7 END PGM T MM\n",
         Dialect::Heidenhain);
  EXPECT_TRUE(p.warnings.empty());
  EXPECT_TRUE(has_mode(p, "TOOL CALL 5 Z S12000 F1500", 2));
  EXPECT_DOUBLE_EQ(testing::last_of_line(p, 7).feed_mm_s, 1500.0 / 60.0);  // block 6
  ASSERT_TRUE(p.tolerance_mm && p.rotary_tolerance_rad);
  EXPECT_DOUBLE_EQ(*p.tolerance_mm, 0.02);
  EXPECT_NEAR(*p.rotary_tolerance_rad, 0.5 * k_deg, 1e-15);
  // A tool length delta is not applied: a warning.
  const Program dl =
      ok("0 BEGIN PGM T MM\n1 TOOL CALL 5 Z S12000 DL+0.2\n2 L X+0 FMAX\n3 L X+1 F100\n",
         Dialect::Heidenhain);
  ASSERT_EQ(dl.warnings.size(), 1u);
  EXPECT_EQ(dl.warnings[0].where.line, 2);
  EXPECT_EQ(err("0 BEGIN PGM T MM\n1 TOOL CALL 5 Z FX\n", Dialect::Heidenhain).substr(0, 7),
            "t.nc:2:");
}

TEST(NcReaderModes, HeidenhainM140RetractsAlongTheToolAxis) {
  // MB 10 with the table tilted: 10 mm along the tool vector of the point reached.
  const Program p =
      ok("0 BEGIN PGM T MM\n1 FUNCTION TCPM F TCP AXIS POS PATHCTRL AXIS\n"
         "2 L X+10 Y+5 Z+2 B-20 C+30 R0 FMAX\n3 M140 MB 10\n4 END PGM T MM\n",
         Dialect::Heidenhain);
  const PathPoint& a = p.path.points.front();
  const PathPoint& e = p.path.points.back();
  EXPECT_NEAR((e.tip - a.tip).norm(), 10.0, 1e-9);
  EXPECT_NEAR((e.tip - a.tip).normalized().dot(a.orientation), 1.0, 1e-12);
  EXPECT_TRUE(has_mode(p, "M140 MB 10: retraction by 10 mm", 4));
  // MB MAX at B0 on a machine with travel limits: machine Z to its upper limit, the point
  // M91 Z<max> reaches.
  ReadOptions o;
  o.dialect = Dialect::Heidenhain;
  o.machine = *kinematics::builtin_machine("paper-bc");
  const double z_max = o.machine.linear[2].max_mm;
  auto mx = read_program(
      "0 BEGIN PGM T MM\n1 L X+10 Y+5 Z+2 B+0 C+0 R0 FMAX\n2 M140 MB MAX\n"
      "3 END PGM T MM\n",
      "t.h", o);
  auto m91 = read_program(fmt::format("0 BEGIN PGM T MM\n1 L X+10 Y+5 Z+2 B+0 C+0 R0 FMAX\n"
                                      "2 L Z+{} R0 FMAX M91\n3 END PGM T MM\n",
                                      z_max),
                          "t.h", o);
  ASSERT_TRUE(mx && m91) << (mx ? m91.error().to_string() : mx.error().to_string());
  testing::expect_near(mx->path.points.back().tip, m91->path.points.back().tip, 1e-6);
  // Without travel limits MAX has no end: a located error.
  EXPECT_EQ(
      err("0 BEGIN PGM T MM\n1 L X+0 FMAX\n2 M140 MB MAX\n", Dialect::Heidenhain).substr(0, 9),
      "t.nc:3:3:");
  EXPECT_EQ(err("0 BEGIN PGM T MM\n1 L X+0 FMAX\n2 M140\n", Dialect::Heidenhain).substr(0, 9),
            "t.nc:3:3:");
  EXPECT_EQ(
      err("0 BEGIN PGM T MM\n1 L X+0 FMAX\n2 M140 MB -5\n", Dialect::Heidenhain).substr(0, 10),
      "t.nc:3:11:");
}

TEST(NcReaderModes, LinuxcncPathControl) {
  const Program p = ok("G64 P0.01 Q0.005\nG0 X0 Y0\nG1 X10 F600\nG1 Y10\nM2\n", Dialect::Linuxcnc);
  EXPECT_TRUE(has_mode(p, "G64 P0.01 Q0.005", 1));
  ASSERT_TRUE(p.tolerance_mm.has_value());
  EXPECT_DOUBLE_EQ(*p.tolerance_mm, 0.01);
  EXPECT_EQ(exact_stops(p), 0);  // the rapid's end is the start
  // G61 exact path: tolerance 0, no stop; G61.1 exact stop.
  const Program g61 = ok("G61\nG0 X0 Y0\nG1 X10 F600\nG1 Y10\nM2\n", Dialect::Linuxcnc);
  ASSERT_TRUE(g61.tolerance_mm.has_value());
  EXPECT_DOUBLE_EQ(*g61.tolerance_mm, 0.0);
  EXPECT_FALSE(testing::last_of_line(g61, 3).exact_stop);
  const Program g611 = ok("G61.1\nG0 X0 Y0\nG1 X10 F600\nG1 Y10\nM2\n", Dialect::Linuxcnc);
  EXPECT_TRUE(testing::last_of_line(g611, 3).exact_stop);
  EXPECT_TRUE(has_mode(g611, "G61.1: exact stop", 1));
}

}  // namespace
}  // namespace rotsync::nc

namespace rotsync::nc {
namespace {

TEST(NcReaderModes, EveryWorkOffsetReadsTheProgramAsTheWcs) {
  // G54-G59, G54.1, G59.1-G59.3 leave the path as programmed (its coordinates are the WCS);
  // two in one block are one modal group twice; a code beside them (G54.2) is unknown.
  const std::string body = "G1 X10 Y5 F600\nG1 Z-2\n";
  const Program plain = testing::ok("G0 X0 Y0 Z0\n" + body, Dialect::Fanuc);
  for (const char* g :
       {"G54", "G54.1", "G55", "G56", "G57", "G58", "G59", "G59.1", "G59.2", "G59.3"}) {
    const Program p = testing::ok(std::string(g) + " G0 X0 Y0 Z0\n" + body, Dialect::Fanuc);
    ASSERT_EQ(p.path.size(), plain.path.size()) << g;
    for (std::size_t i = 0; i < p.path.size(); ++i) {
      EXPECT_EQ(p.path.points[i].tip, plain.path.points[i].tip) << g;
    }
  }
  EXPECT_NE(testing::err("G54 G55 G0 X0\n", Dialect::Fanuc).find("work offset"), std::string::npos);
  EXPECT_NE(testing::err("G54.2 G0 X0\n", Dialect::Fanuc).find("G54.2"), std::string::npos);
}

}  // namespace
}  // namespace rotsync::nc
