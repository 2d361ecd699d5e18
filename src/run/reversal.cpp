#include "rotsync/run/reversal.hpp"

#include <fmt/format.h>

#include <optional>
#include <span>
#include <utility>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/series.hpp"

namespace rotsync::run {
namespace {

double motion_time_s(const testpiece::ReversalConfig& t) {
  return t.length_mm / mm_per_min_to_mm_per_s(t.feed_mm_min);
}

/// One (test, scheme) run and its series writer.
struct Slot {
  const testpiece::ReversalConfig* test = nullptr;
  smoothing::Scheme scheme = smoothing::Scheme::Mcs;
  report::ReversalRun run;
  std::optional<report::SeriesWriter> series;
  std::optional<Error> error;
};

/// The feed at which every axis stays within its limits (a WCS run's), from its loads.
Result<analysis::FeedLimit> feed_limit(const testpiece::ReversalConfig& t,
                                       const kinematics::Machine& machine, const SimConfig& sim,
                                       const analysis::AxisLoads& loads) {
  const SimConfig rsim = analysis::reversal_sim_config(t, sim);
  return analysis::feed_within_limits(
      [&](double k) {
        testpiece::ReversalConfig tk = t;
        tk.feed_mm_min = t.feed_mm_min * k;
        return testpiece::reversal_path(tk, machine);
      },
      machine, rsim, loads, motion_time_s(t));
}

Result<void> run_slot(const ReversalRequest& q, const std::filesystem::path& dir, Slot& slot,
                      const CycleProgress& cycles) {
  const testpiece::ReversalConfig& t = *slot.test;
  report::ReversalRun& run = slot.run;
  run.test = t;
  run.scheme = slot.scheme;
  run.filter = resolve_feed(q.sim, mm_per_min_to_mm_per_s(t.feed_mm_min))->filter;
  run.accdec = q.accdec;  // only with controller-model options: plain runs keep the core's keys
  run.machine = q.machine.name;
  run.warnings = q.warnings;
  auto w = report::SeriesWriter::open(
      dir, fmt::format("reversal_{}_F{:g}_{}", t.axis, t.feed_mm_min, to_string(slot.scheme)),
      q.machine, q.sim.servo.has_value(), q.run.series);
  if (!w) return Unexpected{w.error()};
  run.series_file = w->file_name();
  SimConfig sim = q.sim;
  sim.scheme = slot.scheme;
  sim.progress = cycles;
  analysis::AxisLoadAccumulator loads(q.machine, q.sim.filter.cycle_s);
  // --series none: no writer call at all, and no Sample built (the loads read columns).
  auto summary = analysis::run_reversal_columns(
      t, q.machine, sim, [&](const SampleColumns& c) { loads.add_columns(c); },
      q.run.series.format == report::SeriesFormat::None
          ? SampleBlockSink{}
          : SampleBlockSink([&](std::span<const Sample> b) { w->add_block(b); }));
  if (!summary) return Unexpected{summary.error()};
  run.summary = *summary;
  run.loads = loads.finish();
  if (slot.scheme == smoothing::Scheme::Wcs && q.feed_limit) {
    auto fl = feed_limit(t, q.machine, sim, *run.loads);
    if (!fl) return Unexpected{fl.error()};
    run.feed_limit = *fl;
  }
  slot.series = std::move(*w);
  return {};
}

}  // namespace

Result<std::vector<report::ReversalRun>> reversal(const ReversalRequest& q) {
  for (const auto& t : q.tests) {
    // Constant-acceleration stages must give valid time constants at every feed.
    if (auto r = resolve_feed(q.sim, mm_per_min_to_mm_per_s(t.feed_mm_min)); !r) {
      Error e = std::move(r).error();
      e.message =
          fmt::format("feed_mm_min {:g} with the acc/dec model: {}", t.feed_mm_min, e.message);
      e.field = "feed_mm_min";
      return Unexpected{std::move(e)};
    }
  }
  auto out_dir = report::OutputDir::create(q.out, q.out_name);  // one set: see docs/errors.md
  if (!out_dir) return Unexpected{out_dir.error()};
  std::vector<Slot> slots;
  std::vector<double> weights;  // each run's share of the work: its motion time
  for (const auto& t : q.tests) {
    for (smoothing::Scheme sch : q.schemes) {
      slots.push_back(Slot{&t, sch, {}, {}, {}});
      weights.push_back(motion_time_s(t));
    }
  }
  // Each job fills its own slot; outputs stay temporary until every run succeeded.
  run_jobs(slots.size(), q.run, weights, [&](std::size_t i, const CycleProgress& cycles) {
    if (auto r = run_slot(q, out_dir->path(), slots[i], cycles); !r) slots[i].error = r.error();
  });
  std::vector<report::ReversalRun> runs;
  for (Slot& s : slots) {  // the first failure in run order, whatever the thread count
    if (s.error) return Unexpected{*s.error};
    runs.push_back(std::move(s.run));
  }
  ROTSYNC_TRY(report::commit_outputs(*out_dir, slots, report::reversal_summary_json(runs)));
  return runs;
}

}  // namespace rotsync::run
