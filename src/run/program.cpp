#include "rotsync/run/program.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <utility>
#include <vector>

#include "rotsync/sim/simulator.hpp"
#include "rotsync/testpiece/markers.hpp"
#include "rotsync/testpiece/singularity.hpp"

namespace rotsync::run {
Result<ProgramTest> program_test(const nc::Program& program, const kinematics::Machine& machine,
                                 std::optional<char> reversal_axis) {
  ProgramTest t;
  if (reversal_axis) {
    auto r = infer_reversal(program.path, *reversal_axis, machine);
    if (!r) return Unexpected{r.error()};
    t.reversal = *r;
  } else {
    t.reversal = testpiece::find_reversal_marker(program.header_comments);
  }
  if (t.reversal) {
    ROTSYNC_TRY(testpiece::validate(*t.reversal, machine));
  } else {
    t.singularity = testpiece::find_singularity_marker(program.header_comments);
  }
  return t;
}

Result<ProgramSimResult> simulate_job(const nc::Program& program, const ProgramTest& test,
                                      const kinematics::Machine& machine, const SimConfig& sim_in,
                                      const SampleSink& sink, std::size_t worst_blocks) {
  SimConfig sim_cfg = sim_in;
  if (test.reversal) sim_cfg = analysis::reversal_sim_config(*test.reversal, sim_cfg);
  if (test.singularity) sim_cfg.error_dir = testpiece::singularity_normal();
  const Path& path = program.path;
  auto simulator = Simulator::create(path, machine, sim_cfg);
  if (!simulator) return Unexpected{simulator.error()};
  const SimConfig& sim = simulator->config();  // as it runs: const-acc stages resolved
  const double dt = sim.filter.cycle_s;
  std::optional<analysis::ReversalMeasure> measure;
  std::optional<analysis::ReversalAccumulator> acc;
  if (test.reversal) {
    auto m = analysis::reversal_measure(*test.reversal, machine, sim, path);
    if (!m) return Unexpected{m.error()};
    measure = *m;
    acc.emplace(*test.reversal, m->windows, m->act_settle_s);
  }
  std::optional<analysis::SingularityAccumulator> sacc;
  std::optional<analysis::AxisLoadAccumulator> loads;  // the singularity summary has its own
  if (test.singularity) {
    sacc.emplace(machine, dt, sim.ik.pole_tol_rad);
  } else {
    loads.emplace(machine, dt);
  }
  analysis::WorstBlocks worst(path, worst_blocks);
  // A block at a time (the accumulators are independent: each sees every sample in order);
  // as columns where nothing needs the whole sample (no sink, no singularity accumulator).
  const auto columns = [&](const SampleColumns& c) {
    worst.add_columns(c);
    if (acc) acc->add_columns(c);
    if (loads) loads->add_columns(c);
  };
  auto st = !sink && !sacc ? simulator->run_columns(columns, {})
                           : simulator->run_blocks([&](std::span<const Sample> block) {
                               for (const Sample& s : block) worst.add(s);
                               if (acc) acc->add_block(block);
                               if (sacc) {
                                 for (const Sample& s : block) sacc->add(s);
                               }
                               if (loads) loads->add_block(block);
                               if (sink) {
                                 for (const Sample& s : block) sink(s);
                               }
                             });
  if (!st) return Unexpected{st.error()};
  ProgramSimResult out;
  out.stats = *st;
  out.run_filter = sim.filter;
  out.worst_blocks = worst.finish();
  if (sacc) {
    out.singularity = sacc->finish(out.stats);
    out.loads = out.singularity->loads;
  } else {
    out.loads = loads->finish();
  }
  if (acc) {
    out.reversal =
        analysis::finish_reversal(*acc, out.stats, *test.reversal, machine, sim, *measure);
  }
  return out;
}

Result<ProgramSimResult> simulate_program(const nc::Program& program,
                                          const kinematics::Machine& machine, const SimConfig& sim,
                                          const SampleSink& sink,
                                          const std::optional<testpiece::ReversalConfig>& rev) {
  auto test = program_test(program, machine);
  if (!test) return Unexpected{test.error()};
  if (rev) {
    ROTSYNC_TRY(testpiece::validate(*rev, machine));
    test->reversal = rev;
    test->singularity.reset();
  }
  return simulate_job(program, *test, machine, sim, sink);
}

Result<testpiece::ReversalConfig> infer_reversal(const Path& path, char axis,
                                                 const kinematics::Machine& m) {
  auto g = testpiece::reversal_geometry(axis);
  if (!g) return Unexpected{g.error()};
  const int ri = m.rotary_index(axis);
  if (ri < 0) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("machine '{}' has no {} axis", m.name, axis));
  }
  for (const PathPoint& p : path.points) {
    if (!p.rotary) {  // a tool-vector program: the angles come from IK, not from the program
      return fail_field(ErrorCode::InvalidArgument, "reversal_axis",
                        fmt::format("a reversal test of {} needs the program's rotary angles; "
                                    "this path has tool vectors",
                                    axis));
    }
  }
  testpiece::ReversalConfig c;
  c.axis = axis;
  const PathPoint& p0 = path.points.front();
  c.offset_mm = p0.tip.dot(g->error_dir);
  c.y_start_mm = p0.tip.dot(g->feed_dir);
  c.length_mm = path.length_mm();
  c.feed_mm_min = mm_per_s_to_mm_per_min(path.points[1].feed_mm_s);
  double peak = 0.0;
  for (const PathPoint& p : path.points) {
    const double a = (*p.rotary)[static_cast<std::size_t>(ri)];
    if (std::abs(a) > std::abs(peak)) peak = a;
  }
  c.peak_deg = rad_to_deg(peak);
  c.blocks_per_half = std::max<int>(1, static_cast<int>((path.size() - 1) / 2));
  ROTSYNC_TRY(testpiece::validate(c, m));
  return c;
}

}  // namespace rotsync::run
