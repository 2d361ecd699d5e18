// rotsync's LinuxCNC control model against LinuxCNC 2.9 itself: each test runs one program
// through a headless LinuxCNC (run_linuxcnc.sh, the configuration of this folder) and
// compares the sampled joint commands with the model's, cycle by cycle. Skipped with a
// message where LinuxCNC (Debian package linuxcnc-uspace) is not installed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "compare.hpp"

namespace rotsync::test {
namespace {

namespace fs = std::filesystem;

const fs::path k_dir = fs::path(ROTSYNC_SOURCE_DIR) / "tests" / "linuxcnc";

bool linuxcnc_installed() { return std::system("command -v linuxcnc >/dev/null 2>&1") == 0; }

/// A work folder with the configuration, [KINS] values replaced ("KEY = VALUE").
fs::path make_config(const std::string& name,
                     const std::vector<std::pair<std::string, std::string>>& kins) {
  const fs::path dir =
      fs::temp_directory_path() / ("rotsync-live-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* f :
       {"xyzbc-trt.hal", "xyzbc-trt.tbl", "xyzbc-trt-stock.ini", "xyzbc-trt-stock.hal"}) {
    fs::copy_file(k_dir / f, dir / f);
  }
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

/// How a program's log is compared: whole (one alignment) or piece by piece between the
/// task's stops (queue busters), leaving out `skip` cycles at each piece's start.
struct Compare {
  bool pieces = false;
  std::size_t skip = 0;
};

/// Run `prog` through LinuxCNC with the configuration in `dir` and compare the model's
/// joints with the log. LinuxCNC under load is not always the same as itself (on a 2-core
/// machine running other tests, a run of work_offsets.ngc once came 8.3e-5 mm off its
/// others, within issue 22's 1 um but beyond the log's rounding that is asserted here): a run
/// that does not agree is reported and LinuxCNC is run once more; the second run is asserted.
/// The model is deterministic, so this repeats only LinuxCNC.
void run_in(const fs::path& dir, const std::string& ini, const fs::path& prog,
            const std::string& what, Compare how) {
  const fs::path log = dir / "linuxcnc.csv";
  const std::string cmd = "'" + (k_dir / "run_linuxcnc.sh").string() + "' '" +
                          (dir / ini).string() + "' '" + prog.string() + "' '" + log.string() +
                          "' 120 > '" + (dir / "run.log").string() + "' 2>&1";
  const auto model = model_joints(dir / ini, prog);
  ASSERT_FALSE(model.empty());
  const bool warned = model_warns_unmodelled(dir / ini, prog);
  for (int attempt = 1; attempt <= 2; ++attempt) {
    const int rc = std::system(cmd.c_str());
    if (rc != 0) {
      std::ifstream in(dir / "run.log");
      std::stringstream ss;
      ss << in.rdbuf();
      FAIL() << "LinuxCNC run failed (" << rc << "):\n" << ss.str();
    }
    const auto lc = read_log_joints(log);
    ASSERT_FALSE(lc.empty());
    if (warned) {
      // The model says LinuxCNC's task timing decides here (the second move of a queue
      // arrives 1 cycle late on an idle machine, more under load): reported, not asserted.
      const auto c = compare_pieces(lc, model, how.skip);
      std::printf("%s: warned by the model; %.3g mm, %.3g deg off in this run\n", what.c_str(),
                  c.worst.max_linear_mm, c.worst.max_rotary_deg);
      return;
    }
    PieceComparison pc;
    Comparison wc;
    if (how.pieces) {
      pc = compare_pieces(lc, model, how.skip);
    } else {
      wc = compare_joints(lc, model);
    }
    const Comparison& worst = how.pieces ? pc.worst : wc;
    if (attempt == 1 && !(how.pieces ? pieces_match(pc) : matches(wc))) {
      std::printf("%s: LinuxCNC's run 1 differs (%.3g mm, %.3g deg); running it again\n",
                  what.c_str(), worst.max_linear_mm, worst.max_rotary_deg);
      continue;
    }
    if (how.pieces) {
      expect_pieces_match(pc, what);
    } else {
      expect_matches(wc, what);
    }
    return;
  }
}

#define ROTSYNC_NEEDS_LINUXCNC()                                                            \
  if (!linuxcnc_installed()) {                                                              \
    GTEST_SKIP() << "LinuxCNC (Debian package linuxcnc-uspace) is not installed: the live " \
                    "comparison with LinuxCNC is skipped";                                  \
  }

void run_and_compare(const std::string& program,
                     const std::vector<std::pair<std::string, std::string>>& kins = {},
                     Compare how = {}) {
  ROTSYNC_NEEDS_LINUXCNC();
  const fs::path dir = make_config(program, kins);
  run_in(dir, "xyzbc-trt.ini", k_dir / "programs" / (program + ".ngc"), program, how);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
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

// Issue 22: what LinuxCNC users' programs have (see tests/unit/sim/test_linuxcnc_model.cpp,
// which compares the same programs with the logs kept in tests/data/linuxcnc-harness/).
TEST(LinuxcncLive, FirstMoveInG64RunsAloneForACycle) { run_and_compare("first_move_g64"); }
TEST(LinuxcncLive, QueueBustersStopMotion) { run_and_compare("queue_busters", {}, {true, 0}); }
TEST(LinuxcncLive, ToolLengthChangedWhileTilted) {
  run_and_compare("tool_length_tilted", {}, {true, 4});
}
TEST(LinuxcncLive, WorkOffsets) { run_and_compare("work_offsets", {}, {true, 0}); }
TEST(LinuxcncLive, SpindleStartBetweenBlendedMoves) {
  run_and_compare("spindle_in_g64", {}, {true, 0});
}
TEST(LinuxcncLive, ArcsHelicesAndPlanesUnderExactPath) { run_and_compare("arcs_g61"); }
TEST(LinuxcncLive, ArcsAndLinesBlendedParabolically) {
  run_and_compare("arcs_g64", {{"ARC_BLEND_ENABLE", "0"}});
}
TEST(LinuxcncLive, ArcsTurningBAndCBlendedParabolically) { run_and_compare("arcs_g64_rotary"); }
// Arc blends and tangent segments (ARC_BLEND_ENABLE = 1); arc_blend_corners, arc_blend_g64p,
// tangent_collinear and arc_blend_arc_arc are compared with their kept logs only (LinuxcncModel.*).
TEST(LinuxcncLive, ArcBlendsConsumingShortChords) { run_and_compare("arc_blend_chords"); }
TEST(LinuxcncLive, ArcsAndLinesWithArcBlends) { run_and_compare("arcs_g64"); }
TEST(LinuxcncLive, ArcBlendsBetweenLinesAndArcs) { run_and_compare("arc_blend_arcs"); }
// Arc-arc junctions (arc_blend_arc_arc, 19 s of motion, is compared with its kept log only).
TEST(LinuxcncLive, ArcArcJunctionsRefusedOrBlended) {
  run_and_compare("arc_blend_arc_arc_refused");
}
TEST(LinuxcncLive, TaskCycleTimeOf10ms) {
  run_and_compare("task_cycle_10ms", {{"CYCLE_TIME", "0.010"}}, {true, 0});
}
TEST(LinuxcncLive, KinematicsParametersAsHalPins) {
  ROTSYNC_NEEDS_LINUXCNC();
  const fs::path dir = make_config("stock", {});
  run_in(dir, "xyzbc-trt-stock.ini", k_dir / "programs" / "stock_offsets.ngc", "stock_offsets", {});
  if (!HasFailure()) fs::remove_all(dir);
}

// The differential test: random valid programs (tests/linuxcnc/random_program.py) through
// LinuxCNC and the model, piece by piece. ROTSYNC_LINUXCNC_SEEDS="FIRST-LAST" runs more
// seeds (default 101-103: a few seconds of motion each; seeds 1-12 are kept with their logs
// in tests/data/linuxcnc-random/ for where LinuxCNC is absent).
TEST(LinuxcncLive, RandomPrograms) {
  ROTSYNC_NEEDS_LINUXCNC();
  long first = 101, last = 103;
  if (const char* e = std::getenv("ROTSYNC_LINUXCNC_SEEDS")) {
    const std::string v = e;
    const auto dash = v.find('-');
    first = std::stol(v.substr(0, dash));
    last = dash == std::string::npos ? first : std::stol(v.substr(dash + 1));
  }
  for (long seed = first; seed <= last; ++seed) {
    const fs::path dir = make_config("seed" + std::to_string(seed), {});
    const fs::path prog = dir / ("seed_" + std::to_string(seed) + ".ngc");
    const std::string gen = "python3 '" + (k_dir / "random_program.py").string() + "' " +
                            std::to_string(seed) + " > '" + prog.string() + "'";
    ASSERT_EQ(std::system(gen.c_str()), 0) << gen;
    run_in(dir, "xyzbc-trt.ini", prog, "seed " + std::to_string(seed), {true, 1});
    if (!HasFailure()) fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace rotsync::test
