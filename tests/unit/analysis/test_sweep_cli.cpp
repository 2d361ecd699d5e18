// rotsync sweep: every combination in the table, steps equal to the closed form, the same
// table on one thread as on several, no progress output when stderr is not a terminal.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_test.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/report/plots.hpp"

namespace {
namespace fs = std::filesystem;

using rotsync::test::run_cli;
using rotsync::test::slurp;
using rotsync::test::TempDir;

TEST(SweepCli, TableCoversTheGridAndStepsMatchTheClosedForm) {
  const TempDir d("sweep");
  const std::string args =
      "sweep --feed 3060,9180 --firs '0.1,0.064;0.05' --scheme both --no-plots";
  const auto one = run_cli(args + " --jobs 1 --out " + d.str("a"));
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(one.err, "");  // a short run: no progress (docs/progress.md)
  const auto three = run_cli(args + " --jobs 3 --out " + d.str("b"));
  ASSERT_EQ(three.status, 0) << three.err;
  EXPECT_EQ(slurp(d / "a" / "sweep.csv"), slurp(d / "b" / "sweep.csv"));
  const auto runs = nlohmann::json::parse(slurp(d / "a" / "summary.json"));
  ASSERT_EQ(runs.size(), 2u * 2u * 2u);
  int mcs = 0;
  for (const auto& r : runs) {
    if (r["scheme"] != "mcs") continue;
    ++mcs;
    const std::string fir = r["filter"];
    const auto filter = fir == "0.05"
                            ? rotsync::smoothing::moving_average_chain({0.05}, 0.001)
                            : rotsync::smoothing::moving_average_chain({0.1, 0.064}, 0.001);
    const double F = r["feed_mm_per_min"].get<double>() / 60.0;
    const double w = rotsync::deg_to_rad(45.0) / (91.8 / F);
    const auto p = rotsync::analysis::predict_reversal(F, w, 121.286, filter);
    EXPECT_NEAR(r["step_mm"].get<double>(), p.step_mm, 1e-6) << fir << " F" << F;
  }
  EXPECT_EQ(mcs, 4);
}

/// Fields of one CSV line (RFC 4180 quoting).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"', ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

TEST(SweepCli, RecordsAreThoseOfReversalRunSeparatelyAndTheCsvSaysTheSame) {
  // Two machines whose C turns opposite ways (steps of both signs), two filters, both schemes.
  const TempDir d("sweep_vs_reversal");
  const std::vector<std::string> machines{"paper-bc", "linuxcnc-xyzbc-trt"};
  const std::vector<std::string> firs{"0.1,0.064", "0.05"};
  const auto sw = run_cli(
      "sweep --feed 3060,9180 --firs '0.1,0.064;0.05' --scheme both --no-plots "
      "--machine paper-bc,linuxcnc-xyzbc-trt --out " +
      d.str("s"));
  ASSERT_EQ(sw.status, 0) << sw.err;
  const auto runs = nlohmann::json::parse(slurp(d / "s" / "summary.json"));
  ASSERT_EQ(runs.size(), 16u);
  std::size_t k = 0;
  int negative = 0, positive = 0;
  for (const auto& m : machines) {
    for (const auto& f : firs) {
      const fs::path out = d / ("r_" + m + "_" + std::to_string(k));
      const auto rv = run_cli("reversal --feed 3060,9180 --fir " + f +
                              " --scheme both --series none "
                              "--machine " +
                              m + " --out " + out.string());
      ASSERT_EQ(rv.status, 0) << rv.err;
      const auto ref = nlohmann::json::parse(slurp(out / "summary.json"));
      ASSERT_EQ(ref.size(), 4u);
      for (const auto& want : ref) {
        const auto& got = runs[k++];
        EXPECT_EQ(got["filter"], f);
        for (const auto& [key, value] : want.items()) {
          ASSERT_TRUE(got.contains(key)) << key;
          EXPECT_EQ(got[key], value) << m << " " << f << " " << key;
        }
        for (const auto& [key, value] : got.items()) {
          EXPECT_TRUE(want.contains(key) || key == "filter") << "sweep only: " << key;
        }
        EXPECT_TRUE(got["cycle_s"].is_number());
        EXPECT_TRUE(got["fir_s"].is_array() && got["fir_s"][0].is_number());
        EXPECT_TRUE(got["warnings"].is_array());
        if (got["scheme"] == "mcs") (got["step_mm"].get<double>() < 0 ? negative : positive)++;
      }
    }
  }
  EXPECT_EQ(negative, 4);
  EXPECT_EQ(positive, 4);
  // sweep.csv: the same numbers (9 significant digits), an axis column, empty where null.
  std::istringstream csv(slurp(d / "s" / "sweep.csv"));
  std::string line;
  std::getline(csv, line);
  const auto header = csv_fields(line);
  auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  std::size_t row = 0;
  int with_warnings = 0;
  while (std::getline(csv, line)) {
    const auto f = csv_fields(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    const auto& r = runs[row++];
    EXPECT_EQ(f[col("machine")], r["machine"]);
    EXPECT_EQ(f[col("axis")], r["axis"]);
    EXPECT_EQ(f[col("filter")], r["filter"]);
    EXPECT_EQ(f[col("scheme")], r["scheme"]);
    for (const char* key :
         {"feed_mm_per_min", "omega_deg_per_min", "x0_mm", "max_abs_contour_error_mm",
          "plateau_before_mm", "plateau_after_mm", "step_mm", "plateau_before_spread_mm"}) {
      const double v = r[key].get<double>();
      EXPECT_NEAR(std::stod(f[col(key)]), v, 1e-8 * std::abs(v) + 1e-300) << key;
    }
    EXPECT_NEAR(std::stod(f[col("predicted_step_mm")]), r["predicted"]["step_mm"].get<double>(),
                1e-9);
    std::string w;  // the JSON's warnings (here the axis-limit violations of the loads)
    for (const auto& x : r["warnings"]) w += (w.empty() ? "" : "; ") + x.get<std::string>();
    EXPECT_EQ(f[col("warnings")], w);
    with_warnings += w.empty() ? 0 : 1;
  }
  EXPECT_EQ(row, runs.size());
  EXPECT_GT(with_warnings, 0);  // the 0.05 s filter at F9180 exceeds paper-bc's jerk limits
}

TEST(SweepCli, WarningsAreKeptInEveryOutput) {
  // ac-table's A travels to 30 deg: the default 45 deg peak is clamped with --allow-travel.
  const TempDir d("sweep_warn");
  const auto sw = run_cli(
      "sweep --machine ac-table --axis A --allow-travel --feed 9180 --firs 0.05 "
      "--scheme mcs --no-plots --out " +
      d.str("s"));
  ASSERT_EQ(sw.status, 0) << sw.err;
  EXPECT_NE(sw.err.find("clamped to 30 deg"), std::string::npos) << sw.err;
  const auto runs = nlohmann::json::parse(slurp(d / "s" / "summary.json"));
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0]["axis"], "A");
  EXPECT_NEAR(runs[0]["peak_deg"].get<double>(), 30.0, 1e-9);
  ASSERT_FALSE(runs[0]["warnings"].empty());
  EXPECT_NE(runs[0]["warnings"][0].get<std::string>().find("clamped to 30 deg"), std::string::npos);
  EXPECT_NE(slurp(d / "s" / "sweep.csv").find("clamped to 30 deg"), std::string::npos);
  EXPECT_TRUE(runs[0].contains("axis_loads"));
  // Without --allow-travel the same sweep is refused before it runs.
  const auto no = run_cli(
      "sweep --machine ac-table --axis A --feed 9180 --firs 0.05 --scheme mcs "
      "--no-plots --out " +
      d.str("t"));
  EXPECT_EQ(no.status, 2) << no.err;
  EXPECT_FALSE(fs::exists(d / "t"));
}

/// The fill colours (0..1) of an SVG written by PLplot's cairo driver: "fill:rgb(R%,G%,B%)".
std::vector<std::array<double, 3>> svg_fills(const std::string& svg) {
  std::vector<std::array<double, 3>> out;
  const std::string key = "fill:rgb(";
  for (std::size_t k = svg.find(key); k != std::string::npos; k = svg.find(key, k + 1)) {
    std::array<double, 3> c{};
    if (std::sscanf(svg.c_str() + k + key.size(), "%lf%%,%lf%%,%lf%%", &c[0], &c[1], &c[2]) == 3) {
      out.push_back({c[0] / 100, c[1] / 100, c[2] / 100});
    }
  }
  return out;
}

TEST(SweepCli, HeatMapsColourOppositeStepsWithOppositeEndsOfOneScale) {
  if (!rotsync::report::plots_available()) GTEST_SKIP() << "built without PLplot";
  // One cell per map: the paper's step, -470 um on paper-bc, +470 um on linuxcnc-xyzbc-trt
  // (its C turns the other way). Before: -470 was drawn white and +470 red.
  const TempDir d("sweep_maps");
  const auto sw = run_cli(
      "sweep --feed 9180 --firs 0.1,0.064 --scheme both "
      "--machine paper-bc,linuxcnc-xyzbc-trt --out " +
      d.str("s"));
  ASSERT_EQ(sw.status, 0) << sw.err;
  // The two maps share one scale, so they differ only in the cell: the fills of one that the
  // other lacks (multisets) are the cell's colour, the blue and the red end of the map.
  auto minus = [](std::vector<std::array<double, 3>> x, std::vector<std::array<double, 3>> y) {
    std::sort(x.begin(), x.end());
    std::sort(y.begin(), y.end());
    std::vector<std::array<double, 3>> out;
    std::set_difference(x.begin(), x.end(), y.begin(), y.end(), std::back_inserter(out));
    return out;
  };
  auto near = [](const std::array<double, 3>& c, const std::array<double, 3>& want) {
    for (int i = 0; i < 3; ++i) {
      if (std::abs(c[i] - want[i]) > 1.5 / 255) return false;
    }
    return true;
  };
  const std::array<double, 3> blue{0.23, 0.30, 0.75}, red{0.71, 0.02, 0.15};
  const auto neg = svg_fills(slurp(d / "s" / "heatmap_step_mcs_paper-bc.svg"));
  const auto pos = svg_fills(slurp(d / "s" / "heatmap_step_mcs_linuxcnc-xyzbc-trt.svg"));
  const auto only_neg = minus(neg, pos), only_pos = minus(pos, neg);
  ASSERT_EQ(only_neg.size(), 1u);
  ASSERT_EQ(only_pos.size(), 1u);
  EXPECT_TRUE(near(only_neg[0], blue))
      << only_neg[0][0] << " " << only_neg[0][1] << " " << only_neg[0][2];
  EXPECT_TRUE(near(only_pos[0], red))
      << only_pos[0][0] << " " << only_pos[0][1] << " " << only_pos[0][2];
  // WCS: no step (below 1 nm): the cell is the scale's centre, white.
  const auto wcs = svg_fills(slurp(d / "s" / "heatmap_step_wcs_paper-bc.svg"));
  const auto only_wcs = minus(wcs, pos);
  ASSERT_EQ(only_wcs.size(), 1u);
  EXPECT_TRUE(near(only_wcs[0], {1.0, 1.0, 1.0}));
}

TEST(SweepCli, InterruptedSweepLeavesNoPartialFiles) {
  // Four runs of 1.5e7-3e7 cycles each on two threads take seconds; SIGTERM at several moments
  // (during the runs, and later while the table and heat maps are written) must leave no
  // temporary file, and every file that is there must be complete.
  for (const double delay_s : {0.5, 1.0, 1.5, 2.0, 2.5, 3.0}) {
    const TempDir tmp("sweep_int");
    const fs::path d = tmp / "out";
    const int st = rotsync::test::run_shell(
        "timeout -s TERM " + std::to_string(delay_s) + " " + rotsync::test::cli() +
        " sweep --feed 2,4 --length 1000 --firs '0.1;0.05' --scheme mcs --jobs 2 --out " +
        d.string() + " >/dev/null 2>&1");
    if (delay_s == 0.5) {
      ASSERT_EQ(st, 124) << "the sweep finished before the signal: make it longer";
    }
    if (fs::exists(d)) {
      for (const auto& e : fs::recursive_directory_iterator(d)) {
        if (e.is_directory()) continue;
        EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos)
            << "left behind: " << e.path();
        if (e.path().filename() == "summary.json") {
          EXPECT_TRUE(nlohmann::json::accept(slurp(e.path()))) << e.path();
        }
      }
    }
    if (st != 124) break;  // the sweep completed: later signals change nothing
  }
}

}  // namespace
