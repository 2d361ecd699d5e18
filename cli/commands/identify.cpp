// rotsync identify: effective smoothing of a control from reversal tests at one or more feeds
// (run::identify, analysis/identify.hpp).
#include "rotsync/run/identify.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <utility>

#include "commands/commands.hpp"
#include "rotsync/report/identify_report.hpp"
#include "rotsync/types.hpp"

namespace rotsync::cli {
namespace {

struct IdentifyOptions {
  std::vector<double> step, feed, omega, x0 = {121.286}, before, after;  ///< mm, mm/min, deg/min
  double step_u = 0.005, plateau_u = 0.005, feed_u = 0, omega_u = 0;
  std::vector<double> tilt_before, tilt_after;  ///< mm/mm
  std::optional<double> tilt_u;                 ///< mm/mm
  std::vector<std::string> summaries;
  std::string scheme = "mcs";
  std::string out;
};

/// A list option that may give one value for all tests or one per test.
Result<std::vector<double>> per_test(const std::string& opt, const std::vector<double>& v,
                                     std::size_t n, double lo = -HUGE_VAL, double hi = HUGE_VAL,
                                     std::string_view unit = {}) {
  // The library's range in the option's units (its message would name its field in mm/s).
  for (double x : v) {
    if (!(x >= lo && x <= hi)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("{}: each value must be in [{}, {}] {} (got {})", opt,
                              number_text(lo), number_text(hi), unit, number_text(x)));
    }
  }
  if (v.size() == 1) return std::vector<double>(n, v.front());
  if (v.size() != n) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("{}: give 1 value or one per test ({}), got {}", opt, n, v.size()));
  }
  return v;
}

/// Both lists of a pair (--before/--after, --tilt-before/--tilt-after) per test, or neither.
Result<std::optional<std::pair<std::vector<double>, std::vector<double>>>> per_test_pair(
    const char* a_opt, const std::vector<double>& a, const char* b_opt,
    const std::vector<double>& b, std::size_t n) {
  using Pair = std::pair<std::vector<double>, std::vector<double>>;
  if (a.empty() && b.empty()) return std::optional<Pair>{};
  if (a.empty() || b.empty()) {
    return fail(ErrorCode::InvalidArgument, fmt::format("give both {} and {}", a_opt, b_opt));
  }
  auto va = per_test(a_opt, a, n);
  if (!va) return Unexpected{va.error()};
  auto vb = per_test(b_opt, b, n);
  if (!vb) return Unexpected{vb.error()};
  return std::optional<Pair>{Pair{std::move(*va), std::move(*vb)}};
}

/// The tests given by --step and its lists (ranges are the library's, analysis::identify).
Result<std::vector<analysis::ReversalObservation>> observations(const IdentifyOptions& o) {
  const std::size_t n = o.step.size();
  if (n == 0) return std::vector<analysis::ReversalObservation>{};
  if (o.feed.empty() || o.omega.empty()) {
    return fail(ErrorCode::InvalidArgument, "--step needs --feed (mm/min) and --omega (deg/min)");
  }
  auto feeds = per_test("--feed", o.feed, n, 6e-4, 6e6, "mm/min");
  if (!feeds) return Unexpected{feeds.error()};
  auto omegas = per_test("--omega", o.omega, n, 3.5e-6, 3.4e6, "deg/min");
  if (!omegas) return Unexpected{omegas.error()};
  auto x0 = per_test("--x0", o.x0, n);
  if (!x0) return Unexpected{x0.error()};
  auto plateaus = per_test_pair("--before", o.before, "--after", o.after, n);
  if (!plateaus) return Unexpected{plateaus.error()};
  if ((!o.tilt_before.empty() && !o.tilt_after.empty()) && !o.tilt_u) {
    return fail(ErrorCode::InvalidArgument,
                "--tilt-before/--tilt-after need --tilt-u (the standard uncertainty of each "
                "tilt, mm/mm)");
  }
  auto tilts = per_test_pair("--tilt-before", o.tilt_before, "--tilt-after", o.tilt_after, n);
  if (!tilts) return Unexpected{tilts.error()};
  std::vector<analysis::ReversalObservation> obs(n);
  for (std::size_t i = 0; i < n; ++i) {
    analysis::ReversalObservation& ob = obs[i];
    ob.feed_mm_s = mm_per_min_to_mm_per_s((*feeds)[i]);
    ob.omega_rad_s = deg_to_rad((*omegas)[i]) / 60.0;
    ob.offset_mm = (*x0)[i];
    ob.step_mm = o.step[i];
    if (*plateaus)
      ob.plateau_before_mm = (*plateaus)->first[i], ob.plateau_after_mm = (*plateaus)->second[i];
    if (*tilts)
      ob.tilt_before = (*tilts)->first[i], ob.tilt_after = (*tilts)->second[i],
      ob.tilt_u = *o.tilt_u;
  }
  return obs;
}

int run(const IdentifyOptions& o) {
  auto obs = observations(o);
  if (!obs) return report_error(obs.error());
  if (obs->empty() && o.summaries.empty()) {
    return report_error(
        Error{ErrorCode::InvalidArgument, "give --step/--feed/--omega or --summary FILE"});
  }
  run::IdentifyRequest q;
  q.observations = std::move(*obs);
  q.summaries.assign(o.summaries.begin(), o.summaries.end());
  q.scheme = o.scheme;
  q.tilt_u = o.tilt_u.value_or(0.0);
  q.step_u_mm = o.step_u;
  q.plateau_u_mm = o.plateau_u;
  q.feed_u_rel = o.feed_u;
  q.omega_u_rel = o.omega_u;
  q.out = o.out;
  auto rep = run::identify(q);
  if (!rep) {
    Error e = rep.error();
    if (e.field == "summaries") {  // the file, or "FILE: no run ..."
      e.field.clear();
      e.message = (e.code == ErrorCode::Io ? "--summary: " : "--summary ") + e.message;
    }
    return report_error(e);  // the library names its fields (tilt_u: --tilt-u)
  }
  std::fputs(report::identify_table(*rep).c_str(), stdout);
  return k_exit_ok;
}

void declare(CLI::App& sub, IdentifyOptions& o) {
  sub.description(
      "Estimate a control's smoothing (kernel variance, FIR equivalents, feed "
      "scaling) from reversal-test steps");
  // Ranges are checked by analysis::identify (its words); CLI11 checks the numbers' form.
  auto list = [&](const char* name, std::vector<double>& v, const std::string& help) {
    as_list(sub.add_option(name, v, help))->type_name("LIST")->check(finite_number());
  };
  list("--step", o.step,
       "Measured steps (after - before), mm, comma-separated (one per test), each |step| in "
       "[1e-12, 1e3]; the sign orients --tilt-* when no plateaus are given");
  list("--feed", o.feed, "Feeds, mm/min (one, or one per test), each in [6e-4, 6e6]");
  list("--omega", o.omega, "Rotary rates, deg/min (one, or one per test), each in [3.5e-6, 3.4e6]");
  as_list(
      sub.add_option("--x0", o.x0, "Offsets X0, mm (one, or one per test), each in [-1e5, 1e5]"))
      ->type_name("LIST")
      ->check(finite_number())
      ->default_str(join_numbers(o.x0));
  list("--before", o.before, "Optional plateaus before the reversal, mm, each in [-1e3, 1e3]");
  list("--after", o.after, "Optional plateaus after the reversal, mm, each in [-1e3, 1e3]");
  add_number(sub, "--step-u", o.step_u, "Standard uncertainty of each step, mm, in [0, 1e3]", "MM");
  add_number(sub, "--plateau-u", o.plateau_u,
             "Standard uncertainty of each plateau, mm, in [0, 1e3]", "MM");
  add_number(sub, "--feed-u", o.feed_u, "Relative standard uncertainty of the feeds, in [0, 1e3]",
             "X");
  add_number(sub, "--omega-u", o.omega_u, "Relative standard uncertainty of the rates, in [0, 1e3]",
             "X");
  list("--tilt-before", o.tilt_before,
       "Optional slopes of the error along the line before the reversal, mm/mm, each in [-1, 1]");
  list("--tilt-after", o.tilt_after, "Optional slopes after the reversal, mm/mm, each in [-1, 1]");
  add_number(sub, "--tilt-u", o.tilt_u,
             "Standard uncertainty of each tilt, mm/mm, in (0, 1] (needed with --tilt-before; "
             "with --summary combined with the summary's fit uncertainty)",
             "MM/MM");
  sub.add_option("--summary", o.summaries, "summary.json of 'rotsync reversal' (repeatable)")
      ->type_name("FILE");
  add_text(sub, "--scheme", o.scheme, "Scheme of the summary runs to use", "SCHEME");
  sub.add_option("--out", o.out, "Write the result as JSON to this file")->type_name("FILE");
}

}  // namespace

void add_identify_command(CLI::App& app, Action& action) {
  add_command(app, action, "identify", run, declare);
}

}  // namespace rotsync::cli
