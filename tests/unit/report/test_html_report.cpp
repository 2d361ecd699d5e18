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
  EXPECT_EQ(charts, 8);  // 4 runs x (contour error, axes)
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
