// rotsync's LinuxCNC control model against LinuxCNC 2.9 itself: each test runs one program
// through a headless LinuxCNC (run_linuxcnc.sh, the configuration of this folder) and
// compares the sampled joint commands with the model's, cycle by cycle. Skipped with a
// message where LinuxCNC (Debian package linuxcnc-uspace) is not installed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <unistd.h>

#include "compare.hpp"

namespace rotsync::test {
namespace {

namespace fs = std::filesystem;

const fs::path k_dir = fs::path(ROTSYNC_SOURCE_DIR) / "tests" / "linuxcnc";

bool linuxcnc_installed() { return std::system("command -v linuxcnc >/dev/null 2>&1") == 0; }

/// A work folder with the configuration, [KINS] values replaced ("KEY = VALUE").
fs::path make_config(const std::string& name, const std::vector<std::pair<std::string, std::string>>& kins) {
  const fs::path dir = fs::temp_directory_path() / ("rotsync-live-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f : {"xyzbc-trt.hal", "xyzbc-trt.tbl"}) fs::copy_file(k_dir / f, dir / f);
  std::ifstream in(k_dir / "xyzbc-trt.ini");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string ini = ss.str();
  for (const auto& [key, value] : kins) {
    const std::regex re("\\n" + key + " = [^\\n]*");
    EXPECT_TRUE(std::regex_search(ini, re)) << key;
    ini = std::regex_replace(ini, re, "\n" + key + " = " + value);
  }
  std::ofstream(dir / "xyzbc-trt.ini") << ini;
  return dir;
}

void run_and_compare(const std::string& program,
                     const std::vector<std::pair<std::string, std::string>>& kins = {}) {
  if (!linuxcnc_installed()) {
    GTEST_SKIP() << "LinuxCNC (Debian package linuxcnc-uspace) is not installed: the live "
                    "comparison with LinuxCNC is skipped";
  }
  const fs::path dir = make_config(program, kins);
  const fs::path prog = k_dir / "programs" / (program + ".ngc");
  const fs::path log = dir / "linuxcnc.csv";
  const std::string cmd = "'" + (k_dir / "run_linuxcnc.sh").string() + "' '" +
                          (dir / "xyzbc-trt.ini").string() + "' '" + prog.string() + "' '" +
                          log.string() + "' 120 > '" + (dir / "run.log").string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::ifstream in(dir / "run.log");
    std::stringstream ss;
    ss << in.rdbuf();
    FAIL() << "LinuxCNC run failed (" << rc << "):\n" << ss.str();
  }
  const auto lc = read_log_joints(log);
  const auto model = model_joints(dir / "xyzbc-trt.ini", prog);
  ASSERT_FALSE(lc.empty());
  ASSERT_FALSE(model.empty());
  expect_matches(compare_joints(lc, model), program);
  fs::remove_all(dir);
}

TEST(LinuxcncLive, CReversalWithParabolicBlend) { run_and_compare("c_reversal"); }
TEST(LinuxcncLive, BReversalWithParabolicBlend) { run_and_compare("b_reversal"); }
TEST(LinuxcncLive, ExactStopMovesRotaryOnlyAndRapids) { run_and_compare("g61_moves"); }
TEST(LinuxcncLive, SegmentedCReversalUnderG64P) { run_and_compare("g64p_segmented"); }
TEST(LinuxcncLive, ToolLengthOffsetFromTheToolTable) { run_and_compare("tool_length"); }
TEST(LinuxcncLive, NonZeroRotationPointAndOffsets) {
  run_and_compare("bc_offsets", {{"X_ROT_POINT", "10"},
                                 {"Y_ROT_POINT", "20"},
                                 {"Z_ROT_POINT", "30"},
                                 {"X_OFFSET", "40"},
                                 {"Z_OFFSET", "60"}});
}

}  // namespace
}  // namespace rotsync::test
