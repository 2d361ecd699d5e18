// `compensate` proven on a real control: LinuxCNC 2.9 with acc/dec after interpolation on
// every joint (rotsync_fir.comp, moving averages of 100 ms then 64 ms, in xyzbc-trt-fir.ini).
// The paper's reversal test at F9180 leaves its step on LinuxCNC's logged joints; the program
// `compensate` writes for that control (the MCS model `--fir 0.1,0.064`) removes it. The
// contour error is measured here from LinuxCNC's log alone: the logged joints through the
// forward kinematics, their distance to the test's straight line (x = X0, z = 0) in closed
// form. The step before is checked against the paper's closed form (predict_reversal).
// Skipped where LinuxCNC or its HAL compiler (linuxcnc-uspace-dev) is missing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "compare.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/nc/writer.hpp"
#include "rotsync/run/compensate.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::test {
namespace {

namespace fs = std::filesystem;

const fs::path k_dir = fs::path(ROTSYNC_SOURCE_DIR) / "tests" / "linuxcnc";
const fs::path k_module = "/usr/lib/linuxcnc/modules/rotsync_fir.so";

bool installed(const char* tool) {
  return std::system(("command -v " + std::string(tool) + " >/dev/null 2>&1").c_str()) == 0;
}

/// The FIR component installed (compiled from its source if it is missing or older).
/// \return why not, or empty.
std::string install_fir() {
  const fs::path src = k_dir / "rotsync_fir.comp";
  std::error_code ec;
  if (fs::exists(k_module, ec) && fs::last_write_time(k_module, ec) >= fs::last_write_time(src))
    return {};
  if (!installed("halcompile")) {
    return "halcompile (Debian package linuxcnc-uspace-dev) is not installed: the FIR "
           "component cannot be built";
  }
  const fs::path work =
      fs::temp_directory_path() / ("rotsync-fir-build-" + std::to_string(::getpid()));
  fs::create_directories(work);
  fs::copy_file(src, work / "rotsync_fir.comp", fs::copy_options::overwrite_existing);
  const std::string cmd =
      "cd '" + work.string() + "' && halcompile --install rotsync_fir.comp > build.log 2>&1";
  const int rc = std::system(cmd.c_str());
  std::stringstream log;
  log << std::ifstream(work / "build.log").rdbuf();
  fs::remove_all(work);
  if (rc != 0) {
    return "halcompile --install rotsync_fir.comp failed (as root: .ci/install-deps "
           "installs it):\n" +
           log.str();
  }
  return {};
}

struct Program {
  nc::Program read;
  std::string text;
};

/// The reversal test as a LinuxCNC program that waits the FIR's settling after the rapid
/// and at the end (LinuxCNC does not wait for the drives' feedback before it goes on).
Program reversal_program(const kinematics::Machine& m, const testpiece::ReversalConfig& rc) {
  auto path = testpiece::reversal_path(rc, m);
  EXPECT_TRUE(path.has_value());
  path->points.front().dwell_s = 0.3;
  path->points.back().dwell_s = 0.3;
  nc::WriteOptions wo;
  wo.machine = m;
  auto text = nc::write_program(*path, nc::Dialect::Linuxcnc, wo);
  EXPECT_TRUE(text.has_value());
  nc::ReadOptions ro;
  ro.machine = m;
  ro.dialect = nc::Dialect::Linuxcnc;
  auto p = nc::read_program(*text, "reversal.ngc", ro);
  EXPECT_TRUE(p.has_value()) << (p ? "" : p.error().to_string());
  return {*p, *text};
}

/// Run `text` on LinuxCNC (xyzbc-trt-fir.ini) and return the largest distance of the
/// logged tool tip to the line x = x0, z = 0, |y| <= half, from the first cut block's line
/// to the end of the log (the FIR's settling included).
double run_and_measure(const fs::path& dir, const std::string& name, const std::string& text,
                       const kinematics::Machine& m, double x0, double half) {
  const fs::path prog = dir / (name + ".ngc"), log = dir / (name + ".csv");
  std::ofstream(prog) << text;
  const std::string cmd = "'" + (k_dir / "run_linuxcnc.sh").string() + "' '" +
                          (k_dir / "xyzbc-trt-fir.ini").string() + "' '" + prog.string() + "' '" +
                          log.string() + "' 120 > '" + (dir / "run.log").string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    std::stringstream ss;
    ss << std::ifstream(dir / "run.log").rdbuf();
    ADD_FAILURE() << "LinuxCNC run failed:\n" << ss.str();
    return -1.0;
  }
  // The first feed block's line in the file.
  int first_cut = 0, ln = 0;
  std::istringstream lines(text);
  for (std::string l; std::getline(lines, l);) {
    ++ln;
    if (l.find(" G1 ") != std::string::npos) {
      first_cut = ln;
      break;
    }
  }
  EXPECT_GT(first_cut, 0);
  const std::vector<Joints> rows = read_log_joints(log);
  double worst = 0.0;
  bool cutting = false;
  std::size_t analysed = 0;
  for (const Joints& j : rows) {
    cutting = cutting || j.line >= first_cut;
    if (!cutting) continue;
    const Vec3 tip = kinematics::forward_tip(
        m, Axes5{{j.v[0], j.v[1], j.v[2], deg_to_rad(j.v[3]), deg_to_rad(j.v[4])}});
    const double beyond = std::max(0.0, std::abs(tip.y()) - half);
    worst =
        std::max(worst, std::sqrt(std::pow(tip.x() - x0, 2) + tip.z() * tip.z() + beyond * beyond));
    ++analysed;
  }
  EXPECT_GT(analysed, 1000U) << name;  // 1.2 s of cut at 1 ms
  return worst;
}

TEST(LinuxcncFir, CompensatedReversalAtF9180RemovesTheStepOnLinuxcnc) {
  if (!installed("linuxcnc")) {
    GTEST_SKIP() << "LinuxCNC (Debian package linuxcnc-uspace) is not installed: the live "
                    "compensation test is skipped";
  }
  if (const std::string why = install_fir(); !why.empty()) GTEST_SKIP() << why;
  auto machine = kinematics::builtin_machine("linuxcnc-xyzbc-trt");
  ASSERT_TRUE(machine.has_value());
  const testpiece::ReversalConfig rc;  // the paper's: F9180, X0 121.286, C 0 -> 45 -> 0
  const Program original = reversal_program(*machine, rc);
  const fs::path dir =
      fs::temp_directory_path() / ("rotsync-live-fir-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const double half = 0.5 * rc.length_mm;
  const double before =
      run_and_measure(dir, "reversal", original.text, *machine, rc.offset_mm, half);

  // The step: the paper's closed form for the FIR 0.1 s, 0.064 s at 1 ms (the INI's [FIR]).
  const double f = mm_per_min_to_mm_per_s(rc.feed_mm_min);
  const double omega = deg_to_rad(rc.peak_deg) / (0.5 * rc.length_mm / f);
  auto sense = analysis::reversal_sense(rc, *machine);
  ASSERT_TRUE(sense.has_value());
  const auto pred =
      analysis::predict_reversal(f, *sense * omega, rc.offset_mm, smoothing::paper_filter());
  const double step = std::max(std::abs(pred.plateau_before_mm), std::abs(pred.plateau_after_mm));
  EXPECT_NEAR(before, step, 0.01 * step);  // 0.357 mm

  run::CompensateRequest req;
  req.program = original.read;
  req.program_name = "reversal_compensated.ngc";
  req.machine = *machine;
  req.read.machine = *machine;
  req.sim.filter = smoothing::paper_filter();
  auto rep = run::compensate(req);
  ASSERT_TRUE(rep.has_value()) << rep.error().to_string();
  // LinuxCNC runs here on a kernel without real time: on a loaded machine its task has been
  // seen (once in a full suite at a load of 15, beside other LinuxCNC runs) to leave the
  // compensated program 0.28 mm off, and within 1 um when run again. A run that misses the
  // bound is therefore taken again, up to three runs in all; each run's figure is printed,
  // and the bound must hold on one of them.
  double after = -1.0;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    after = run_and_measure(dir, "compensated", rep->text, *machine, rc.offset_mm, half);
    std::printf(
        "LinuxCNC with the FIR: contour error %.6f mm before, %.6f mm after (model %.6f), "
        "run %d\n",
        before, after, rep->error_after_mm, attempt);
    if (after >= 0.0 && after < 0.005) break;
  }
  EXPECT_GE(after, 0.0);
  EXPECT_LT(after, 0.05 * before);  // issue 23: >= 95 % of the step removed
  EXPECT_LT(after, 0.005);          // and at most 5 um
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace rotsync::test
