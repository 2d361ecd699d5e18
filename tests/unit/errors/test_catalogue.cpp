// The error catalogue (docs/errors.md): every entry fed through the CLI binary. Each test
// asserts the exit status, the one located line on stderr (FILE:LINE:COLUMN where it
// applies) and that no output file exists afterwards; the legal cases assert a correct
// result instead (computed here from the geometry, not by the code under test).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test.hpp"

namespace fs = std::filesystem;

namespace {

using rotsync::test::CliRun;
using rotsync::test::slurp;

/// A scratch directory per test: inputs are written there and the CLI runs in it, so that
/// messages name files as given (relative).
class Catalogue : public ::testing::Test {
 protected:
  void write(const std::string& name, const std::string& text) { dir_.write(name, text); }

  CliRun run(const std::string& args) { return rotsync::test::run_cli(args, dir_.path()); }

  int files_in(const std::string& out) const { return rotsync::test::files_in(dir_ / out); }

  /// Run `args` (which writes to directory `out`), expect `status`, one line on stderr that
  /// starts with `prefix` and contains `text`, and no file written under `out`.
  void expect_error(const std::string& args, int status, const std::string& prefix,
                    const std::string& text, const std::string& out = "out") {
    ASSERT_FALSE(text.empty()) << "expect_error needs the message's text";
    const CliRun r = run(args);
    EXPECT_EQ(r.status, status) << args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << "stderr: " << r.err << "\nexpected prefix: " << prefix;
    EXPECT_NE(r.err.find(text), std::string::npos) << "stderr: " << r.err << "\nexpected: " << text;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
    // No printed NaN or infinity: only quoted input ('nan') may contain the words.
    for (const char* w : {"nan", "inf"}) {
      for (auto p = r.err.find(w); p != std::string::npos; p = r.err.find(w, p + 1)) {
        EXPECT_TRUE(p > 0 && r.err[p - 1] == '\'') << "unquoted " << w << ": " << r.err;
      }
    }
    EXPECT_EQ(files_in(out), 0) << "output written despite the error";
  }

  const rotsync::test::TempDir dir_ = ROTSYNC_TEST_DIR();
};

constexpr const char* k_sim = "simulate --scheme mcs --out out ";
constexpr const char* k_log_header = "t,X,Y,Z,B,C,line\n";
constexpr const char* k_analyze = "analyze --preset linuxcnc --polyline '0,0,0;10,0,0' --out out ";

// --- Empty files ------------------------------------------------------------------------

TEST_F(Catalogue, EmptyProgramIsAnErrorAtLine1) {
  write("empty.nc", "");
  expect_error(std::string(k_sim) + "empty.nc", 2, "empty.nc:1: error: ", "empty file");
}

TEST_F(Catalogue, EmptyLogIsAnErrorAtLine1) {
  write("empty.csv", "");
  expect_error(std::string(k_analyze) + "empty.csv", 2, "empty.csv:1: error: ", "the log is empty");
}

TEST_F(Catalogue, EmptyScanIsAnErrorAtLine1) {
  write("empty.txt", "");
  expect_error("surface empty.txt --out out", 2, "empty.txt:1: error: ", "the scan is empty");
}

TEST_F(Catalogue, EmptyMachineFileNamesTheMissingKey) {
  write("empty.toml", "");
  expect_error(std::string(k_sim) + "--machine ./empty.toml p.nc", 2,
               "./empty.toml:", "key 'name': missing");
}

// --- Binary data ------------------------------------------------------------------------

TEST_F(Catalogue, BinaryProgramNamesTheByteEscaped) {
  write("bin.nc", std::string("\x7f"
                              "ELF\x02\x01\x01\x00\x00",
                              9));
  expect_error(std::string(k_sim) + "bin.nc", 2,
               "bin.nc:1:1: error: ", "unexpected character '\\x7F'");
}

TEST_F(Catalogue, BinaryLogIsRejectedWithoutRawBytesOnTheTerminal) {
  write("bin.csv", std::string("\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDR", 16));
  const CliRun r = run(std::string(k_analyze) + "bin.csv");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.rfind("bin.csv:", 0), 0u) << r.err;
  for (char c : r.err) EXPECT_TRUE(c == '\n' || static_cast<unsigned char>(c) >= 0x20) << r.err;
  EXPECT_EQ(files_in("out"), 0);
}

// --- Very long lines --------------------------------------------------------------------

TEST_F(Catalogue, VeryLongCommentLineIsLegal) {
  // A 1 MB comment line between two moves: read as any other comment.
  write("long.nc", "G0 X0 Y0 Z0\n(" + std::string(1 << 20, 'c') + ")\nG1 X30 Y40 F600\nM30\n");
  const CliRun r = run(std::string(k_sim) + "long.nc");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "out" / "summary.json"));
  EXPECT_NEAR(j[0]["path_length_mm"].get<double>(), 50.0, 1e-12);  // 3-4-5 triangle
  EXPECT_EQ(j[0]["lines"].get<int>(), 4);
}

TEST_F(Catalogue, VeryLongNumberIsOutOfRange) {
  write("longnum.nc", "G0 X0\nG1 X" + std::string(100000, '9') + " F600\n");
  expect_error(std::string(k_sim) + "longnum.nc", 2,
               "longnum.nc:2:4: error: ", "word 'X' needs a number");
}

TEST_F(Catalogue, VeryLongLogLineReportsTheExtraField) {
  std::string row = "0.001,1,0,0,0,0,1";
  for (int i = 0; i < 100000; ++i) row += ",0";
  write("long.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n" + row + "\n");
  expect_error(std::string(k_analyze) + "long.csv", 2, "long.csv:3:19: error: ", "extra field");
}

// --- Numbers out of range ---------------------------------------------------------------

TEST_F(Catalogue, ExponentInProgramIsNamed) {
  write("e.nc", "G0 X0\nG1 X1e400 F600\n");
  expect_error(std::string(k_sim) + "e.nc", 2, "e.nc:2:4: error: ", "exponent notation ('1e400')");
}

TEST_F(Catalogue, LargeProgramValueIsOutOfRange) {
  write("big.nc", "G0 X0\nG1 X1 F6000000000000\n");
  expect_error(std::string(k_sim) + "big.nc", 2,
               "big.nc:2:7: error: ", "word 'F': number out of range");
}

TEST_F(Catalogue, LogValueOutOfRangeIsNotANumber) {
  write("big.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,1e400,0,0,0,0,1\n");
  expect_error(std::string(k_analyze) + "big.csv", 2,
               "big.csv:3:7: error: ", "'1e400' is not a number (column 'X')");
}

TEST_F(Catalogue, LogValueBeyondTheLimitIsOutOfRange) {
  write("far.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,1e300,0,0,0,0,1\n");
  expect_error(std::string(k_analyze) + "far.csv", 2, "far.csv:3:7: error: ",
               "'1e300' is out of range (column 'X': |value| <= 1e+09 mm after its unit");
}

TEST_F(Catalogue, MachineFileValueOutOfRangeIsNamed) {
  write("m.toml", "name = \"m\"\ntype = \"table-table\"\ntool_length_mm = 1e400\n");
  expect_error(std::string(k_sim) + "--machine ./m.toml p.nc", 2,
               "./m.toml:3:23: error: ", "'1e400' could not be interpreted as a value");
}

// --- NaN and infinity words -------------------------------------------------------------

TEST_F(Catalogue, NanWordInProgramNeedsANumber) {
  write("n.nc", "G0 X0\nG1 Xnan F600\n");
  expect_error(std::string(k_sim) + "n.nc", 2, "n.nc:2:4: error: ", "word 'X' needs a number");
}

TEST_F(Catalogue, InfWordInProgramIsAnErrorEvenWhenLenient) {
  write("i.nc", "G0 X0\nG1 X1 Finf\n");
  expect_error(std::string(k_sim) + "--lenient i.nc", 2,
               "i.nc:2:7: error: ", "word 'F' needs a number");
}

TEST_F(Catalogue, NanInLogIsNotANumber) {
  write("n.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,0,nan,0,0,0,1\n");
  expect_error(std::string(k_analyze) + "n.csv", 2,
               "n.csv:3:9: error: ", "'nan' is not a number (column 'Y')");
}

TEST_F(Catalogue, NanInMachineFileMustBeFinite) {
  write("m.toml", "name = \"m\"\ntype = \"table-table\"\ntool_length_mm = nan\n");
  expect_error(std::string(k_sim) + "--machine ./m.toml p.nc", 2, "./m.toml:3:", "must be finite");
}

TEST_F(Catalogue, TextInScanIsNotANumber) {
  // (inf and NaN are no reading: dropped and counted, docs/measured-data.md)
  write("i.txt", "0 0 0\n1 0 abc\n2 0 0\n");
  expect_error("surface i.txt --out out", 2, "i.txt:2:5: error: ", "'abc' is not a number");
}

// --- Unterminated comments --------------------------------------------------------------

TEST_F(Catalogue, UnterminatedCommentIsLocatedAtItsParenthesis) {
  write("c.nc", "G0 X0\nG1 X1 F600 (no end\n");
  expect_error(std::string(k_sim) + "c.nc", 2, "c.nc:2:12: error: ", "comment '(' is not closed");
}

TEST_F(Catalogue, UnterminatedTomlStringIsLocated) {
  write("m.toml", "name = \"m\ntype = \"table-table\"\n");
  // Column 10: the line break inside the string that is not closed on line 1.
  expect_error(std::string(k_sim) + "--machine ./m.toml p.nc", 2,
               "./m.toml:1:10: error: ", "unescaped control characters");
}

// --- A word twice, conflicting modal codes ----------------------------------------------

TEST_F(Catalogue, WordGivenTwiceNamesBothColumns) {
  write("w.nc", "G0 X0\nG1 X1 X2 F600\n");
  expect_error(std::string(k_sim) + "w.nc", 2,
               "w.nc:2:7: error: ", "word 'X' appears twice in the block (first at column 4)");
}

TEST_F(Catalogue, TwoMotionCodesInOneBlock) {
  write("m.nc", "G0 X0\nG0 G1 X1 F600\n");
  expect_error(std::string(k_sim) + "m.nc", 2, "m.nc:2:4: error: ", "two motion codes");
}

TEST_F(Catalogue, AbsoluteAndIncrementalInOneBlock) {
  write("m.nc", "G0 X0\nG90 G91 G1 X1 F600\n");
  expect_error(std::string(k_sim) + "m.nc", 2, "m.nc:2:5: error: ",
               "G90 and G91 in one block: two codes of the distance mode group");
}

TEST_F(Catalogue, InchAndMetricInOneBlock) {
  write("m.nc", "G20 G21 G0 X0\nG1 X1 F600\n");
  expect_error(std::string(k_sim) + "m.nc", 2, "m.nc:1:5: error: ", "G20 and G21 in one block");
}

// --- Unknown words, missing values ------------------------------------------------------

TEST_F(Catalogue, UnknownWordSuggestsLenient) {
  write("u.nc", "G0 X0\nG1 X1 E5 F600\n");
  expect_error(std::string(k_sim) + "u.nc", 2,
               "u.nc:2:7: error: ", "unknown word 'E' (--lenient ignores it)");
}

TEST_F(Catalogue, UnknownGCode) {
  write("u.nc", "G0 X0\nG1 G98 X1 F600\n");
  expect_error(std::string(k_sim) + "u.nc", 2, "u.nc:2:4: error: ", "unknown G code 'G98'");
}

TEST_F(Catalogue, UnknownMachineKeyListsTheAllowedKeys) {
  write("m.toml", "name = \"m\"\ntype = \"table-table\"\ntool_lenght_mm = 3\n");
  expect_error(std::string(k_sim) + "--machine ./m.toml p.nc", 2,
               "./m.toml:3:", "key 'tool_lenght_mm': unknown key (allowed here:");
}

TEST_F(Catalogue, MissingValueOfAWord) {
  write("v.nc", "G0 X0\nG1 X F600\n");
  expect_error(std::string(k_sim) + "v.nc", 2, "v.nc:2:4: error: ", "word 'X' needs a number");
}

TEST_F(Catalogue, MissingValueInLog) {
  write("v.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,,0,0,0,0,1\n");
  expect_error(std::string(k_analyze) + "v.csv", 2,
               "v.csv:3:7: error: ", "missing value (column 'X')");
}

TEST_F(Catalogue, MissingFeedBeforeTheFirstFeedMove) {
  write("f.nc", "G0 X0\nG1 X1\n");
  expect_error(std::string(k_sim) + "f.nc", 2, "f.nc:2:1: error: ", "feed move without a feed");
}

// --- Zero-length moves (legal) ----------------------------------------------------------

TEST_F(Catalogue, ZeroLengthMovesAreLegalAndChangeNothing) {
  // The same path with repeated end points (zero-length blocks, also a rotary-free repeat
  // under TCP) must give the summary of the path without them: the path length is 10 + 10
  // mm, and the contour error is the same.
  write("a.nc", "G0 X0 Y0 Z0\nG1 X10 F600\nY10\nM30\n");
  write("b.nc", "G0 X0 Y0 Z0\nG1 X10 F600\nX10\nG1 X10 Y0 Z0\nY10\nY10\nM30\n");
  const CliRun ra = run("simulate --scheme mcs --out oa a.nc");
  const CliRun rb = run("simulate --scheme mcs --out ob b.nc");
  ASSERT_EQ(ra.status, 0) << ra.err;
  ASSERT_EQ(rb.status, 0) << rb.err;
  const auto ja = nlohmann::json::parse(slurp(dir_ / "oa" / "summary.json"));
  const auto jb = nlohmann::json::parse(slurp(dir_ / "ob" / "summary.json"));
  EXPECT_NEAR(jb[0]["path_length_mm"].get<double>(), 20.0, 1e-12);
  const double ea = ja[0]["max_abs_contour_error_mm"].get<double>();
  const double eb = jb[0]["max_abs_contour_error_mm"].get<double>();
  EXPECT_TRUE(std::isfinite(eb));
  EXPECT_NEAR(eb, ea, 1e-9);
  EXPECT_NEAR(jb[0]["motion_time_s"].get<double>(), ja[0]["motion_time_s"].get<double>(), 1e-9);
  EXPECT_EQ(slurp(dir_ / "ob" / "simulate_b_mcs.csv").find("nan"), std::string::npos);
}

TEST_F(Catalogue, ZeroLengthLogSegmentIsLegal) {
  // A polyline with a repeated point and a log standing on it: error 0 (the tip is on it).
  write("z.csv",
        std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,0,0,0,0,0,1\n0.002,5,0,0,0,0,1\n");
  const CliRun r = run("analyze --preset linuxcnc --polyline '0,0,0;0,0,0;10,0,0' --out out z.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(slurp(dir_ / "out" / "summary.json"));
  EXPECT_NEAR(j[0]["max_abs_contour_error_mm"].get<double>(), 0.0, 1e-12);
}

// --- Unreachable poses ------------------------------------------------------------------

TEST_F(Catalogue, RotaryWordBeyondTheTravelNamesTheAxis) {
  // The AC table machine's A axis travels [-120, 30] deg.
  write("t.nc", "G0 X0 Y0 Z0 A0 C0\nG1 X1 A45 F600\nM30\n");
  expect_error("simulate --machine ac-table --scheme mcs --out out t.nc", 3,
               "t.nc:2:7: error: ", "A = 45.000 deg beyond its travel [-120, 30] deg");
}

TEST_F(Catalogue, ToolVectorTheMachineCannotReachIsLocated) {
  // The AC table machine tilts A within [-120, 30] deg: the tool vector (0, 1, 0), 90 deg
  // about -X, needs A = +90 or -90 deg with C turned; A = -90 is reachable, so ask for a
  // vector beyond both: (0, 0, -1) pointing up from under the table (A = 180 deg).
  write("v.nc", "G43.5 H1\nG0 X0 Y0 Z0 I0 J0 K1\nG1 X1 I0 J0 K-1 F600\nM30\n");
  expect_error("simulate --machine ac-table --scheme wcs --out out v.nc", 3, "v.nc:3:7: error: ",
               "tool vector (0, 0, -1) is not reachable on machine 'ac-table'");
}

// --- Filter times shorter than the cycle ------------------------------------------------

TEST_F(Catalogue, FilterShorterThanTheCycleNamesBothOptions) {
  expect_error("reversal --fir 0.0005 --cycle 0.001 --out out", 2,
               "rotsync: error: --fir: ", "shorter than the cycle");
}

TEST_F(Catalogue, CycleOutOfRangeNamesItsRange) {
  expect_error("reversal --cycle 0.5 --out out", 2, "rotsync: error: --cycle ", "[1e-06, 0.1]");
}

TEST_F(Catalogue, NonNumericOptionNamesTheAllowedRange) {
  expect_error("reversal --fir 1e400 --out out", 2,
               "rotsync: error: --fir: '1e400' is not a number", "allowed");
}

// --- Runs too long to be useful ----------------------------------------------------------

TEST_F(Catalogue, TinyFeedIsRefusedBeforeTheRunNamingMaxCycles) {
  // 183.6 mm at 0.001 mm/min: 1.1e7 s, 1.1e10 cycles at 1 ms (limit 1e8).
  expect_error("reversal --feed 0.001 --out out", 2, "rotsync: error: the run needs 1.1e+10 cycles",
               "--max-cycles 1e+08");
  EXPECT_FALSE(fs::exists(dir_ / "out"));  // the directory it created is gone again
}

TEST_F(Catalogue, LongDwellIsRefusedBeforeTheRunNamingMaxCycles) {
  // G4 P1000000000 (P in ms): 1e6 s of dwell = 1e9 cycles at 1 ms (limit 1e8).
  write("dwell.nc", "G0 X0 Y0 Z0\nG1 X10 F600\nG4 P1000000000\nG1 X20\nM30\n");
  expect_error(std::string(k_sim) + "dwell.nc", 2, "rotsync: error: the run needs 1e+09 cycles",
               "--max-cycles 1e+08");
}

TEST_F(Catalogue, RaisedMaxCyclesLetsALongRunThrough) {
  // 1 mm at 0.05 mm/min: 1200 s = 1.2e6 cycles; refused at 1e6, run at 2e6.
  write("slowish.nc", "G0 X0 Y0 Z0\nG1 X1 F0.05\nM30\n");
  expect_error(std::string(k_sim) + "slowish.nc --max-cycles 1e6", 2,
               "rotsync: error: the run needs 1.2e+06 cycles", "--max-cycles 1e+06");
  const CliRun r = run(std::string(k_sim) + "slowish.nc --max-cycles 2e6");
  EXPECT_EQ(r.status, 0) << r.err;
}

// --- CSV rows with missing or extra columns, non-monotonic time -------------------------

TEST_F(Catalogue, LogRowWithAMissingColumnPointsAtTheEndOfTheLine) {
  write("m.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,1,0,0,0\n");
  expect_error(std::string(k_analyze) + "m.csv", 2,
               "m.csv:3:14: error: ", "5 fields, expected 7 (missing field)");
}

TEST_F(Catalogue, LogRowWithAnExtraColumnPointsAtIt) {
  write("x.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,1,0,0,0,0,1,9\n");
  expect_error(std::string(k_analyze) + "x.csv", 2,
               "x.csv:3:19: error: ", "8 fields, expected 7 (extra field)");
}

TEST_F(Catalogue, LogMissingAMappedColumnListsTheHeader) {
  write("h.csv", "t,X,Y,Z,B,line\n0,0,0,0,0,1\n");
  expect_error(std::string(k_analyze) + "h.csv", 2,
               "h.csv:1:1: error: ", "missing column 'C' (header has: t X Y Z B line)");
}

TEST_F(Catalogue, ScanRowWithMissingColumn) {
  write("s.txt", "0 0 0\n1 0\n2 0 0\n");
  expect_error("surface s.txt --out out", 2, "s.txt:2:4: error: ", "2 fields, expected 3");
}

TEST_F(Catalogue, NonMonotonicTimeNamesBothLines) {
  write("t.csv",
        std::string(k_log_header) + "0,0,0,0,0,0,1\n0.002,1,0,0,0,0,1\n0.001,2,0,0,0,0,1\n");
  expect_error(std::string(k_analyze) + "t.csv", 2,
               "t.csv:4:1: error: ", "does not increase (line 3 has 0.002 s)");
}

TEST_F(Catalogue, RepeatedTimeIsNonMonotonic) {
  write("t.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0,1,0,0,0,0,1\n");
  expect_error(std::string(k_analyze) + "t.csv", 2, "t.csv:3:1: error: ", "does not increase");
}

// --- I/O --------------------------------------------------------------------------------

TEST_F(Catalogue, MissingInputFileIsAnIoError) {
  expect_error(std::string(k_sim) + "nope.nc", 2, "rotsync: error: ", "cannot read 'nope.nc'");
}

TEST_F(Catalogue, UnwritableOutputDirectoryIsAnIoError) {
  write("a.nc", "G0 X0\nG1 X1 F600\n");
  write("file", "x");
  const CliRun r = run("simulate --out file/sub a.nc");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

TEST_F(Catalogue, UsageErrorsExitWith1) {
  const CliRun r = run("simulate --no-such-option a.nc");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos) << r.err;
}

// --- Interrupted runs ------------------------------------------------------------------

TEST_F(Catalogue, InterruptedSimulateLeavesNoPartialFiles) {
  // 300 mm at 3 mm/min: 6e6 cycles, several seconds; SIGTERM arrives while the series are
  // being written (their temporaries exist) and must leave nothing behind.
  write("slow.nc", "G0 X0 Y0 Z0\nG1 X300 F3\nM30\n");
  const int st = rotsync::test::run_shell("cd " + rotsync::test::shell_quote(dir_.str()) +
                                          " && timeout -s TERM 0.5 " + rotsync::test::cli() +
                                          " simulate --out out slow.nc >/dev/null 2>&1");
  ASSERT_EQ(st, 124) << "the run finished before the signal: make it longer";
  if (fs::exists(dir_ / "out")) {
    for (const auto& e : fs::directory_iterator(dir_ / "out"))
      ADD_FAILURE() << "left behind: " << e.path();
  }
}

TEST_F(Catalogue, InterruptedAnalyzeWithSimulationLeavesNoPartialFiles) {
  // The log is short; the simulation of the test beside it (1000 mm at 10 mm/min) is long.
  write("l.csv", std::string(k_log_header) + "0,0,0,0,0,0,1\n0.001,0,0,0,0,0,1\n");
  const int st =
      rotsync::test::run_shell("cd " + rotsync::test::shell_quote(dir_.str()) +
                               " && timeout -s TERM 0.5 " + rotsync::test::cli() +
                               " analyze --preset linuxcnc --test reversal --feed 10 --length 1000 "
                               "--simulate both --out out l.csv >/dev/null 2>&1");
  ASSERT_EQ(st, 124) << "the run finished before the signal: make it longer";
  if (fs::exists(dir_ / "out")) {
    for (const auto& e : fs::directory_iterator(dir_ / "out"))
      ADD_FAILURE() << "left behind: " << e.path();
  }
}

}  // namespace
