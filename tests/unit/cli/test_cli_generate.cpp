// The CLI contract of `rotsync generate singularity`: both forms round-trip through
// `rotsync simulate` to the summary of `rotsync singularity`; bad input gets one line,
// exit 2 and nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_test.hpp"

namespace fs = std::filesystem;

namespace {

using rotsync::test::CliRun;
using rotsync::test::run_cli;

/// One scratch directory for the file's tests, removed at exit.
fs::path scratch() {
  static const rotsync::test::TempDir d("cli_generate");
  return d.path();
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}

/// One line on stderr, exit 2, no output file.
void expect_rejected(const CliRun& r, const fs::path& out, const std::string& needle) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

TEST(CliGenerateSingularity, UnknownFormIsRejected) {
  const fs::path out = scratch() / "bad_form.nc";
  expect_rejected(run_cli("generate singularity --dialect fanuc --form euler -o " + out.string()),
                  out, "--form: euler not in {vector,angles}");
}

TEST(CliGenerateSingularity, VectorFormForLinuxcncPointsToTheAnglesForm) {
  const fs::path out = scratch() / "lcnc.ngc";
  expect_rejected(run_cli("generate singularity --dialect linuxcnc -o " + out.string()), out,
                  "--form angles");
}

TEST(CliGenerateSingularity, MachineThatCannotReachTheOrientationIsRejected) {
  // The paper's machine with B limited to ±0.05°: the 0.1° tilt is out of its travel.
  std::ifstream in(std::string(ROTSYNC_SOURCE_DIR) + "/machines/paper-bc.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string toml = std::regex_replace(ss.str(), std::regex("min_deg = -120"), "min_deg = -0.05");
  toml = std::regex_replace(toml, std::regex("max_deg = 120"), "max_deg = 0.05");
  const fs::path machine = scratch() / "tight-b.toml";
  std::ofstream(machine) << toml;
  for (const std::string form : {"vector", "angles"}) {
    const fs::path out = scratch() / ("tight_" + form + ".nc");
    expect_rejected(run_cli("generate singularity --dialect siemens --form " + form +
                            " --machine " + machine.string() + " -o " + out.string()),
                    out, "not reachable");
  }
}

TEST(CliGenerateSingularity, BadTestOptionIsRejectedAsByTheSingularityCommand) {
  const fs::path out = scratch() / "bad_tilt.nc";
  expect_rejected(
      run_cli("generate singularity --dialect fanuc --tilt 20 -o " + out.string()), out,
      "--tilt must be in [1e-06, 10] deg (got 20)");
}

TEST(CliGenerateSingularity, SimulatedProgramReproducesTheSingularityCommand) {
  // Fanuc tool vectors and LinuxCNC rotary angles, both schemes. Tolerances from the
  // printed decimals (tests/unit/nc/test_singularity_program.cpp derives them): 7-decimal
  // vectors give the C swing within 0.0057° and the contour error within 2.1e-4 mm;
  // 6-decimal angles within 1e-6° and 7e-7 mm.
  const fs::path d = scratch();
  const CliRun ref = run_cli("singularity --no-feed-limit --out " + (d / "ref").string());
  ASSERT_EQ(ref.status, 0) << ref.err;
  const auto rj = read_json(d / "ref" / "summary.json");
  struct Case {
    std::string dialect, form, file;
    double swing_deg, error_mm;
  };
  for (const Case& c : {Case{"fanuc", "vector", "s.nc", 0.0057, 2.1e-4},
                        Case{"linuxcnc", "angles", "s.ngc", 1e-6, 7e-7}}) {
    const fs::path prog = d / c.file;
    const CliRun g = run_cli("generate singularity --dialect " + c.dialect + " --form " + c.form +
                             " -o " + prog.string());
    ASSERT_EQ(g.status, 0) << g.err;
    const fs::path sim_dir = d / ("sim_" + c.dialect);
    const CliRun s = run_cli("simulate " + prog.string() + " --out " + sim_dir.string());
    ASSERT_EQ(s.status, 0) << s.err;
    EXPECT_NE(s.out.find("near-singularity test"), std::string::npos) << s.out;
    const auto sj = read_json(sim_dir / "summary.json");
    ASSERT_EQ(sj.size(), 2u);
    for (const auto& a : rj["runs"]) {
      const auto it = std::find_if(sj.begin(), sj.end(),
                                   [&](const auto& x) { return x["scheme"] == a["scheme"]; });
      ASSERT_NE(it, sj.end()) << a["scheme"];
      const auto& b = *it;
      EXPECT_NEAR(b["C_swing_deg"].get<double>(), a["C_swing_deg"].get<double>(), c.swing_deg)
          << c.dialect;
      EXPECT_NEAR(b["max_contour_error_mm"].get<double>(), a["max_contour_error_mm"].get<double>(),
                  c.error_mm)
          << c.dialect << " " << a["scheme"];
      EXPECT_EQ(b["singularity_test"]["transition_blocks"], 240);
    }
  }
}

// --- simulate: tool vectors solved with the branch a control prefers -------------------

namespace {

/// Last row's value of column `name` in a CSV file.
double last_value(const fs::path& csv, const std::string& name) {
  std::ifstream f(csv);
  std::string header, line, last;
  std::getline(f, header);
  while (std::getline(f, line)) last = line;
  std::vector<std::string> names, values;
  for (std::stringstream ss(header); std::getline(ss, line, ',');) names.push_back(line);
  for (std::stringstream ss(last); std::getline(ss, line, ',');) values.push_back(line);
  const auto it = std::find(names.begin(), names.end(), name);
  EXPECT_NE(it, names.end()) << name;
  EXPECT_EQ(values.size(), names.size());
  return it == names.end() ? 0.0 : std::stod(values[static_cast<std::size_t>(it - names.begin())]);
}

TEST(CliSimulateBranch, SymPlusAndSymMinusSolveToolVectorsWithTheSignOfTheTiltingAxis) {
  // Tool tilted 30° from Z in the XZ plane: |B| = acos(0.8660254) = 30°, B > 0 under SYM+
  // and B < 0 under SYM−; the two solutions differ by 180° in C.
  const fs::path d = scratch() / "branch";
  fs::create_directories(d);
  std::ofstream(d / "v.nc") << "G21 G90 G94\nG43.5 H1\nG0 X0 Y0 Z50 I0 J0 K1\n"
                               "G1 X10 I-0.5 J0 K0.8660254 F1000\nG1 X20\nM30\n";
  double b[2], c[2];
  int k = 0;
  for (const char* branch : {"sym+", "sym-"}) {
    const fs::path out = d / branch;
    const CliRun r = run_cli("simulate " + (d / "v.nc").string() + " --scheme mcs --branch " +
                             branch + " --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.err;
    b[k] = last_value(out / "simulate_v_mcs.csv", "B_cmd_deg");
    c[k] = last_value(out / "simulate_v_mcs.csv", "C_cmd_deg");
    ++k;
  }
  const double tilt = std::acos(0.8660254) * 180.0 / M_PI;
  EXPECT_NEAR(b[0], tilt, 1e-6);
  EXPECT_NEAR(b[1], -tilt, 1e-6);
  EXPECT_NEAR(std::abs(std::remainder(c[0] - c[1], 360.0)), 180.0, 1e-6);
}

TEST(CliSimulateBranch, UnknownBranchAndPoleToleranceOutOfRangeAreRejected) {
  const fs::path d = scratch() / "branch_bad";
  fs::create_directories(d);
  std::ofstream(d / "v.nc") << "G0 X0 Y0 Z0\nG1 X10 F1000\nM30\n";
  expect_rejected(run_cli("simulate " + (d / "v.nc").string() + " --branch up --out " +
                          (d / "o1").string()),
                  d / "o1", "--branch");
  expect_rejected(run_cli("simulate " + (d / "v.nc").string() + " --pole-tol 20 --out " +
                          (d / "o2").string()),
                  d / "o2", "--pole-tol must be in [0, 0.2] rad = [0, 11.46] deg");
}

}  // namespace
