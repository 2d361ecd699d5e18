#include "rotsync/run/simulate.hpp"

#include <fmt/format.h>

#include <memory>
#include <optional>
#include <utility>

#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/series.hpp"
#include "rotsync/run/program.hpp"

namespace rotsync::run {
namespace {

constexpr std::size_t k_max_worst_blocks = 1000;

/// What every run of the program shares: what was read, the test, the controller model.
report::SimulateReport program_report(const SimulateRequest& q, const nc::Program& prog,
                                      const ProgramTest& test) {
  report::SimulateReport rep;
  rep.program = q.program;
  rep.dialect = std::string(nc::to_string(prog.dialect));
  rep.lines = prog.lines;
  rep.motion_blocks = prog.motion_blocks;
  rep.path_points = prog.path.size();
  rep.path_length_mm = prog.path.length_mm();
  rep.rapid_rate_mm_min = q.read.rapid_rate_mm_min;
  for (const auto& w : prog.warnings) rep.warnings.push_back(w.to_string());
  for (const auto& m : prog.modes) rep.modes.emplace_back(m.where.line, m.message);
  rep.machine = q.read.machine.name;
  rep.filter = q.sim.filter;
  rep.run_filter = q.sim.filter;  // replaced by the first run's, as it ran
  rep.reversal_test = test.reversal;
  if (test.singularity) {  // a near-singularity program: its runs as `singularity`'s
    report::SingularityReport sing;
    sing.test = *test.singularity;
    sing.filter = q.sim.filter;
    sing.machine = q.read.machine;
    sing.ik = q.read.ik;
    rep.singularity_test = std::move(sing);
  }
  return rep;
}

/// One scheme's run and its series writer.
struct Slot {
  std::optional<Result<ProgramSimResult>> result;
  std::optional<report::SeriesWriter> series;
};

}  // namespace

Result<report::SimulateReport> simulate(const SimulateRequest& q) {
  if (q.worst_blocks > k_max_worst_blocks) {
    return fail_field(ErrorCode::InvalidArgument, "worst_blocks",
                      fmt::format("worst_blocks must be in [0, {}] (got {})", k_max_worst_blocks,
                                  q.worst_blocks));
  }
  const kinematics::Machine& machine = q.read.machine;
  auto prog = nc::read_program_file(q.program, q.read);
  if (!prog) return Unexpected{prog.error()};
  auto test = program_test(*prog, machine, q.reversal_axis);
  if (!test) {
    Error e = test.error();
    if (q.reversal_axis) e.field = "reversal_axis";
    return Unexpected{std::move(e)};
  }
  report::SimulateReport rep = program_report(q, *prog, *test);
  std::optional<report::OutputDir> out_dir;
  if (!q.out.empty()) {
    auto d = report::OutputDir::create(q.out, q.out_name);  // one set: docs/errors.md
    if (!d) return Unexpected{d.error()};
    out_dir.emplace(std::move(*d));
  }
  const std::string stem = report::output_stem(q.program);
  std::vector<Slot> slots(q.schemes.size());
  run_jobs(slots.size(), q.run, {}, [&](std::size_t i, const CycleProgress& cycles) {
    const smoothing::Scheme scheme = q.schemes[i];
    if (out_dir) {
      auto w = report::SeriesWriter::open(out_dir->path(),
                                          fmt::format("simulate_{}_{}", stem, to_string(scheme)),
                                          machine, q.sim.servo.has_value(), q.run.series);
      if (!w) {
        slots[i].result = Unexpected{w.error()};
        return;
      }
      slots[i].series.emplace(std::move(*w));
    }
    SimConfig sim = q.sim;
    if (prog->tolerance_mm && !q.tolerance_given) sim.planner.tolerance_mm = *prog->tolerance_mm;
    if (prog->rotary_tolerance_rad && !q.rotary_tolerance_given) {
      sim.planner.rotary_tolerance_rad = *prog->rotary_tolerance_rad;
    }
    sim.scheme = scheme;
    sim.ik = q.read.ik;
    sim.progress = cycles;
    report::SeriesWriter* w = slots[i].series ? &*slots[i].series : nullptr;
    // --series none (or no output directory): no sink at all.
    SampleSink sink;
    if (w && q.run.series.format != report::SeriesFormat::None) {
      sink = [w](const Sample& s) { w->add(s); };
    }
    slots[i].result = simulate_job(*prog, *test, machine, sim, sink, q.worst_blocks);
  });
  for (std::size_t i = 0; i < slots.size(); ++i) {
    auto& r = *slots[i].result;
    if (!r) return Unexpected{r.error()};
    if (i == 0) rep.run_filter = r->run_filter;
    const std::string file = slots[i].series ? slots[i].series->file_name() : std::string();
    rep.runs.push_back({q.schemes[i], r->stats, std::move(r->reversal), std::move(r->singularity),
                        file, std::move(r->loads), std::move(r->worst_blocks)});
  }
  if (!out_dir) return rep;
  ROTSYNC_TRY(report::commit_outputs(*out_dir, slots, report::simulate_summary_json(rep)));
  return rep;
}

}  // namespace rotsync::run
