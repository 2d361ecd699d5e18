// run::sweep's heat-map helper processes: a helper that fails fails the sweep, naming the
// helper and its exit status, and leaves no output directory (the set is written or nothing).
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_test.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/run/sweep.hpp"

namespace rotsync::run {
namespace {

SweepRequest two_runs(const std::filesystem::path& out) {
  SweepRequest r;
  r.spec.machines = {kinematics::paper_machine()};
  r.spec.filters = {smoothing::FilterConfig{}};
  testpiece::ReversalConfig slow, fast;
  slow.feed_mm_min = 3060.0;
  fast.feed_mm_min = 9180.0;
  r.spec.tests = {{slow, fast}};
  r.spec.schemes = {smoothing::Scheme::Mcs};
  r.spec.threads = 2;
  r.labels = {"default"};
  r.out = out;
  return r;
}

TEST(SweepHelpers, AFailingHelperFailsTheSweepAndWritesNothing) {
  if (!report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const test::TempDir d("sweep_helper_fails");
  SweepRequest r = two_runs(d / "out");
  r.plot_helper = "/bin/false";  // exits 1 whatever it is given
  const auto got = sweep(r);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("heat-map helper '/bin/false' failed (exit status 1)"),
            std::string::npos)
      << got.error().message;
  EXPECT_FALSE(std::filesystem::exists(d / "out"));
}

TEST(SweepHelpers, AHelperThatCannotStartIsAnErrorNamingIt) {
  if (!report::plots_available()) GTEST_SKIP() << "built without PLplot";
  const test::TempDir d("sweep_helper_missing");
  SweepRequest r = two_runs(d / "out");
  r.plot_helper = d / "no-such-binary";
  const auto got = sweep(r);
  ASSERT_FALSE(got);
  EXPECT_NE(got.error().message.find("no-such-binary"), std::string::npos) << got.error().message;
  EXPECT_FALSE(std::filesystem::exists(d / "out"));
}

}  // namespace
}  // namespace rotsync::run
