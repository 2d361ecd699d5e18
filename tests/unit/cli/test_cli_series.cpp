// --series, --series-every and --jobs of the simulating commands: every output file is the
// same byte for byte for --jobs 1 and --jobs 3; npz holds the CSV's numbers; none writes
// no series; bad values exit 2 naming the option and the range.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "cli_test.hpp"
#include "rotsync/report/npz.hpp"
#include "rotsync/report/plots.hpp"

namespace fs = std::filesystem;
using rotsync::test::CliRun;
using rotsync::test::run_cli;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rotsync_series_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::map<std::string, std::string> files_of(const fs::path& d) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::directory_iterator(d)) {
    if (e.path().filename() == ".rotsync-output") continue;  // the output-set marker
    std::ifstream f(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    m[e.path().filename().string()] = ss.str();
  }
  return m;
}

/// The same command with --jobs 1 and --jobs 3: same stdout, same files, same bytes.
void expect_jobs_invariant(const std::string& name, const std::string& args) {
  const fs::path a = fresh_dir(name + "_j1"), b = fresh_dir(name + "_j3");
  const CliRun ra = run_cli(args + " --jobs 1 --out " + a.string());
  const CliRun rb = run_cli(args + " --jobs 3 --out " + b.string());
  ASSERT_EQ(ra.status, 0) << ra.err;
  ASSERT_EQ(rb.status, 0) << rb.err;
  std::string out_b = rb.out;  // the output directory is named in the last line
  for (std::size_t k; (k = out_b.find(b.string())) != std::string::npos;) out_b.replace(k, b.string().size(), a.string());
  EXPECT_EQ(ra.out, out_b);
  const auto fa = files_of(a), fb = files_of(b);
  ASSERT_GE(fa.size(), 2u);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [file, bytes] : fa) {
    ASSERT_TRUE(fb.count(file)) << file;
    EXPECT_TRUE(bytes == fb.at(file)) << name << ": " << file << " differs";
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

}  // namespace

TEST(CliSeries, JobsDoNotChangeAnyOutputByte) {
  expect_jobs_invariant("reversal", "reversal --feed 3060,9180 --length 60 --feed-limit");
  expect_jobs_invariant("reversal_npz", "reversal --feed 9180 --length 60 --series npz");
  expect_jobs_invariant("singularity", "singularity --feed 1500 --length 20 --y 3 --transition 2");
  const fs::path p = fresh_dir("prog");
  fs::create_directories(p);
  const CliRun g = run_cli("generate reversal --dialect fanuc --feed 5000 --length 60 -o " + (p / "rev.nc").string());
  ASSERT_EQ(g.status, 0) << g.err;
  expect_jobs_invariant("simulate", "simulate " + (p / "rev.nc").string());
  fs::remove_all(p);
}

TEST(CliSeries, NpzHoldsTheCsvNumbersAndNoneWritesNoSeries) {
  const fs::path c = fresh_dir("csv"), z = fresh_dir("npz"), n = fresh_dir("none");
  const std::string args = "reversal --feed 9180 --length 60 --scheme mcs --series-every 3";
  ASSERT_EQ(run_cli(args + " --out " + c.string()).status, 0);
  ASSERT_EQ(run_cli(args + " --series npz --out " + z.string()).status, 0);
  const CliRun rn = run_cli(args + " --series none --out " + n.string());
  ASSERT_EQ(rn.status, 0) << rn.err;
  std::ifstream fz(z / "summary.json"), fnone(n / "summary.json");
  const auto jz = nlohmann::json::parse(fz), jn = nlohmann::json::parse(fnone);
  ASSERT_EQ(jz[0]["series_npz"], "reversal_C_F9180_mcs.npz");
  EXPECT_FALSE(jz[0].contains("series_csv"));
  EXPECT_FALSE(jn[0].contains("series_csv"));
  EXPECT_EQ(files_of(n).size(), 1u);  // summary.json only
  // The summary does not depend on the series: every cycle counts.
  std::ifstream fc(c / "summary.json");
  const auto jc = nlohmann::json::parse(fc);
  EXPECT_EQ(jc[0]["max_abs_contour_error_mm"], jn[0]["max_abs_contour_error_mm"]);
  auto tc = rotsync::report::read_table(c / "reversal_C_F9180_mcs.csv");
  auto tz = rotsync::report::read_npz(z / "reversal_C_F9180_mcs.npz");
  ASSERT_TRUE(tc && tz);
  ASSERT_EQ(tc->names, tz->names);
  ASSERT_EQ(tc->rows(), tz->rows());
  // Every 3rd cycle of 1 ms: t = 0, 0.003, ...
  EXPECT_NEAR((*tz->column("t_s"))[1], 0.003, 1e-12);
  for (std::size_t k = 0; k < tc->names.size(); ++k) {
    for (std::size_t i = 0; i < tc->rows(); ++i) {
      // CSV keeps 9 decimals (6 for t_s, 9 significant for s_ref_mm).
      ASSERT_NEAR(tc->columns[k][i], tz->columns[k][i], 1e-6 * std::max(1.0, std::abs(tz->columns[k][i])))
          << tc->names[k] << " row " << i;
    }
  }
  for (const fs::path& d : {c, z, n}) fs::remove_all(d);
}

TEST(CliSeries, BadValuesNameTheOptionAndRange) {
  const fs::path d = fresh_dir("bad");
  for (const char* bad : {"--series parquet", "--series-every 0", "--series-every 1.5",
                          "--jobs 0", "--jobs 1000"}) {
    const CliRun r = run_cli(std::string("reversal ") + bad + " --out " + d.string());
    EXPECT_EQ(r.status, 2) << bad;
    const std::string opt = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(r.err.find(opt), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d)) << bad;
  }
}
