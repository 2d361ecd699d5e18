#include "rotsync/analysis/singularity.hpp"

#include <cmath>

namespace rotsync::analysis {

SingularityAccumulator::SingularityAccumulator(const kinematics::Machine& m, double cycle_s,
                                               double pole_tol_rad)
    : primary_(1 - kinematics::tilt_axis(m)), poles_(m, pole_tol_rad), loads_(m, cycle_s) {}

void SingularityAccumulator::add(const Sample& s) {
  const std::size_t p = 3 + static_cast<std::size_t>(primary_);
  ref_min_ = std::min(ref_min_, s.ref[p]);
  ref_max_ = std::max(ref_max_, s.ref[p]);
  cmd_min_ = std::min(cmd_min_, s.cmd[p]);
  cmd_max_ = std::max(cmd_max_, s.cmd[p]);
  if (s.distance_mm > dist_.value_mm) dist_ = {s.distance_mm, s.t_s, s.s_near_mm, s.tip.x()};
  if (std::abs(s.error_mm) > normal_.value_mm) {
    normal_ = {std::abs(s.error_mm), s.t_s, s.s_near_mm, s.tip.x()};
  }
  poles_.add(s.t_s, s.ref);
  loads_.add(s);
}

SingularitySummary SingularityAccumulator::finish(const SimStats& st) const {
  SingularitySummary r;
  r.primary_axis = primary_;
  r.ref_swing_rad = ref_max_ >= ref_min_ ? ref_max_ - ref_min_ : 0.0;
  r.cmd_swing_rad = cmd_max_ >= cmd_min_ ? cmd_max_ - cmd_min_ : 0.0;
  r.max_distance = dist_;
  r.max_normal = normal_;
  r.poles = poles_.events();
  r.loads = loads_.finish();
  r.motion_time_s = st.motion_time_s;
  r.plan = st.plan;
  r.cycles = st.cycles;
  return r;
}

Result<SingularitySummary> run_singularity(const testpiece::SingularityConfig& cfg,
                                           const kinematics::Machine& machine,
                                           const SimConfig& sim_in, const SampleSink& sink,
                                           bool search_feed) {
  ROTSYNC_TRY(testpiece::check_pole_tolerance(cfg, sim_in.ik.pole_tol_rad));
  SimConfig sim = sim_in;
  sim.error_dir = testpiece::singularity_normal();
  auto path = testpiece::singularity_path(cfg, sim.filter.cycle_s);
  if (!path) return Unexpected{path.error()};
  SingularityAccumulator acc(machine, sim.filter.cycle_s, sim.ik.pole_tol_rad);
  auto st = simulate(*path, machine, sim, [&](const Sample& s) {
    acc.add(s);
    if (sink) sink(s);
  });
  if (!st) return Unexpected{st.error()};
  SingularitySummary r = acc.finish(*st);
  if (sim.scheme == smoothing::Scheme::Wcs && search_feed) {
    auto fl = feed_within_limits(
        [&](double k) {
          testpiece::SingularityConfig c = cfg;
          c.feed_mm_min = cfg.feed_mm_min * k;
          return testpiece::singularity_path(c, sim.filter.cycle_s);
        },
        machine, sim, r.loads, r.motion_time_s);
    if (!fl) return Unexpected{fl.error()};
    r.feed_limit = *fl;
  }
  return r;
}

}  // namespace rotsync::analysis
