// The HTML report opened in headless Chromium: no console errors, every chart drawn
// (its canvas shows the series colour), the summary table's numbers equal summary.json.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "rotsync/report/html.hpp"

#include "cli_test.hpp"

namespace {

namespace fs = std::filesystem;

using rotsync::test::slurp;

using rotsync::test::run_shell;

/// An empty path for a test's output directory (removed first; the CLI creates it).
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rotsync_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

TEST(HtmlReport, OpensInHeadlessChromiumWithEveryChartDrawnAndTheSummaryNumbers) {
  if (!rotsync::report::html_report_available()) GTEST_SKIP() << "built without web/node_modules";
  if (run_shell("command -v chromium >/dev/null 2>&1") != 0) GTEST_SKIP() << "chromium not installed";
  const rotsync::test::TempDir tmp("html");
  const fs::path d = tmp.path();
  const std::string cli = rotsync::test::cli();
  ASSERT_EQ(run_shell(cli + " reversal --feed 3060,9180 --out " + d.string() + " >/dev/null"), 0);
  ASSERT_EQ(run_shell(cli + " report " + d.string() + " -o " + (d / "report.html").string() + " >/dev/null"), 0);
  const fs::path profile = d / "chromium-profile";
  const std::string cmd =
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --user-data-dir=" + profile.string() +
      " --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom file://" +
      (d / "report.html").string() + " >" + (d / "dom.html").string() + " 2>" + (d / "log.txt").string();
  ASSERT_EQ(run_shell(cmd), 0) << slurp(d / "log.txt");
  const std::string dom = slurp(d / "dom.html");
  const std::string log = slurp(d / "log.txt");
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;

  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, std::regex(
      R"re(id="selftest"[^>]*data-charts="(\d+)" data-made="(\d+)" data-drawn="(\d+)" data-errors="(\d+)")re")))
      << dom.substr(0, 2000);
  const int charts = std::stoi(m[1]);
  EXPECT_EQ(charts, 13);  // 4 runs x (contour error, axes, path speed) + the filter
  EXPECT_EQ(std::stoi(m[2]), charts);
  EXPECT_EQ(std::stoi(m[3]), charts);
  EXPECT_EQ(std::stoi(m[4]), 0);

  // Every numeric cell against summary.json (printed with 6 decimals).
  const auto runs = nlohmann::json::parse(slurp(d / "summary.json"));
  const std::regex cell(R"re(<td data-run="(\d+)" data-key="([a-z_.]+)" class="num">([-0-9.e+]+)</td>)re");
  int checked = 0;
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), cell); it != std::sregex_iterator(); ++it) {
    const auto& c = *it;
    const std::size_t run = std::stoul(c[1]);
    std::string key = c[2];
    const nlohmann::json* obj = &runs.at(run);
    if (key.rfind("predicted.", 0) == 0) obj = &(*obj)["predicted"], key = key.substr(10);
    ASSERT_TRUE(obj->at(key).is_number()) << key;
    EXPECT_NEAR(std::stod(c[3]), obj->at(key).get<double>(), 5.1e-7) << key << " run " << run;
    ++checked;
  }
  EXPECT_GE(checked, 4 * 5);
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
  const fs::path profile = d / "chromium-profile";
  const std::string cmd =
      "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync "
      "--user-data-dir=" + profile.string() +
      " --enable-logging=stderr --v=0 --virtual-time-budget=5000 --dump-dom file://" +
      (d / "report.html").string() + " >" + (d / "dom.html").string() + " 2>" + (d / "log.txt").string();
  EXPECT_EQ(run_shell(cmd), 0);
  p.dom = slurp(d / "dom.html");
  p.log = slurp(d / "log.txt");
  std::smatch m;
  if (std::regex_search(p.dom, m, std::regex(
          R"re(id="selftest"[^>]*data-charts="(\d+)" data-made="(\d+)" data-drawn="(\d+)" data-errors="(\d+)" data-peaks="([^"]*)")re"))) {
    p.charts = std::stoi(m[1]), p.made = std::stoi(m[2]), p.drawn = std::stoi(m[3]);
    p.errors = std::stoi(m[4]);
    p.peaks = nlohmann::json::parse(std::regex_replace(std::string(m[5]), std::regex("&quot;"), "\""));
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
    const double summary_mm = r.contains("max_contour_error_mm") ? r["max_contour_error_mm"].get<double>()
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
  return rotsync::report::html_report_available() && run_shell("command -v chromium >/dev/null 2>&1") == 0;
}

}  // namespace

TEST(HtmlReport, EveryKindOfResultDirectoryInChromiumPlotsTheSummaryPeak) {
  if (!have_chromium()) GTEST_SKIP() << "chromium or web/node_modules missing: HTML not tested";
  const std::string cli = ROTSYNC_CLI_PATH;
  const fs::path root = fresh_dir("html_kinds");
  // A long run (36 000 cycles, 12x the chart's buckets) as npz: decimation must keep the peak.
  ASSERT_EQ(run_shell(cli + " reversal --feed 300 --series npz --out " + (root / "rev").string() + " >/dev/null"), 0);
  expect_page_tells_the_summary(root / "rev", 4);
  ASSERT_EQ(run_shell(cli + " singularity --out " + (root / "sing").string() + " >/dev/null"), 0);
  expect_page_tells_the_summary(root / "sing", 4);  // per scheme: error, axes
  ASSERT_EQ(run_shell(cli + " generate reversal --dialect fanuc --feed 5000 -o " + (root / "p.nc").string() + " >/dev/null"), 0);
  ASSERT_EQ(run_shell(cli + " simulate " + (root / "p.nc").string() + " --out " + (root / "sim").string() + " >/dev/null"), 0);
  expect_page_tells_the_summary(root / "sim", 4);
  ASSERT_EQ(run_shell(cli + " sweep --feed 3060 --firs 0.1,0.064 --no-plots --out " + (root / "sweep").string() + " >/dev/null"), 0);
  expect_page_tells_the_summary(root / "sweep", 0);  // a table, no series
  // A log with its simulations (the log: a simulated run read back as a rotsync series):
  // the overlay charts are drawn too.
  ASSERT_EQ(run_shell(cli + " reversal --feed 5000 --length 60 --scheme mcs --out " + (root / "log").string() + " >/dev/null"), 0);
  ASSERT_EQ(run_shell(cli + " analyze --preset csv --test reversal --feed 5000 --length 60 --simulate both --out " +
                      (root / "an").string() + " " + (root / "log" / "reversal_C_F5000_mcs.csv").string() + " >/dev/null"), 0);
  expect_page_tells_the_summary(root / "an", 6);
  // A trade-off: its one chart (settled time against max contour error) drawn.
  ASSERT_EQ(run_shell(cli + " tradeoff --fir-scales 0.5,1 --tolerances 0.1 --rotary-tolerances 1 --no-plots --out " +
                      (root / "trade").string() + " >/dev/null"), 0);
  const Page trade = open_report(root / "trade");
  EXPECT_EQ(trade.log.find(":CONSOLE"), std::string::npos) << trade.log;
  EXPECT_EQ(trade.charts, 1) << trade.dom.substr(0, 2000);
  EXPECT_EQ(trade.drawn, 1);
  EXPECT_EQ(trade.errors, 0);
  fs::remove_all(root);
}
