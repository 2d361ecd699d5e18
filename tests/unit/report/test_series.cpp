// Time series writers: the CSV row equals printf-style formatting by fmt (the reference the
// fast formatter replaced), byte for byte; .npz archives round-trip through the zip reader
// across block boundaries; decimation keeps every n-th cycle.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <span>
#include <sstream>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/report/npz.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/series.hpp"

namespace fs = std::filesystem;
using namespace rotsync;

namespace {

/// The row as fmt formats it with the documented printf conventions.
std::string reference_row(const Sample& s, bool actual) {
  std::string out;
  auto it = std::back_inserter(out);
  auto axes = [&](const Axes5& a) {
    fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9f},{:.9f}", a[0], a[1], a[2], rad_to_deg(a[3]),
                   rad_to_deg(a[4]));
  };
  fmt::format_to(it, "{:.6f},{:.9g}", s.t_s, s.s_ref_mm);
  axes(s.ref);
  axes(s.cmd);
  fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9e},{:.9e}", s.tip.x(), s.tip.y(), s.tip.z(),
                 s.error_mm, s.distance_mm);
  if (actual) {
    axes(s.act);
    fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9e},{:.9e}", s.tip_act.x(), s.tip_act.y(),
                   s.tip_act.z(), s.error_act_mm, s.distance_act_mm);
  }
  fmt::format_to(it, ",{}", s.line);  // the program line, last
  return out + "\n";
}

Sample random_sample(std::mt19937_64& rng, std::size_t i) {
  // Magnitudes from 1e-12 to 1e9, both signs, exact zeros and negative zeros, halfway cases.
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> e(-12, 9), pick(0, 11);
  auto v = [&]() -> double {
    switch (pick(rng)) {
      case 0:
        return 0.0;
      case 1:
        return -0.0;
      case 2:
        return 0.0000005 * (1 + pick(rng));  // ties of %.6f in decimal, not in binary
      case 3:
        return std::ldexp(1.0, e(rng) * 3);  // exact powers of two
      case 4:
        return (2 * pick(rng) + 1) / 1024.0 * (pick(rng) < 5 ? 1 : -1);  // %.9f ties
      case 5:
        return (2 * pick(rng) + 1) / 128.0;  // %.6f ties
      case 6: {  // %.9e / %.9g carries: 9.9999999995e-7 rounds to 1.000000000e-06
        const double c = (pick(rng) < 5 ? 9.9999999995 : 9.99999999949999) * std::pow(10.0, e(rng));
        return pick(rng) < 3   ? std::nextafter(c, 0.0)
               : pick(rng) < 5 ? c
                               : std::nextafter(c, 1e300);
      }
      case 7:  // any magnitude: subnormals, 1e-300, 1e300 (the std::to_chars fallbacks)
        return std::ldexp(u(rng), std::uniform_int_distribution<int>(-1074, 1023)(rng));
      default:
        return u(rng) * std::pow(10.0, e(rng));
    }
  };
  Sample s;
  s.index = i;
  s.t_s = pick(rng) < 3 ? v() : static_cast<double>(i) * 0.001;
  s.s_ref_mm = v();
  for (std::size_t k = 0; k < 5; ++k) s.ref[k] = v(), s.cmd[k] = v(), s.act[k] = v();
  s.tip = Vec3(v(), v(), v());
  s.tip_act = Vec3(v(), v(), v());
  s.error_mm = v(), s.distance_mm = std::abs(v());
  s.error_act_mm = v(), s.distance_act_mm = std::abs(v());
  return s;
}

fs::path fresh(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("rotsync_series_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

TEST(Series, CsvRowEqualsFmtReferenceByteForByte) {
  std::mt19937_64 rng(17);
  for (std::size_t i = 0; i < 20000; ++i) {
    const Sample s = random_sample(rng, i);
    for (bool actual : {false, true}) {
      std::string got;
      report::append_series_row(got, s, actual);
      ASSERT_EQ(got, reference_row(s, actual)) << "row " << i;
    }
  }
}

TEST(Series, WriterFileIsHeaderPlusRowsAndDecimates) {
  const auto m = kinematics::builtin_machine("paper-bc");
  ASSERT_TRUE(m);
  const fs::path d = fresh("csv");
  std::mt19937_64 rng(3);
  std::vector<Sample> samples;
  for (std::size_t i = 0; i < 30000; ++i) samples.push_back(random_sample(rng, i));  // > 1 MiB
  for (std::size_t every : {1u, 7u}) {
    report::SeriesOptions o;
    o.every = every;
    auto w = report::SeriesWriter::open(d, fmt::format("run{}", every), *m, true, o);
    ASSERT_TRUE(w);
    EXPECT_EQ(w->file_name(), fmt::format("run{}.csv", every));
    std::string expected = report::series_header(*m, true);
    for (std::size_t i = 0; i < samples.size(); ++i) {
      w->add(samples[i]);
      if (i % every == 0) expected += reference_row(samples[i], true);
    }
    EXPECT_FALSE(fs::exists(d / w->file_name()));  // appears only at commit
    ASSERT_TRUE(w->commit());
    EXPECT_EQ(slurp(d / w->file_name()), expected);
  }
  fs::remove_all(d);
}

TEST(Series, RepeatedValuesAreCopiedAsFmtFormatsThem) {
  // A column whose value repeats, or equals the column before, has its text copied: +0 and -0,
  // fields longer than the copied text (1e30 in %.9f) and NaN must still print as fmt prints
  // them. Rows through add_block in spans of several sizes and through add.
  const auto m = kinematics::builtin_machine("paper-bc");
  ASSERT_TRUE(m);
  const fs::path d = fresh("repeat");
  std::mt19937_64 rng(11);
  const double values[] = {0.0,     -0.0,    1e30,
                           -1e30,   0.5,     1.25e-7,
                           121.286, 121.286, std::numeric_limits<double>::quiet_NaN()};
  std::uniform_int_distribution<std::size_t> pick(0, std::size(values) - 1), keep(0, 3);
  std::vector<Sample> samples;
  Sample s = random_sample(rng, 0);
  for (std::size_t i = 0; i < 9000; ++i) {  // several blocks of the writer's thread
    auto next = [&](double& v) {
      if (keep(rng) != 0) v = values[pick(rng)];  // else the last row's value again
    };
    s.index = i;
    next(s.t_s), next(s.s_ref_mm);
    for (std::size_t k = 0; k < 5; ++k) next(s.ref[k]), next(s.cmd[k]), next(s.act[k]);
    for (std::size_t k = 0; k < 3; ++k) next(s.tip[k]), next(s.tip_act[k]);
    next(s.error_mm), next(s.distance_mm), next(s.error_act_mm), next(s.distance_act_mm);
    if (keep(rng) == 0) s.distance_mm = s.error_mm;  // the column before's value
    s.line = keep(rng) == 0 ? static_cast<int>(i) : s.line;
    samples.push_back(s);
  }
  for (bool actual : {false, true}) {
    report::SeriesOptions o;
    auto w = report::SeriesWriter::open(d, actual ? "act" : "cmd", *m, actual, o);
    ASSERT_TRUE(w);
    std::string expected = report::series_header(*m, actual);
    for (const Sample& x : samples) expected += reference_row(x, actual);
    std::span<const Sample> rest(samples);
    for (std::size_t n = 1; !rest.empty(); n = n * 7 % 3001 + 1) {
      const std::size_t take = std::min(n, rest.size());
      if (take == 1) {
        w->add(rest.front());
      } else {
        w->add_block(rest.first(take));
      }
      rest = rest.subspan(take);
    }
    ASSERT_TRUE(w->commit());
    EXPECT_EQ(slurp(d / w->file_name()), expected) << (actual ? "with" : "without") << " servo";
  }
  fs::remove_all(d);
}

TEST(Series, NpzRoundTripsAcrossBlocksAndNoneWritesNothing) {
  const auto m = kinematics::builtin_machine("paper-bc");
  ASSERT_TRUE(m);
  const fs::path d = fresh("npz");
  std::mt19937_64 rng(5);
  report::SeriesOptions o;
  o.format = report::SeriesFormat::Npz;
  o.every = 2;
  auto w = report::SeriesWriter::open(d, "run", *m, false, o);
  ASSERT_TRUE(w);
  const std::size_t n = 3 * report::NpzWriter::k_block * 2 + 123;  // 3 full blocks + a part
  std::vector<Sample> kept;
  for (std::size_t i = 0; i < n; ++i) {
    const Sample s = random_sample(rng, i);
    w->add(s);
    if (i % 2 == 0) kept.push_back(s);
  }
  ASSERT_TRUE(w->commit());
  EXPECT_EQ(w->file_name(), "run.npz");
  // Nothing but the archive: the spill file is gone.
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator{}), 1);
  auto t = report::read_npz(d / "run.npz");
  ASSERT_TRUE(t) << t.error().message;
  EXPECT_EQ(t->names, report::series_columns(*m, false));
  ASSERT_EQ(t->rows(), kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    ASSERT_EQ((*t->column("t_s"))[i], kept[i].t_s);
    ASSERT_EQ((*t->column("C_cmd_deg"))[i], rad_to_deg(kept[i].cmd[4]));
    ASSERT_EQ((*t->column("contour_error_mm"))[i], kept[i].error_mm);
  }
  // The zip's own CRCs were checked by the reader; a flipped byte is caught.
  std::string bytes = slurp(d / "run.npz");
  bytes[bytes.size() / 2] ^= 0x55;
  std::ofstream(d / "bad.npz", std::ios::binary) << bytes;
  EXPECT_FALSE(report::read_npz(d / "bad.npz"));

  o.format = report::SeriesFormat::None;
  auto none = report::SeriesWriter::open(d / "none", "run", *m, false, o);
  ASSERT_TRUE(none);
  none->add(kept[0]);
  ASSERT_TRUE(none->commit());
  EXPECT_EQ(none->file_name(), "");
  EXPECT_FALSE(fs::exists(d / "none"));
  fs::remove_all(d);
}

TEST(Series, FormatNamesAndKeys) {
  EXPECT_EQ(*report::parse_series_format("npz"), report::SeriesFormat::Npz);
  EXPECT_FALSE(report::parse_series_format("parquet"));
  EXPECT_EQ(report::series_key("a.csv"), "series_csv");
  EXPECT_EQ(report::series_key("a.npz"), "series_npz");
  EXPECT_EQ(report::series_key(""), "");
}
