// Every numeric option of every command is typed: a value that is not a finite number is
// refused by the option's own check (CLI11), with exit 2 and one line naming the flag, before
// anything runs or is written. The options are read from each command's --help (their
// metavars), so a new option is covered without editing this test.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_test.hpp"

namespace {

using rotsync::test::run_cli;

/// Metavars of options whose values are numbers (one or a comma-separated list).
const std::set<std::string> k_numeric = {"MM", "MM/MIN", "S", "DEG", "N", "RPM", "X", "MM/MM"};

/// LIST options whose items are numbers (other LIST options take names or specs).
const std::set<std::string> k_numeric_lists = {
    "--fir",    "--feed",  "--omega",      "--x0",          "--step",
    "--before", "--after", "--fir-scales", "--tilt-before", "--tilt-after"};

struct Opt {
  std::string flag, metavar;
};

/// The options of `rotsync CMD --help` with a numeric metavar.
std::vector<Opt> numeric_options(const std::string& help) {
  std::vector<Opt> out;
  // "  --feed MM/MIN=9180 ...   help", "  --pitch,--dx MM   help", "  -o,--output FILE ..."
  const std::regex line(R"(^\s+(?:-\w,)?(--[\w-]+)(?:,--[\w-]+)?\s+([A-Z/|]+)(?:=\S*)?(?:\s|$))");
  std::istringstream in(help);
  for (std::string l; std::getline(in, l);) {
    std::smatch m;
    if (!std::regex_search(l, m, line)) continue;
    const std::string flag = m[1], meta = m[2];
    if (k_numeric.count(meta) > 0 || (meta == "LIST" && k_numeric_lists.count(flag) > 0)) {
      out.push_back({flag, meta});
    }
  }
  return out;
}

TEST(CliTypedOptions, ABadNumberInEveryNumericOptionIsExitTwoNamingTheFlag) {
  const rotsync::test::TempDir dir("cli_typed");
  // Each command with what it needs besides the option (nothing runs: the value is refused
  // while the command line is parsed).
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"reversal", ""},
      {"singularity", ""},
      {"sweep", ""},
      {"tradeoff", ""},
      {"simulate", "p.nc"},
      {"analyze", "log.csv"},
      {"surface", "scan.txt"},
      {"identify", ""},
      {"generate reversal", "--dialect fanuc"},
      {"generate singularity", "--dialect fanuc"},
  };
  std::size_t checked = 0;
  for (const auto& [cmd, args] : commands) {
    const auto help = run_cli(cmd + " --help");
    ASSERT_EQ(help.status, 0) << cmd;
    const auto opts = numeric_options(help.out);
    EXPECT_GE(opts.size(), 2U) << cmd << ": numeric options not found in\n" << help.out;
    for (const auto& o : opts) {
      // One bad value per option, in turn: not a number, not finite, beyond a double.
      static const char* const k_bad[] = {"abc", "nan", "1e400"};
      {
        const char* bad = k_bad[checked % 3];
        const std::string out = cmd.rfind("generate", 0) == 0 ? " -o " : " --out ";
        const std::string line = cmd + " " + args + " " + o.flag + " " + bad + out + dir.str("out");
        SCOPED_TRACE(line);
        const auto r = run_cli(line, dir.path());
        EXPECT_EQ(r.status, 2) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find(o.flag), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(bad), std::string::npos) << "quotes the value: " << r.err;
        EXPECT_FALSE(rotsync::test::files_in(dir.path() / "out") > 0);
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 60U);  // the commands have about 80 numeric options between them
}

TEST(CliTypedOptions, WholeNumbersAcceptExponentsAndRefuseFractions) {
  // --blocks is an int: "1e1" is 10 blocks (as the library's whole-number rule), 2.5 is not.
  const rotsync::test::TempDir dir("cli_whole");
  const auto ok = run_cli("generate reversal --dialect fanuc --blocks 1e1 -o " + dir.str("p.nc"));
  ASSERT_EQ(ok.status, 0) << ok.err;
  const std::string prog = rotsync::test::slurp(dir.path() / "p.nc");
  EXPECT_NE(prog.find("10 BLOCK[S] PER HALF"), std::string::npos) << prog.substr(0, 800);
  const auto frac = run_cli("generate reversal --dialect fanuc --blocks 2.5 -o " + dir.str("q.nc"));
  EXPECT_EQ(frac.status, 2);
  EXPECT_NE(frac.err.find("--blocks: must be a whole number (got '2.5')"), std::string::npos)
      << frac.err;
  // A count below zero is refused, not wrapped round (--max-errors is a size_t).
  const auto neg = run_cli("simulate p.nc --max-errors -1 --out " + dir.str("out"), dir.path());
  EXPECT_EQ(neg.status, 2);
  EXPECT_NE(neg.err.find("--max-errors: must be a whole number >= 0 (got '-1')"), std::string::npos)
      << neg.err;
}

TEST(CliTypedOptions, RangesAreTheLibrarysInItsWords) {
  // One range each, stated once: the planner's rotary tolerance (0.2 rad = 11.46 deg), the
  // pole tolerance of the IK (same constant), the scan reader's pitch.
  const rotsync::test::TempDir dir("cli_ranges");
  const auto rt =
      run_cli("reversal --scheme planned --rotary-tolerance 11.5 --out " + dir.str("o1"));
  EXPECT_EQ(rt.status, 2);
  EXPECT_NE(
      rt.err.find(
          "--rotary-tolerance: rotary tolerance must be in [0, 0.2] rad = [0, 11.46] deg (got " +
          fmt::format("{:g}", 11.5 * 3.14159265358979323846 / 180.0) + " rad = 11.5 deg)"),
      std::string::npos)
      << rt.err;
  EXPECT_EQ(run_cli("reversal --scheme planned --length 20 --rotary-tolerance 11.4 --out " +
                    dir.str("o2"))
                .status,
            0);
  const auto pt = run_cli("singularity --pole-tol 12 --out " + dir.str("o3"));
  EXPECT_EQ(pt.status, 2);
  // The value as given (deg) is in the message too: 12 deg = 12π/180 rad.
  EXPECT_NE(
      pt.err.find("--pole-tol must be in [0, 0.2] rad = [0, 11.46] deg (got " +
                  fmt::format("{:g}", 12.0 * 3.14159265358979323846 / 180.0) + " rad = 12 deg)"),
      std::string::npos)
      << pt.err;
  const auto help = run_cli("singularity --help");
  EXPECT_NE(help.out.find("--pole-tol DEG=1e-7"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("in [0, 11.46]"), std::string::npos) << help.out;
}

TEST(CliTypedOptions, CompensatesOutOfRangeOptionsNameTheirFlagOnce) {
  // Was "----decimals: --decimals must be ...": the option was prefixed, then the field the
  // message names was rendered as its flag a second time.
  const rotsync::test::TempDir dir("cli_compensate_ranges");
  const std::string program =
      std::string(ROTSYNC_SOURCE_DIR) + "/tests/data/programs/fanuc_c_reversal.nc";
  const std::pair<std::string, std::string> bad[] = {{"--decimals", "2"},
                                                     {"--iterations", "101"},
                                                     {"--regularisation", "2"},
                                                     {"--model-uncertainty", "0.6"}};
  for (const auto& [flag, value] : bad) {
    const auto r =
        run_cli("compensate " + program + " " + flag + " " + value + " --out " + dir.str("out"));
    EXPECT_EQ(r.status, 2) << flag;
    EXPECT_EQ(r.err.find("error: " + flag + ": "), r.err.find("error: ")) << r.err;
    EXPECT_EQ(r.err.find("---"), std::string::npos) << r.err;
  }
}

}  // namespace
