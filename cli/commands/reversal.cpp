// rotsync reversal: the paper's reversal test (§2, §4) at several feeds and schemes.
#include "rotsync/run/reversal.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "commands/commands.hpp"
#include "commands/measure_common.hpp"
#include "commands/run_options.hpp"
#include "rotsync/report/reversal_report.hpp"

namespace rotsync::cli {
namespace {

struct ReversalOptions {
  ReversalTestOptions test = [] {
    ReversalTestOptions t;
    t.feed = {3060, 7120, 9180};  // the paper's three feeds
    return t;
  }();
  bool feed_limit = false;
  SimulatingOptions sim;
};

/// The request the options describe (the tests validated against the machine).
Result<run::ReversalRequest> request(const ReversalOptions& o) {
  run::ReversalRequest q;
  auto schemes = parse_schemes(o.sim.scheme);
  if (!schemes) return Unexpected{schemes.error()};
  q.schemes = *schemes;
  auto machine = o.sim.machine.resolve();
  if (!machine) return Unexpected{machine.error()};
  q.machine = std::move(*machine);
  auto sim = o.sim.smoothing.sim_config(q.machine);
  if (!sim) return Unexpected{sim.error()};
  q.sim = *sim;
  for (double f : o.test.feeds()) {
    auto t = o.test.config(f, q.machine, q.warnings.empty() ? &q.warnings : nullptr);
    if (!t) return Unexpected{t.error()};
    q.tests.push_back(*t);
  }
  const SmoothingOptions& s = o.sim.smoothing;
  if (!s.accdec.empty() || !s.axis_accdec.empty() || !s.servo.empty() || !s.axis_servo.empty()) {
    q.accdec = s.describe();
  }
  q.feed_limit = o.feed_limit;
  q.out = o.sim.out;
  q.out_name = "--out";
  return q;
}

int run(const ReversalOptions& o) {
  auto q = request(o);
  if (!q) return report_error(q.error());
  auto runs = o.sim.run.call("reversal", *q, [](const auto& r) {
    for (const auto& w : r.warnings) std::fprintf(stderr, "rotsync: warning: %s\n", w.c_str());
    return run::reversal(r);
  });
  if (!runs) return report_error(runs.error());
  std::fputs(report::reversal_table(*runs).c_str(), stdout);
  std::fputs(report::reversal_notes(*runs).c_str(), stdout);
  std::size_t n_series = 0;
  for (const auto& r : *runs) n_series += r.series_file.empty() ? 0 : 1;
  const std::filesystem::path target(o.sim.out);
  std::printf(
      "contour error along %s of the WCS (Eq. 16), mm; 'pred' = closed form "
      "(docs/math/reversal-closed-form.md)\nwrote %s and %zu time series to %s\n",
      o.test.axis == "C" ? "X" : "Z", (target / "summary.json").c_str(), n_series, target.c_str());
  return k_exit_ok;
}

void declare(CLI::App& sub, ReversalOptions& o) {
  sub.description("Simulate the reversal test (paper §2, §4) under MCS and/or WCS smoothing");
  o.test.add_to(sub, "Tool-tip feeds in the WCS, mm/min, comma-separated");
  o.sim.add_to(sub);
  sub.add_flag("--feed-limit", o.feed_limit,
               "WCS runs: also search the feed that keeps every axis within the machine's "
               "limits (simulates the test again at lower feeds)");
}

}  // namespace

void add_reversal_command(CLI::App& app, Action& action) {
  add_command(app, action, "reversal", run, declare);
}

}  // namespace rotsync::cli
