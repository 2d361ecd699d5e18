// Figures and tables: finite differences, decimation, PNG/SVG files written atomically.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cli_test.hpp"
#include "rotsync/report/plots.hpp"

// PLplot's cairo driver loads fonts (fontconfig) and drivers (libltdl) once per process and
// never frees them; those are not rotsync's leaks.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libfontconfig\nleak:libltdl\nleak:libcairo\nleak:libpango\nleak:libglib\n"
         "leak:libgobject\nleak:libplplot\nleak:libharfbuzz\n";
}

namespace {
namespace fs = std::filesystem;

TEST(Plots, DerivativeOfAQuadraticIsExactInTheInterior) {
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) x.push_back(0.01 * i), y.push_back(3.0 * x.back() * x.back());
  const auto d = rotsync::report::derivative(x, y);
  for (std::size_t i = 1; i + 1 < x.size(); ++i) EXPECT_NEAR(d[i], 6.0 * x[i], 1e-9);
}

// It was 1e-9 mm, 1 pm, while the figures' labels ("0 (< 1 nm)"), docs/series.md, the sweep's
// heat maps and the tradeoff's log axis all say 1 nm.
TEST(Plots, ErrorFloorIsTheOneNanometreTheFiguresSay) {
  EXPECT_TRUE(rotsync::report::below_floor({0.0, 9e-7, -9e-7}));  // 0.9 nm
  EXPECT_FALSE(rotsync::report::below_floor({0.0, 1.1e-6}));      // 1.1 nm
}

TEST(Plots, DecimateKeepsEndsAndBound) {
  rotsync::report::Curve c{"c", {}, {}};
  for (int i = 0; i < 1001; ++i) c.x.push_back(i), c.y.push_back(i == 503 ? 50.0 : -i * 1e-3);
  const auto d = rotsync::report::decimate(c, 10);
  EXPECT_LE(d.x.size(), 16u);  // 5 buckets x (first, min, max) + the last
  EXPECT_EQ(d.x.front(), 0.0);
  EXPECT_EQ(d.x.back(), 1000.0);
  // A one-sample spike survives (dropping samples would have lost it), and so does the minimum.
  EXPECT_EQ(*std::max_element(d.y.begin(), d.y.end()), 50.0);
  EXPECT_EQ(*std::min_element(d.y.begin(), d.y.end()), -1.0);
}

// PLplot is opened at the first figure (dlopen, by the soname found at configure time): a copy
// of the CLI whose soname names a library that does not exist is a machine without it.
// plots_available() said true when a library was missing at run time, so a sweep ran and then
// failed at its first heat map, writing nothing. A copy of the CLI whose PLplot soname names
// no library: the sweep writes its tables, skips the heat maps and says which library is
// missing and which package has it.
TEST(Plots, PlotsAreUnavailableWhenALibraryIsMissingAtRunTime) {
  if (!rotsync::report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const rotsync::test::TempDir d("plots_missing_library");
  std::string exe = rotsync::test::slurp(ROTSYNC_CLI_PATH);
  const std::string soname = "libplplot.so.";
  const std::size_t at = exe.find(soname);
  ASSERT_NE(at, std::string::npos) << "no PLplot soname in " << ROTSYNC_CLI_PATH;
  exe.replace(at, 9, "libnoplot");  // same length: "libnoplot.so.N"
  const std::string version =
      exe.substr(at + soname.size(), exe.find('\0', at) - at - soname.size());
  {
    std::ofstream out(d / "rotsync", std::ios::binary);
    out << exe;
  }
  fs::permissions(d / "rotsync", fs::perms::owner_all);
  for (const char* jobs : {"1", "2"}) {  // two: the libraries are loaded beside the runs
    const std::string out = d.str(std::string("out") + jobs);
    const std::string cmd = rotsync::test::shell_quote((d / "rotsync").string()) +
                            " sweep --feed 9180 --quiet --jobs " + jobs + " --out " + out + " >" +
                            d.str("said") + " 2>&1";
    EXPECT_EQ(rotsync::test::run_shell(cmd), 0) << jobs;
    const std::string said = rotsync::test::slurp(d / "said");
    EXPECT_NE(
        said.find("no heat maps: figures are not available: cannot load libnoplot.so." + version),
        std::string::npos)
        << said;
    EXPECT_NE(said.find("Debian package libnoplot" + version), std::string::npos) << said;
    EXPECT_TRUE(fs::exists(fs::path(out) / "summary.json")) << jobs;
    EXPECT_TRUE(fs::exists(fs::path(out) / "sweep.csv")) << jobs;
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_NE(e.path().extension(), ".png") << e.path();
  }
  // Was "(built without PLplot: no figure)" from tradeoff whatever the reason.
  const std::string cmd = rotsync::test::shell_quote((d / "rotsync").string()) +
                          " tradeoff --quiet --jobs 1 --out " + d.str("tradeoff") + " >" +
                          d.str("said") + " 2>&1";
  EXPECT_EQ(rotsync::test::run_shell(cmd), 0);
  const std::string said = rotsync::test::slurp(d / "said");
  EXPECT_NE(said.find("(no figure: figures are not available: cannot load libnoplot.so." + version),
            std::string::npos)
      << said;
  EXPECT_EQ(said.find("built without PLplot"), std::string::npos) << said;
  EXPECT_TRUE(fs::exists(d / "tradeoff" / "tradeoff.csv"));
  EXPECT_FALSE(fs::exists(d / "tradeoff" / "tradeoff.png"));
}

TEST(Plots, FigureWritesPngAndSvg) {
  if (!rotsync::report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const fs::path base = fs::temp_directory_path() / ("rotsync_fig_" + std::to_string(::getpid()));
  rotsync::report::Figure f;
  f.panels.push_back({"t", "time t (s)", "X (mm)", {{"X", {0, 1, 2}, {0, 1, 4}}}});
  ASSERT_TRUE(rotsync::report::write_figure(f, base));
  std::ifstream png(base.string() + ".png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  std::ifstream svg(base.string() + ".svg");
  std::string head((std::istreambuf_iterator<char>(svg)), {});
  EXPECT_NE(head.find("<svg"), std::string::npos);
  fs::remove(base.string() + ".png");
  fs::remove(base.string() + ".svg");
}

// cairo numbers an SVG's page group by the surfaces the process made before; a sweep's heat
// maps are drawn by several processes, so the files must not depend on that.
TEST(Plots, SvgOfAHeatMapDoesNotDependOnWhatTheProcessDrewBefore) {
  if (!rotsync::report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const fs::path base = fs::temp_directory_path() / ("rotsync_svgid_" + std::to_string(::getpid()));
  rotsync::report::HeatMap m;
  m.title = "t";
  m.z = {{1.0, -2.0}, {0.5, 3.0}};
  auto svg = [&](const std::string& name) {
    const fs::path b = base.string() + name;
    EXPECT_TRUE(rotsync::report::write_heatmap(m, b));
    std::ifstream in(b.string() + ".svg", std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    fs::remove(b.string() + ".png");
    fs::remove(b.string() + ".svg");
    return text;
  };
  const std::string first = svg("a");
  rotsync::report::Figure f;  // other surfaces made in between
  f.panels.push_back({"t", "time t (s)", "X (mm)", {{"X", {0, 1, 2}, {0, 1, 4}}}});
  ASSERT_TRUE(rotsync::report::write_figure(f, base.string() + "f"));
  fs::remove(base.string() + "f.png");
  fs::remove(base.string() + "f.svg");
  const std::string second = svg("b");
  EXPECT_NE(first.find("<svg"), std::string::npos);
  EXPECT_EQ(first, second);
}

TEST(Plots, ReadTableNamesLineAndColumnOfBadCell) {
  const fs::path p =
      fs::temp_directory_path() / ("rotsync_tab_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(p) << "a,b\n1,2\n3,x\n";
  auto t = rotsync::report::read_table(p);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().where.line, 3);
  EXPECT_EQ(t.error().where.column, 3);
  fs::remove(p);
}

}  // namespace

namespace {

TEST(Plots, ResultsDirectoryAsObjectWithRunsIsPlottedAndEmptyOneIsAnError) {
  if (!rotsync::report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const fs::path d = fs::temp_directory_path() / ("rotsync_plotdir_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  {
    std::ofstream csv(d / "run_mcs.csv");
    csv << "t_s,s_ref_mm,X_cmd_mm,C_cmd_deg,contour_error_mm\n";
    for (int i = 0; i < 50; ++i)
      csv << i * 0.01 << ',' << i << ',' << i * 0.5 << ',' << i << ",0.001\n";
  }
  // The singularity test's layout: {"test": {...}, "runs": [...]}.
  std::ofstream(d / "summary.json")
      << R"({"test": {"feed_mm_per_min": 1000}, "runs": [{"scheme": "mcs", "series_csv": "run_mcs.csv"}]})";
  auto w = rotsync::report::plot_results_dir(d);
  ASSERT_TRUE(w) << w.error().to_string();
  EXPECT_TRUE(fs::exists(d / "fig_axes_run_mcs.png"));
  // No run with a time series: an error, not a silent success.
  std::ofstream(d / "summary.json") << R"({"runs": [{"scheme": "mcs"}]})";
  EXPECT_FALSE(rotsync::report::plot_results_dir(d));
  fs::remove_all(d);
}

}  // namespace
