// The HTML report opened in headless Chromium: no console errors, every chart drawn
// (its canvas shows the series colour), the summary table's numbers equal summary.json.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "cli_test.hpp"
#include "rotsync/report/html.hpp"

namespace {

namespace fs = std::filesystem;

using rotsync::test::slurp;

using rotsync::test::run_shell;

/// An empty path for a test's output directory (removed first; the CLI creates it).
fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("rotsync_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

/// A page as headless Chromium leaves it (`dom`) and what it logged (`log`).
struct Dump {
  std::string dom, log;
};

/// `d`/report.html opened in headless Chromium, its DOM dumped to `d`/dom.html. The page's
/// self-check runs on its first animation frame. On a loaded machine headless Chromium has
/// been seen (CI, stop 30) to dump the DOM before that frame, with the self-check's
/// attributes absent and nothing else wrong: such a dump is taken again, up to three times.
/// A page whose check ran and found something wrong is never retried.
Dump dump_report(const fs::path& d) {
  const fs::path profile = d / "chromium-profile";
  const std::string cmd =
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--user-data-dir=" +
      profile.string() +
      " --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom file://" +
      (d / "report.html").string() + " >" + (d / "dom.html").string() + " 2>" +
      (d / "log.txt").string();
  Dump r;
  for (int attempt = 0; attempt < 3; ++attempt) {
    fs::remove_all(profile);
    EXPECT_EQ(run_shell(cmd), 0) << slurp(d / "log.txt");
    r = {slurp(d / "dom.html"), slurp(d / "log.txt")};
    if (std::regex_search(r.dom, std::regex(R"re(id="selftest"[^>]*data-charts=")re"))) break;
  }
  return r;
}

TEST(HtmlReport, OpensInHeadlessChromiumWithEveryChartDrawnAndTheSummaryNumbers) {
  if (!rotsync::report::html_report_available()) GTEST_SKIP() << "built without web/node_modules";
  if (run_shell("command -v chromium >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "chromium not installed";
  const rotsync::test::TempDir tmp("html");
  const fs::path d = tmp.path();
  const std::string cli = rotsync::test::cli();
  ASSERT_EQ(run_shell(cli + " reversal --feed 3060,9180 --out " + d.string() + " >/dev/null"), 0);
  ASSERT_EQ(run_shell(cli + " report " + d.string() + " -o " + (d / "report.html").string() +
                      " >/dev/null"),
            0);
  const auto [dom, log] = dump_report(d);
  std::smatch m;
  const bool found = std::regex_search(
      dom, m,
      std::regex(
          R"re(id="selftest"[^>]*data-charts="(\d+)" data-made="(\d+)" data-drawn="(\d+)" data-errors="(\d+)")re"));
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;
  ASSERT_TRUE(found) << dom.substr(0, 2000);
  const int charts = std::stoi(m[1]);
  // 4 runs x (contour error, axes, velocity, acceleration, XY tip, path speed), per scheme the
  // two feeds along the path (Fig. 14b), the filter
  EXPECT_EQ(charts, 4 * 6 + 2 + 1);
  EXPECT_EQ(std::stoi(m[2]), charts);
  EXPECT_EQ(std::stoi(m[3]), charts);
  EXPECT_EQ(std::stoi(m[4]), 0);

  // Every numeric cell against summary.json (to its shown decimals).
  const auto runs = nlohmann::json::parse(slurp(d / "summary.json"));
  const std::regex cell(
      R"re(<td class="num" data-path="/(\d+)/([a-z_/]+)" data-digits="(\d+)" data-scale="1">([-0-9.]+)</td>)re");
  int checked = 0;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), cell); it != std::sregex_iterator();
       ++it) {
    const auto& c = *it;
    const nlohmann::json::json_pointer key("/" + c[2].str());
    const auto& run = runs.at(std::stoul(c[1]));
    ASSERT_TRUE(run.contains(key) && run.at(key).is_number()) << c[2];
    EXPECT_NEAR(std::stod(c[4]), run.at(key).get<double>(),
                0.5001 * std::pow(10.0, -std::stoi(c[3])))
        << c[2];
    ++checked;
  }
  EXPECT_GE(checked, 4 * 7);  // per run: feed, max |e|, plateaus, step, predicted step, motion time
}

}  // namespace

namespace {

struct Page {
  int charts = -1, made = -1, drawn = -1, errors = -1;
  nlohmann::json peaks;  ///< run index -> largest |contour error| the page plots, um
  std::string dom, log;
};

/// `rotsync report DIR` (default output DIR/report.html) opened in headless Chromium.
Page open_report(const fs::path& d) {
  Page p;
  const std::string cli = ROTSYNC_CLI_PATH;
  EXPECT_EQ(run_shell(cli + " report " + d.string() + " >/dev/null"), 0);
  EXPECT_TRUE(fs::exists(d / "report.html"));
  const Dump dump = dump_report(d);
  p.dom = dump.dom;
  p.log = dump.log;
  std::smatch m;
  const bool found = std::regex_search(
      p.dom, m,
      std::regex(
          R"re(id="selftest"[^>]*data-charts="(\d+)" data-made="(\d+)" data-drawn="(\d+)" data-errors="(\d+)" data-peaks="([^"]*)")re"));
  if (found) {
    p.charts = std::stoi(m[1]), p.made = std::stoi(m[2]), p.drawn = std::stoi(m[3]);
    p.errors = std::stoi(m[4]);
    p.peaks =
        nlohmann::json::parse(std::regex_replace(std::string(m[5]), std::regex("&quot;"), "\""));
  }
  return p;
}

/// The runs of a summary.json (array, or an object's "runs").
nlohmann::json runs_of(const fs::path& d) {
  const auto j = nlohmann::json::parse(slurp(d / "summary.json"));
  return j.is_array() ? j : j.at("runs");
}

void expect_page_tells_the_summary(const fs::path& d, int min_charts) {
  const Page p = open_report(d);
  EXPECT_EQ(p.log.find(":CONSOLE"), std::string::npos) << p.log;
  ASSERT_GE(p.charts, min_charts) << p.dom.substr(0, 2000);
  EXPECT_EQ(p.made, p.charts);
  EXPECT_EQ(p.drawn, p.charts);
  EXPECT_EQ(p.errors, 0);
  const auto runs = runs_of(d);
  int compared = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& r = runs[i];
    if (!p.peaks.contains(std::to_string(i))) continue;
    const double summary_mm = r.contains("max_contour_error_mm")
                                  ? r["max_contour_error_mm"].get<double>()
                                  : r["max_abs_contour_error_mm"].get<double>();
    const double page_um = p.peaks[std::to_string(i)].get<double>();
    if (summary_mm < 1e-9) {
      EXPECT_EQ(page_um, 0.0) << "run " << i << ": below 1 nm is drawn as 0";
    } else {
      // The plotted maximum is the summary's, to the series' printed digits.
      EXPECT_NEAR(page_um, summary_mm * 1e3, 1e-5) << d << " run " << i;
    }
    ++compared;
  }
  EXPECT_EQ(compared, min_charts > 0 ? static_cast<int>(runs.size()) : 0) << d;
}

bool have_chromium() {
  return rotsync::report::html_report_available() &&
         run_shell("command -v chromium >/dev/null 2>&1") == 0;
}

/// Every summary cell (data-path: a JSON pointer into the result file) against the file: the
/// shown number is the value times data-scale to its shown decimals. The pointers each kind
/// must show (`must`) are the kind's headline results, listed here, not taken from the page.
void expect_summary_cells_equal_the_file(const Page& p, const fs::path& file,
                                         const std::vector<std::string>& must) {
  const auto doc = nlohmann::json::parse(slurp(file));
  const std::regex cell(
      R"re(<td class="num" data-path="([^"]+)" data-digits="(\d+)" data-scale="([^"]+)">([-0-9.]+)</td>)re");
  std::set<std::string> shown;
  for (auto it = std::sregex_iterator(p.dom.begin(), p.dom.end(), cell);
       it != std::sregex_iterator(); ++it) {
    const auto& c = *it;
    const nlohmann::json::json_pointer ptr(c[1].str());
    ASSERT_TRUE(doc.contains(ptr)) << file << " " << c[1];
    ASSERT_TRUE(doc.at(ptr).is_number()) << c[1];
    const double want = doc.at(ptr).get<double>() * std::stod(c[3]);
    EXPECT_NEAR(std::stod(c[4]), want,
                0.5001 * std::pow(10.0, -std::stoi(c[2])) + 1e-12 * std::abs(want))
        << file << " " << c[1];
    shown.insert(c[1]);
  }
  for (const auto& m : must)
    EXPECT_TRUE(shown.count(m)) << file << ": the summary does not show " << m;
}

/// The page of `dir` drawn without errors, every chart drawn, at least `min_charts`.
Page expect_drawn(const fs::path& d, int min_charts) {
  Page p = open_report(d);
  EXPECT_EQ(p.log.find(":CONSOLE"), std::string::npos) << p.log;
  EXPECT_GE(p.charts, min_charts) << d << p.dom.substr(0, 2000);
  EXPECT_EQ(p.made, p.charts) << d;
  EXPECT_EQ(p.drawn, p.charts) << d
                               << ": not drawn: " << p.dom.substr(p.dom.find("data-undrawn"), 80);
  EXPECT_EQ(p.errors, 0) << d << p.dom.substr(p.dom.find("selftest"), 400);
  return p;
}

/// A simulate summary with the keys simulate writes for a CAM verification (limit_violations,
/// worst_blocks), written by hand into a copy of a real one.
void add_cam_keys(const fs::path& summary) {
  auto j = nlohmann::json::parse(slurp(summary));
  j[0]["limit_violations"] = nlohmann::json::array();
  for (int k = 0; k < 25; ++k) {
    j[0]["limit_violations"].push_back({{"axis", "C"},
                                        {"value", 400.0 + k},
                                        {"limit", 360.0},
                                        {"unit", "deg/s"},
                                        {"time_s", 0.5 + 0.01 * k},
                                        {"line", 17},
                                        {"rapid", k % 2 == 0}});
  }
  j[0]["worst_blocks"] = {
      {{"line", 17}, {"block_number", 50}, {"time_s", 1.531}, {"error_mm", 0.105965}},
      {{"line", 16}, {"block_number", 40}, {"time_s", 0.9}, {"error_mm", 0.05}}};
  std::ofstream(summary) << j.dump(2);
}

}  // namespace

TEST(HtmlReport, EveryKindOfResultDirectoryInChromiumShowsItsOwnSummaryAndDrawsEveryChart) {
  if (!have_chromium()) GTEST_SKIP() << "chromium or web/node_modules missing: HTML not tested";
  const std::string cli = ROTSYNC_CLI_PATH;
  const rotsync::test::TempDir tmp("html_kinds");
  const fs::path root = tmp.path();
  auto sh = [&](const std::string& args) {
    ASSERT_EQ(run_shell(cli + " " + args + " >/dev/null"), 0) << args;
  };
  // Reversal at two feeds (the Fig. 14b overlay); one long run as npz: decimation keeps the peak.
  sh("reversal --feed 300,3060 --series npz --out " + (root / "rev").string());
  expect_page_tells_the_summary(root / "rev", 4);
  expect_summary_cells_equal_the_file(
      expect_drawn(root / "rev", 8), root / "rev" / "summary.json",
      {"/0/max_abs_contour_error_mm", "/1/step_mm", "/1/predicted/step_mm"});
  // Singularity: its own numbers (max distance to the path), not "–".
  sh("singularity --out " + (root / "sing").string());
  expect_page_tells_the_summary(root / "sing", 4);
  expect_summary_cells_equal_the_file(
      expect_drawn(root / "sing", 4), root / "sing" / "summary.json",
      {"/runs/0/max_contour_error_mm", "/runs/1/max_contour_error_mm",
       "/runs/0/max_surface_error_mm", "/test/feed_mm_per_min"});
  // A CAM program: worst line, motion time; the limit violations and worst blocks as tables.
  sh("simulate " + std::string(ROTSYNC_SOURCE_DIR) + "/tests/data/programs/fanuc_pocket.nc --out " +
     (root / "sim").string());
  add_cam_keys(root / "sim" / "summary.json");
  const Page sim = expect_drawn(root / "sim", 4);
  expect_summary_cells_equal_the_file(
      sim, root / "sim" / "summary.json",
      {"/0/max_abs_contour_error_line", "/0/motion_time_s", "/0/max_abs_contour_error_mm",
       "/0/limit_violations/0/value", "/0/limit_violations/19/time_s",
       "/0/worst_blocks/1/block_number"});
  EXPECT_EQ(sim.dom.find("/0/limit_violations/20/"), std::string::npos)
      << "20 violations listed, the rest counted";
  EXPECT_NE(sim.dom.find("and 5 more"), std::string::npos);
  // Not the words of a test along an axis: no feed of 0, no Eq. 16, no WCS y beside the error.
  for (const char* raw : {"F0 mm/min", "Eq. 16", "\"y2_label\":\"WCS y"})
    EXPECT_EQ(sim.dom.find(raw), std::string::npos) << raw;
  // A sweep (a table, no series) and an identification from it.
  sh("sweep --feed 3060,9180 --firs 0.1,0.064 --no-plots --out " + (root / "sweep").string());
  expect_summary_cells_equal_the_file(expect_drawn(root / "sweep", 1),
                                      root / "sweep" / "summary.json",
                                      {"/0/step_mm", "/1/max_abs_contour_error_mm"});
  fs::create_directories(root / "id");
  sh("identify --summary " + (root / "sweep" / "summary.json").string() + " --out " +
     (root / "id" / "identify.json").string());
  expect_summary_cells_equal_the_file(expect_drawn(root / "id", 0), root / "id" / "identify.json",
                                      {"/tests/0/variance_s2", "/tests/1/fir1_s"});
  // A log with its simulations: the overlay charts are drawn too.
  sh("reversal --feed 5000 --length 60 --scheme mcs --out " + (root / "log").string());
  sh("analyze --preset csv --test reversal --feed 5000 --length 60 --simulate both --out " +
     (root / "an").string() + " " + (root / "log" / "reversal_C_F5000_mcs.csv").string());
  expect_page_tells_the_summary(root / "an", 6);
  expect_summary_cells_equal_the_file(expect_drawn(root / "an", 6), root / "an" / "summary.json",
                                      {"/0/step_mm", "/1/predicted/step_mm"});
  // A surface scan.
  sh("surface " + std::string(ROTSYNC_SOURCE_DIR) +
     "/tests/data/scans/points_shuffled.tsv --format points --out " + (root / "surf").string());
  expect_summary_cells_equal_the_file(expect_drawn(root / "surf", 1),
                                      root / "surf" / "surface_summary.json",
                                      {"/0/step_mm", "/2/straightness_mz_mm"});
  // A trade-off: its chart (log error axis, labelled points) and its table.
  sh("tradeoff --fir-scales 0.5,1 --tolerances 0.1 --rotary-tolerances 1 --no-plots --out " +
     (root / "trade").string());
  const Page trade = expect_drawn(root / "trade", 1);
  EXPECT_EQ(trade.charts, 1);
  expect_summary_cells_equal_the_file(
      trade, root / "trade" / "tradeoff.json",
      {"/runs/0/settled_time_s", "/runs/2/max_abs_contour_error_mm"});
}
