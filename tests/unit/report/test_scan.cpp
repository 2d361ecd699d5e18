// Scan reading as sensors export them (report/scan.hpp): headers, layouts, separators,
// invalid markers, blanks, rows in any order; and the example exports of tests/data/scans/
// through the CLI against the closed forms / independent fits in their expected.json.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "rotsync/report/scan.hpp"
#include "cli_test.hpp"

namespace rotsync::report {
namespace {
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Scan, ReadsPointsAndRowsFormats) {
  ScanOptions o;
  o.format = ScanFormat::Points;
  auto pts = parse_scan("x y z\n0 0 1\n1 0 2\n2 0 3\n0 1 5\n1 1 5\n2 1 5\n", "scan", o);
  ASSERT_TRUE(pts) << pts.error().to_string();
  ASSERT_EQ(pts->size(), 2u);
  EXPECT_EQ((*pts)[1].source_line, 5);
  EXPECT_DOUBLE_EQ((*pts)[1].y_mm, 1.0);
  o.format = ScanFormat::Rows;
  o.dx_mm = 0.25;
  o.z_unit_mm = 1e-3;
  auto rows = parse_scan("# um\n1 2 3 4\n5,6,7,8\n", "scan", o);
  ASSERT_TRUE(rows);
  ASSERT_EQ(rows->size(), 2u);
  EXPECT_DOUBLE_EQ((*rows)[1].x_mm[3], 0.75);
  EXPECT_DOUBLE_EQ((*rows)[1].z_mm[3], 0.008);
}

TEST(Scan, ErrorsNameLineAndColumn) {
  ScanOptions o;
  auto r = parse_scan("0 0 1\n1 0 x\n", "scan.txt", o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().where.line, 2);
  EXPECT_EQ(r.error().where.column, 5);
  auto r2 = parse_scan("0 0 1\n1 0\n", "scan.txt", o);
  ASSERT_FALSE(r2);
  EXPECT_EQ(r2.error().where.line, 2);
  EXPECT_NE(r2.error().message.find("expected 3"), std::string::npos);
  auto r3 = parse_scan("x,z\n-99999.9999,nan\n", "scan.txt", o);  // nothing valid
  ASSERT_FALSE(r3);
  EXPECT_NE(r3.error().message.find("no valid point"), std::string::npos) << r3.error().message;
}

TEST(Scan, AutoLayoutHeadersAndSeparators) {
  ScanOptions o;
  auto xz = parse_scan_data("Sensor,SI-F10\nSampling,1,ms\nX,Z\n0,1\n1,2\n2,3\n", "s", o);
  ASSERT_TRUE(xz) << xz.error().to_string();
  EXPECT_EQ(xz->format, ScanFormat::Xz);
  EXPECT_EQ(xz->separator, ScanSeparator::Comma);
  EXPECT_EQ(xz->header_lines, 3);
  ASSERT_EQ(xz->profiles.size(), 1u);
  EXPECT_EQ(xz->profiles[0].z_mm, (std::vector<double>{1, 2, 3}));
  // Semicolons with a decimal comma; an explicit skip of a numeric header line.
  o.skip_rows = 1;
  auto dc = parse_scan_data("1000\n0,5;1,25\n1,5;-2,5\n2,5;3\n", "s", o);
  ASSERT_TRUE(dc) << dc.error().to_string();
  EXPECT_TRUE(dc->decimal_comma);
  EXPECT_EQ(dc->profiles[0].x_mm, (std::vector<double>{0.5, 1.5, 2.5}));
  EXPECT_EQ(dc->profiles[0].z_mm, (std::vector<double>{1.25, -2.5, 3.0}));
  // Without the skip, "1000" is a one-column data line and "0,5;1,25" does not fit it.
  o.skip_rows.reset();
  EXPECT_FALSE(parse_scan_data("1000\n0,5;1,25\n", "s", o));
}

TEST(Scan, MarkersAndBlanksAreDroppedWithoutShiftingPositions) {
  ScanOptions o;
  o.dx_mm = 0.5;
  o.x0_mm = 10.0;
  auto c = parse_scan_data("z\n1\n-99999.9999\nNaN\n4\n\n5\n", "s", o);  // the empty line is no row
  ASSERT_TRUE(c) << c.error().to_string();
  EXPECT_EQ(c->format, ScanFormat::Column);
  EXPECT_EQ(c->invalid_points, 1u);
  EXPECT_EQ(c->blank_points, 1u);
  EXPECT_EQ(c->profiles[0].x_mm, (std::vector<double>{10.0, 11.5, 12.0}));
  // Rows: a blank field between separators keeps its place; a trailing separator is none.
  auto r = parse_scan_data("1;2;;4;99999.9999;6;\n", "s", o);
  ASSERT_TRUE(r) << r.error().to_string();
  EXPECT_EQ(r->format, ScanFormat::Rows);
  EXPECT_EQ(r->profiles[0].x_mm, (std::vector<double>{10.0, 10.5, 11.5, 12.5}));
  EXPECT_EQ(r->profiles[0].blank_points, 1u);
  EXPECT_EQ(r->profiles[0].invalid_points, 1u);
  // A custom marker; none at all makes the default marker a height (and out of nothing).
  o.invalid = {-1.0};
  auto m = parse_scan_data("0 -1\n1 2\n2 3\n", "s", o);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->points, 2u);
  o.invalid.clear();
  auto n = parse_scan_data("0 -99999.9999\n1 2\n", "s", o);
  ASSERT_TRUE(n);
  EXPECT_EQ(n->points, 2u);
}

TEST(Scan, PointsInAnyOrderGroupByYWithinTheTolerance) {
  ScanOptions o;
  o.y_tolerance_mm = 0.01;
  auto d = parse_scan_data("2 5.003 7\n0 0.002 1\n1 4.998 6\n1 -0.001 2\n0 5.001 nan\n2 0 3\n0 5 5\n", "s", o);
  ASSERT_TRUE(d) << d.error().to_string();
  ASSERT_EQ(d->profiles.size(), 2u);
  EXPECT_EQ(d->profiles[0].x_mm, (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(d->profiles[0].z_mm, (std::vector<double>{1, 2, 3}));
  EXPECT_NEAR(d->profiles[0].y_mm, (0.002 - 0.001 + 0.0) / 3, 1e-15);
  EXPECT_EQ(d->profiles[1].z_mm, (std::vector<double>{5, 6, 7}));
  EXPECT_EQ(d->profiles[1].blank_points, 1u);
  EXPECT_EQ(d->profiles[1].source_line, 1);
  o.y_tolerance_mm = 0.0;  // every distinct y its own profile
  auto e = parse_scan_data("0 0 1\n1 0.001 2\n", "s", o);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->profiles.size(), 2u);
}

TEST(ScanCli, ExampleExportsAgainstTheirIndependentExpectedValues) {
  const fs::path dir = fs::path(ROTSYNC_SOURCE_DIR) / "tests" / "data" / "scans";
  const auto expected = nlohmann::json::parse(slurp(dir / "expected.json"));
  ASSERT_EQ(expected.size(), 4u);
  const fs::path out = fs::temp_directory_path() / ("rotsync_scans_" + std::to_string(::getpid()));
  for (const auto& [file, e] : expected.items()) {
    fs::remove_all(out);
    const auto run = test::run_cli("surface " + (dir / file).string() + " " + e["args"].get<std::string>() +
                                   " --out " + out.string());
    ASSERT_EQ(run.status, 0) << file << ": " << run.err;
    const auto got = nlohmann::json::parse(slurp(out / "surface_summary.json"));
    ASSERT_EQ(got.size(), e["profiles"].size()) << file;
    std::size_t points = 0, invalid = 0, blank = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const auto& g = got[i];
      const auto& x = e["profiles"][i];
      EXPECT_EQ(g["scan_layout"], e["layout"]) << file;
      EXPECT_EQ(g["header_lines"], e["header_lines"]) << file;
      EXPECT_NEAR(g["y_mm"].get<double>(), x["y_mm"].get<double>(), 1e-12) << file;
      EXPECT_NEAR(g["step_mm"].get<double>(), x["step_mm"].get<double>(), 1e-9) << file << " profile " << i;
      if (x.contains("straightness_mm")) {
        EXPECT_NEAR(g["straightness_ls_mm"].get<double>(), x["straightness_mm"].get<double>(), 1e-9) << file;
        EXPECT_NEAR(g["straightness_mz_mm"].get<double>(), x["straightness_mm"].get<double>(), 1e-9) << file;
      }
      points += g["points"].get<std::size_t>();
      invalid += g["invalid_points"].get<std::size_t>();
      blank += g["blank_points"].get<std::size_t>();
      if (e.contains("outlier_x_mm")) {
        EXPECT_EQ(g["outlier_x_mm"], e["outlier_x_mm"]) << file;
      } else {
        EXPECT_EQ(g["outliers_rejected"], 0) << file;
      }
    }
    EXPECT_EQ(points, e["points"].get<std::size_t>()) << file;
    EXPECT_EQ(invalid, e["invalid_points"].get<std::size_t>()) << file;
    EXPECT_EQ(blank, e["blank_points"].get<std::size_t>()) << file;
  }
  // Without rejection the outliers bias the step by their independent least-squares amount.
  fs::remove_all(out);
  const auto& o = expected["outliers_semicolon.csv"];
  ASSERT_EQ(test::run_cli("surface " + (dir / "outliers_semicolon.csv").string() + " --transition 2 --out " +
                          out.string()).status, 0);
  const auto got = nlohmann::json::parse(slurp(out / "surface_summary.json"));
  EXPECT_NEAR(got[0]["step_mm"].get<double>(), o["profiles"][0]["step_without_rejection_mm"].get<double>(), 1e-9);
  fs::remove_all(out);
}

TEST(ScanCli, OneColumnNeedsAPitchAndBadOptionsExitTwo) {
  const fs::path dir = fs::path(ROTSYNC_SOURCE_DIR) / "tests" / "data" / "scans";
  const fs::path out = fs::temp_directory_path() / ("rotsync_scans_bad_" + std::to_string(::getpid()));
  auto r = test::run_cli("surface " + (dir / "column_pitch.txt").string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--pitch"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (const char* bad : {"--outliers mad:0", "--outliers huber", "--separator pipe", "--skip-rows -1",
                          "--y-tol -1", "--invalid abc", "--format csv"}) {
    auto b = test::run_cli("surface " + (dir / "keyence_xz.csv").string() + " " + bad + " --out " + out.string());
    EXPECT_EQ(b.status, 2) << bad << ": " << b.err;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

}  // namespace
}  // namespace rotsync::report
