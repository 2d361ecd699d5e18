// The request `rotsync analyze`'s options describe (run/analyze.hpp): the texts of the
// options parsed, each error naming its option.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <utility>

#include "commands/analyze_options.hpp"

namespace rotsync::cli {
namespace {

Result<Path> parse_polyline(const std::string& text, double feed_mm_min) {
  std::vector<PathPoint> pts;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t semi = text.find(';', start);
    const std::string item =
        text.substr(start, semi == std::string::npos ? std::string::npos : semi - start);
    start = semi == std::string::npos ? text.size() + 1 : semi + 1;
    auto v = parse_vec3("--polyline", item);
    if (!v) {
      return fail(
          ErrorCode::InvalidArgument,
          fmt::format("--polyline needs points x,y,z separated by ';' (bad point '{}')", item));
    }
    PathPoint p;
    p.tip = *v;
    p.feed_mm_s = mm_per_min_to_mm_per_s(feed_mm_min);
    pts.push_back(p);
  }
  if (pts.size() < 2)
    return fail(ErrorCode::InvalidArgument, "--polyline needs at least two points");
  return make_path(std::move(pts));
}

Result<std::pair<int, int>> parse_lines(const std::string& text) {
  const std::size_t dash = text.find('-');
  auto a = parse_number("--lines", text.substr(0, dash), "A-B, program line numbers A <= B");
  if (!a) return Unexpected{a.error()};
  double b = *a;
  if (dash != std::string::npos) {
    auto bb = parse_number("--lines", text.substr(dash + 1), "A-B, program line numbers A <= B");
    if (!bb) return Unexpected{bb.error()};
    b = *bb;
  }
  if (b < *a)
    return fail(ErrorCode::InvalidArgument, fmt::format("--lines: {} needs A <= B", text));
  return std::pair{static_cast<int>(*a), static_cast<int>(b)};
}

Result<std::pair<double, double>> parse_t_range(const std::string& text) {
  const std::size_t colon = text.find(':');
  const char* allowed = "T0:T1, log times in s with T0 < T1 (either may be empty: open)";
  const auto wrong = [&] {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--t-range must be {} (got '{}')", allowed, text));
  };
  if (colon == std::string::npos) return wrong();
  const std::string a = text.substr(0, colon), b = text.substr(colon + 1);
  double lo = -std::numeric_limits<double>::infinity(),
         hi = std::numeric_limits<double>::infinity();
  if (!a.empty()) {
    auto v = parse_number("--t-range", a, allowed);
    if (!v) return Unexpected{v.error()};
    lo = *v;
  }
  if (!b.empty()) {
    auto v = parse_number("--t-range", b, allowed);
    if (!v) return Unexpected{v.error()};
    hi = *v;
  }
  if (!(lo < hi)) return wrong();
  return std::pair{lo, hi};
}

/// The option checks that need no file: one nominal path, --control with its files.
Result<void> check_combination(const AnalyzeOptions& o) {
  if (!o.test.empty() && o.test != "reversal") {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--test must be reversal (got '{}')", o.test));
  }
  const int paths = int(!o.test.empty()) + int(!o.polyline.empty()) + int(!o.program.empty());
  if (paths > 1) {
    return fail(ErrorCode::InvalidArgument,
                "give at most one nominal path: --test reversal, --polyline or --program (none: "
                "the paper's reversal test)");
  }
  if (!o.control.empty() || !o.ini.empty()) {
    if (o.control != "linuxcnc") {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("--control must be linuxcnc (got '{}')", o.control));
    }
    if (o.ini.empty() || o.program.empty()) {
      return fail(ErrorCode::InvalidArgument,
                  "--control linuxcnc needs --ini FILE.ini and --program");
    }
  }
  if (!o.simulate.empty() && !o.polyline.empty()) {
    return fail(ErrorCode::InvalidArgument,
                "--simulate needs --test reversal or a reversal-test --program");
  }
  return {};
}

/// The nominal path of the request: the paper's reversal test by default.
Result<void> nominal(const AnalyzeOptions& o, run::AnalyzeRequest& q) {
  if (o.polyline.empty() && o.program.empty()) {
    if (o.rev.feeds().size() != 1) {
      return fail(ErrorCode::InvalidArgument,
                  "--feed: give the one feed of the logged run, mm/min");
    }
    auto t = o.rev.config(o.rev.feeds().front(), q.machine);
    if (!t) return Unexpected{t.error()};
    q.test = *t;
  } else if (!o.polyline.empty()) {
    q.polyline_feed_mm_min = o.rev.feeds().front();
    auto p = parse_polyline(o.polyline, q.polyline_feed_mm_min);
    if (!p) return Unexpected{p.error()};
    q.polyline = std::move(*p);
  }
  q.program = o.program;
  if (!o.error_dir.empty()) {
    auto d = parse_vec3("--error-dir", o.error_dir);
    if (!d) return Unexpected{d.error()};
    if (d->norm() < 1e-12) return fail(ErrorCode::InvalidArgument, "--error-dir must not be zero");
    q.error_dir = *d;
  }
  return {};
}

}  // namespace

Result<run::AnalyzeRequest> AnalyzeOptions::request() const {
  ROTSYNC_TRY(check_combination(*this));
  run::AnalyzeRequest q;
  q.log = log;
  auto m = resolve_machine(machine);
  if (!m) return Unexpected{m.error()};
  q.machine = std::move(*m);
  q.machine_given = machine_opt->count() > 0;
  if (tool_length) {  // the range is the machine's (kinematics::validate)
    q.machine.tool_length_mm = *tool_length;
    if (auto v = kinematics::validate(q.machine); !v)
      return Unexpected{with_option("--tool-length", v.error())};
  }
  auto sim = smoothing.sim_config(q.machine);
  if (!sim) return Unexpected{sim.error()};
  q.sim = *sim;
  q.layout.preset = preset;
  q.layout.columns = columns;
  q.layout.constant = constant;
  q.layout.period_s = period;
  auto skip = skip_rows_value();
  if (!skip) return Unexpected{skip.error()};
  q.layout.skip_rows = *skip;
  auto delim = delimiter_value();
  if (!delim) return Unexpected{delim.error()};
  q.layout.delimiter = *delim;
  if (!t_range.empty()) {
    auto r = parse_t_range(t_range);
    if (!r) return Unexpected{r.error()};
    q.t_range = *r;
  }
  if (!lines.empty()) {
    auto l = parse_lines(lines);
    if (!l) return Unexpected{l.error()};
    q.lines = *l;
  }
  if (t0 != "auto") {
    auto v = parse_number("--t0", t0, "auto or a time in s");
    if (!v) return Unexpected{v.error()};
    q.t0_s = *v;
  }
  q.all_rows = all_rows;
  if (!simulate.empty()) {
    auto s = parse_schemes(simulate);
    if (!s) return Unexpected{s.error()};
    q.simulate = *s;
  }
  ROTSYNC_TRY(nominal(*this, q));
  if (!control.empty()) q.linuxcnc_ini = ini;
  q.out = out;
  q.out_name = "--out";
  q.plots = plots;
  q.parameters = parameters();
  return q;
}

}  // namespace rotsync::cli
