#include "rotsync/run/program.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "rotsync/interp/interpolator.hpp"
#include "rotsync/testpiece/markers.hpp"

namespace rotsync::run {

Result<ProgramSimResult> simulate_program(const nc::Program& program,
                                          const kinematics::Machine& machine,
                                          const SimConfig& sim_in, const SampleSink& sink,
                                          const std::optional<testpiece::ReversalConfig>& rev_in) {
  ROTSYNC_TRY(smoothing::validate(sim_in.filter));
  const std::optional<testpiece::ReversalConfig> rev = rev_in ? rev_in : testpiece::find_reversal_marker(program.header_comments);
  SimConfig sim = sim_in;
  if (rev) {
    ROTSYNC_TRY(testpiece::validate(*rev, machine));
    sim = analysis::reversal_sim_config(*rev, sim);
  }
  const bool singular =
      !rev && testpiece::find_singularity_marker(program.header_comments).has_value();
  if (singular) sim.error_dir = testpiece::singularity_normal();
  const Path& path = program.path;
  // Rapid windows (t_start, t_end]: from leaving the rapid's start point to the end of the
  // exact stop at its end point; timed exactly as `simulate` times the path.
  const double dt = sim.filter.cycle_s;
  const int span = smoothing::span_cycles(sim.filter);
  const interp::Interpolator timing(path, {dt, 0.0, (span + 1) * dt});
  std::vector<std::pair<double, double>> rapid;
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (path.points[i].motion != Motion::Rapid) continue;
    const double lo = timing.depart_time(i - 1), hi = timing.depart_time(i);
    if (!rapid.empty() && lo <= rapid.back().second + 1e-12) {
      rapid.back().second = hi;
    } else {
      rapid.emplace_back(lo, hi);
    }
  }
  std::optional<analysis::ReversalAccumulator> acc;
  if (rev) acc.emplace(*rev, sim.filter);
  std::optional<analysis::SingularityAccumulator> sacc;
  if (singular) sacc.emplace(machine, dt, sim.ik.pole_tol_rad);
  ProgramSimResult out;
  std::size_t w = 0;
  SimStats mine;
  auto st = simulate(path, machine, sim, [&](const Sample& s) {
    while (w < rapid.size() && s.t_s >= rapid[w].second - 1e-9) ++w;
    const bool in_rapid = w < rapid.size() && s.t_s > rapid[w].first + 1e-9;
    if (in_rapid) {
      ++out.rapid_cycles;
    } else if (std::abs(s.error_mm) > mine.max_abs_error_mm) {
      mine.max_abs_error_mm = std::abs(s.error_mm);
      mine.max_abs_error_t_s = s.t_s;
      mine.max_abs_error_s_mm = s.s_near_mm;
    }
    if (acc) acc->add(s);
    if (sacc) sacc->add(s);
    if (sink) sink(s);
  });
  if (!st) return Unexpected{st.error()};
  out.stats = *st;
  out.stats.max_abs_error_mm = mine.max_abs_error_mm;
  out.stats.max_abs_error_t_s = mine.max_abs_error_t_s;
  out.stats.max_abs_error_s_mm = mine.max_abs_error_s_mm;
  if (sacc) out.singularity = sacc->finish(out.stats);
  if (acc) {
    analysis::ReversalSummary r = acc->finish(out.stats);
    if (sim.scheme == smoothing::Scheme::Wcs) {
      r.predicted = analysis::ReversalPrediction{};
    } else if (auto sense = analysis::reversal_sense(*rev, machine)) {
      r.predicted = analysis::predict_reversal(mm_per_min_to_mm_per_s(rev->feed_mm_min),
                                               *sense * r.omega_rad_s, rev->offset_mm, sim.filter);
    }
    out.reversal = r;
  }
  return out;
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
