#include "rotsync/run/analyze.hpp"

#include <fmt/format.h>

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>

#include "analyze_detail.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/io/read_file.hpp"
#include "rotsync/nc/reader.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/testpiece/markers.hpp"

namespace rotsync::run {
namespace {

/// `e` with `field` set where it names none (the request's text the error is about).
Error about(Error e, const char* field) {
  if (e.field.empty()) e.field = field;
  return e;
}

/// The text of a log file (a FIFO, a directory, a file over the input limit: refused).
Result<std::string> read_log_text(const std::filesystem::path& file) {
  return io::read_regular_file(file, io::k_max_input_bytes, "log ");
}

/// The layout of the log and the mapping it is read with: the preset or the one
/// recognised (from `text`, which it reads: "auto" only), then the request's columns,
/// period, constant axes and skipped rows.
Result<std::pair<analysis::LogLayout, analysis::LogMapping>> log_mapping(
    const AnalyzeRequest& q, std::optional<std::string>& text) {
  const LogLayoutRequest& l = q.layout;
  std::array<std::optional<double>, 5> constants{};
  if (auto c = analysis::apply_constant_spec({}, l.constant, q.machine)) constants = c->constant;
  if (l.preset == "auto") {
    auto t = read_log_text(q.log);
    if (!t) return Unexpected{t.error()};
    text = std::move(*t);
  }
  auto layout = analysis::log_layout(l.preset, text.value_or(std::string()), q.log, q.machine,
                                     constants, !l.columns.empty() || l.period_s.has_value());
  if (!layout) return Unexpected{layout.error()};  // an unknown preset: field "preset"
  analysis::LogMapping mapping = layout->mapping;
  if (!l.columns.empty()) {
    auto m = analysis::apply_column_spec(mapping, l.columns, q.machine);
    if (!m) return Unexpected{about(m.error(), "columns")};
    mapping = std::move(*m);
  }
  if (l.period_s) {  // the range is the mapping's (analysis::validate)
    mapping.time.reset();
    mapping.period_s = *l.period_s;
  }
  if (!l.constant.empty()) {
    auto m = analysis::apply_constant_spec(mapping, l.constant, q.machine);
    if (!m) return Unexpected{about(m.error(), "constant")};
    mapping = std::move(*m);
  }
  if (l.skip_rows) mapping.skip_rows = *l.skip_rows;
  ROTSYNC_TRY(analysis::validate(mapping));
  return std::pair{std::move(*layout), std::move(mapping)};
}

/// The path the log is compared with, the reversal test it is (if one) and its feed.
struct Nominal {
  Path path;
  std::optional<testpiece::ReversalConfig> test;
  double feed_mm_min = 0.0;
};

Result<Nominal> nominal_path(const AnalyzeRequest& q) {
  Nominal n;
  if (q.test) {
    n.test = q.test;
    auto p = testpiece::reversal_path(*q.test, q.machine);
    if (!p) return Unexpected{p.error()};
    n.path = std::move(*p);
    n.feed_mm_min = q.test->feed_mm_min;
  } else if (!q.program.empty()) {
    // The programmed path (tool tip in the WCS); a reversal test written by
    // `rotsync generate` also gives its parameters, so the summary is the reversal test's.
    nc::ReadOptions ro;
    ro.machine = q.machine;
    auto prog = nc::read_program_file(q.program, ro);
    if (!prog) return Unexpected{prog.error()};
    n.path = std::move(prog->path);
    n.test = testpiece::find_reversal_marker(prog->header_comments);
    if (!n.test && !q.simulate.empty()) {
      return fail_field(ErrorCode::InvalidArgument, "simulate",
                        "simulate needs a reversal-test program (ROTSYNC REVERSAL header)");
    }
    n.feed_mm_min =
        n.test ? n.test->feed_mm_min : mm_per_s_to_mm_per_min(n.path.points.back().feed_mm_s);
  } else {
    n.path = q.polyline;
    n.feed_mm_min = q.polyline_feed_mm_min;
  }
  if (!q.test && !n.test && !q.simulate.empty()) {
    return fail_field(ErrorCode::InvalidArgument, "simulate",
                      "simulate needs a reversal test or a reversal-test program");
  }
  return n;
}

/// The records within `keep`; `none` names what is empty then (field `field`).
template <typename Keep>
Result<void> keep_rows(std::vector<analysis::LogRecord>& log, Keep keep, const char* field,
                       std::string none) {
  std::vector<analysis::LogRecord> kept;
  for (const auto& r : log) {
    if (keep(r)) kept.push_back(r);
  }
  if (kept.empty()) return fail_field(ErrorCode::InvalidArgument, field, std::move(none));
  log = std::move(kept);
  return {};
}

/// The log's rows within the request's time range and program lines.
Result<void> filter_rows(const AnalyzeRequest& q, std::vector<analysis::LogRecord>& log) {
  if (q.t_range) {
    const double lo = q.t_range->first, hi = q.t_range->second;
    ROTSYNC_TRY(keep_rows(
        log, [lo, hi](const analysis::LogRecord& r) { return r.t_s >= lo && r.t_s <= hi; },
        "t_range",
        fmt::format("no log rows in that time range (the log has {} s to {} s)", log.front().t_s,
                    log.back().t_s)));
  }
  if (q.lines) {
    const int a = q.lines->first, b = q.lines->second;
    ROTSYNC_TRY(keep_rows(
        log,
        [a, b](const analysis::LogRecord& r) { return r.program_line >= a && r.program_line <= b; },
        "lines", "no log rows on those program lines"));
  }
  return {};
}

/// The simulation of each requested scheme of the test, beside the log's run (runs[0]).
Result<void> simulate_schemes(const AnalyzeRequest& q, const testpiece::ReversalConfig& test,
                              const std::filesystem::path& dir,
                              std::vector<report::ReversalRun>& runs,
                              std::vector<report::SeriesWriter>& writers) {
  const std::size_t n = q.simulate.size();
  std::vector<std::optional<Result<analysis::ReversalSummary>>> results(n);
  std::vector<std::optional<report::SeriesWriter>> series(n);
  run_jobs(n, q.run, {}, [&](std::size_t i, const CycleProgress& cycles) {
    const smoothing::Scheme scheme = q.simulate[i];
    auto w = report::SeriesWriter::open(
        dir, fmt::format("reversal_{}_F{:g}_{}", test.axis, test.feed_mm_min, to_string(scheme)),
        q.machine, q.sim.servo.has_value(), q.run.series);
    if (!w) {
      results[i] = Unexpected{w.error()};
      return;
    }
    series[i].emplace(std::move(*w));
    SimConfig sim = q.sim;  // the filter, per-axis chains, servo
    sim.scheme = scheme;
    sim.progress = cycles;
    results[i] = analysis::run_reversal(test, q.machine, sim,
                                        [&s = *series[i]](const Sample& x) { s.add(x); });
  });
  const report::ReversalRun measured = runs.front();
  for (std::size_t i = 0; i < n; ++i) {
    if (!*results[i]) return Unexpected{results[i]->error()};
    report::ReversalRun run = measured;
    run.scheme = q.simulate[i];
    run.series_file = series[i]->file_name();
    run.summary = **results[i];
    runs.push_back(std::move(run));
    writers.push_back(std::move(*series[i]));
  }
  return {};
}

/// parameters.json: the front end's options and the machine.
Result<void> write_parameters(const AnalyzeRequest& q, const std::filesystem::path& dir) {
  nlohmann::json params = q.parameters ? report::to_json(*q.parameters) : nlohmann::json::object();
  params["machine"] = report::machine_parameters_json(q.machine);
  return report::write_file_atomic(
      dir / "parameters.json",
      params.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
}

}  // namespace

Result<std::vector<analysis::LogRecord>> read_log(const std::filesystem::path& file,
                                                  const analysis::LogMapping& mapping,
                                                  analysis::Delimiter delimiter) {
  auto text = read_log_text(file);
  if (!text) return Unexpected{text.error()};
  return analysis::parse_log(*text, file.string(), mapping, delimiter);
}

Result<report::AnalyzeReport> analyze(const AnalyzeRequest& q) {
  std::optional<std::string> text;  // the log's, once read
  auto mapping = log_mapping(q, text);
  if (!mapping) return Unexpected{mapping.error()};
  auto nominal = nominal_path(q);
  if (!nominal) return Unexpected{nominal.error()};
  analysis::LogAnalysisConfig acfg;
  if (nominal->test) acfg.error_dir = testpiece::reversal_geometry(nominal->test->axis)->error_dir;
  if (q.error_dir) acfg.error_dir = q.error_dir->normalized();

  auto log = text ? analysis::parse_log(*text, q.log, mapping->second, q.layout.delimiter)
                  : read_log(q.log, mapping->second, q.layout.delimiter);
  if (!log) return Unexpected{log.error()};
  report::AnalyzeReport rep;
  rep.log_file = q.log;
  rep.log_warnings = analysis::travel_warnings(*log, q.machine);
  rep.rows_read = log->size();
  ROTSYNC_TRY(filter_rows(q, *log));
  rep.rows = log->size();
  // A program's rapid moves and the standstill before motion are not contour: by default
  // only its feed moves count (all_rows keeps every row).
  acfg.feed_moves_only = !q.program.empty() && !q.all_rows;
  acfg.t0_s = q.t0_s ? *q.t0_s : analysis::motion_start_s(*log);
  rep.t0_s = acfg.t0_s;
  rep.feed_moves_only = acfg.feed_moves_only;
  rep.layout_format = mapping->first.format;
  rep.layout_notes = mapping->first.notes;
  rep.nominal_length_mm = nominal->path.length_mm();
  rep.nominal_feed_mm_min = nominal->feed_mm_min;
  rep.machine = q.machine;

  auto out_dir = report::OutputDir::create(q.out, q.out_name);  // one set: see docs/errors.md
  if (!out_dir) return Unexpected{out_dir.error()};
  const std::filesystem::path dir = out_dir->path();  // temporary until committed
  auto series = report::SeriesWriter::open(dir, "log_wcs", q.machine, false, q.run.series);
  if (!series) return Unexpected{series.error()};
  std::optional<analysis::ReversalAccumulator> acc;
  if (nominal->test) acc.emplace(*nominal->test, q.sim.filter);
  auto st = analysis::analyze_log(*log, nominal->path, q.machine, acfg, [&](const Sample& s) {
    series->add(s);
    if (acc) acc->add(s);
  });
  if (!st) return Unexpected{st.error()};
  rep.log_stats = *st;
  rep.series_file = series->file_name();

  std::vector<report::SeriesWriter> writers;
  if (nominal->test) {
    report::ReversalRun measured;
    measured.test = *nominal->test;
    measured.filter = q.sim.filter;
    measured.machine = q.machine.name;
    measured.summary = acc->finish(*st);
    measured.series_file = series->file_name();
    rep.reversal.push_back(std::move(measured));
    ROTSYNC_TRY(simulate_schemes(q, *nominal->test, dir, rep.reversal, writers));
  }
  if (!q.linuxcnc_ini.empty()) {
    auto ov = detail::linuxcnc_overlay(q, mapping->second, nominal->path, acfg, *log, dir);
    if (!ov) return Unexpected{ov.error()};
    ov->run.feed_mm_per_min = nominal->feed_mm_min;
    rep.linuxcnc = std::move(ov->run);
    writers.push_back(std::move(ov->series));
  }
  ROTSYNC_TRY(series->commit());
  for (auto& w : writers) ROTSYNC_TRY(w.commit());
  ROTSYNC_TRY(report::write_file_atomic(dir / "summary.json", report::analyze_summary_json(rep)));
  ROTSYNC_TRY(write_parameters(q, dir));
  if (q.plots) {  // into the set, before it is put in place
    auto w = report::plot_results_dir(dir.string());
    if (!w) return Unexpected{w.error()};
    for (const auto& f : *w) rep.figures.push_back(std::filesystem::path(f).filename().string());
  }
  ROTSYNC_TRY(out_dir->commit());
  return rep;
}

}  // namespace rotsync::run
