#include "rotsync/run/tradeoff.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "rotsync/analysis/reversal.hpp"
#include "rotsync/run/jobs.hpp"
#include "rotsync/run/program.hpp"
#include "rotsync/types.hpp"

namespace rotsync::run {

/// What every run_tradeoff returns: the points, or the first failing run's error.
using TradeoffPoints = Result<std::vector<analysis::TradeoffPoint>>;

namespace {

Result<void> check_list(const std::vector<double>& v, const char* field, std::size_t min_n,
                        double lo, double hi, const char* unit) {
  if (v.size() < min_n || v.size() > 64) {
    return fail_field(ErrorCode::InvalidArgument, field,
                      fmt::format("{} must have {} to 64 values (got {})", field, min_n, v.size()));
  }
  for (double x : v) {
    if (!(x >= lo && x <= hi)) {
      return fail_field(
          ErrorCode::InvalidArgument, field,
          fmt::format("{} must be in [{:g}, {:g}]{} (got {})", field, lo, hi, unit, x));
    }
  }
  return {};
}

void scale_chain(smoothing::FilterConfig& f, double k) {
  for (auto& s : f.stages) {
    if (s.kind == smoothing::StageKind::ConstAccel) {
      s.accel_mm_s2 /= k;  // T = F / A
    } else {
      s.time_constant_s *= k;
    }
  }
}

/// The time the commands come to rest: the last cycle whose command moved.
class SettleTracker {
 public:
  void add(const Sample& s) {
    if (n_++ > 0) {
      for (std::size_t i = 0; i < 5; ++i) {
        if (std::abs(s.cmd[i] - prev_[i]) > 1e-9) {
          last_move_t_ = s.t_s;
          break;
        }
      }
    }
    prev_ = s.cmd;
  }
  [[nodiscard]] double settled_s() const { return last_move_t_; }

 private:
  Axes5 prev_{};
  std::size_t n_ = 0;
  double last_move_t_ = 0.0;
};

std::string run_name(const analysis::TradeoffPoint& p) {
  return report::point_words(p, "mcs with time constants x{:g}",
                             "planned with tolerance {:g} mm, rotary tolerance {:g} deg");
}

}  // namespace

Result<void> validate(const TradeoffSpec& spec) {
  ROTSYNC_TRY(check_list(spec.filter_scales, "filter_scales", 1, 0.01, 100.0, ""));
  ROTSYNC_TRY(check_list(spec.tolerances_mm, "tolerances_mm", 0, 0.0, 10.0, " mm"));
  ROTSYNC_TRY(check_list(spec.rotary_tolerances_rad, "rotary_tolerances_rad", 0, 0.0, 0.2, " rad"));
  const std::size_t nt = spec.tolerances_mm.size(), nr = spec.rotary_tolerances_rad.size();
  if ((nt == 0) != (nr == 0)) {
    return fail_field(ErrorCode::InvalidArgument, "tolerances_mm",
                      "tolerances_mm and rotary_tolerances_rad must both be empty (no planned "
                      "runs) or both have values");
  }
  if (nt > 1 && nr > 1 && nt != nr) {
    return fail_field(ErrorCode::InvalidArgument, "tolerances_mm",
                      fmt::format("tolerances_mm ({} values) and rotary_tolerances_rad ({}) are "
                                  "taken in pairs: give as many of each, or one of either",
                                  nt, nr));
  }
  return {};
}

SimConfig scale_filters(SimConfig cfg, double scale) {
  scale_chain(cfg.filter, scale);
  for (auto& f : cfg.axis_filter) {
    if (f) scale_chain(*f, scale);
  }
  return cfg;
}

std::size_t tradeoff_runs(const TradeoffSpec& spec) {
  return spec.filter_scales.size() + (spec.wcs ? 1 : 0) +
         std::max(spec.tolerances_mm.size(), spec.rotary_tolerances_rad.size());
}

Result<std::vector<TradeoffJob>> tradeoff_jobs(const SimConfig& base, const TradeoffSpec& spec) {
  ROTSYNC_TRY(validate(spec));
  std::vector<TradeoffJob> jobs;
  for (double k : spec.filter_scales) {
    TradeoffJob j;
    j.point.scheme = smoothing::Scheme::Mcs;
    j.point.filter_scale = k;
    j.sim = scale_filters(base, k);
    j.sim.scheme = smoothing::Scheme::Mcs;
    jobs.push_back(std::move(j));
  }
  if (spec.wcs) {
    TradeoffJob j;
    j.point.scheme = smoothing::Scheme::Wcs;
    j.sim = base;
    j.sim.scheme = smoothing::Scheme::Wcs;
    jobs.push_back(std::move(j));
  }
  const std::size_t n_planned =
      std::max(spec.tolerances_mm.size(), spec.rotary_tolerances_rad.size());
  for (std::size_t i = 0; i < n_planned; ++i) {
    TradeoffJob j;
    j.point.scheme = smoothing::Scheme::Planned;
    j.point.filter_scale = 0.0;  // no filters
    j.point.tolerance_mm = spec.tolerances_mm[spec.tolerances_mm.size() == 1 ? 0 : i];
    j.point.rotary_tolerance_rad =
        spec.rotary_tolerances_rad[spec.rotary_tolerances_rad.size() == 1 ? 0 : i];
    j.sim = base;
    j.sim.scheme = smoothing::Scheme::Planned;
    j.sim.planner.tolerance_mm = j.point.tolerance_mm;
    j.sim.planner.rotary_tolerance_rad = j.point.rotary_tolerance_rad;
    jobs.push_back(std::move(j));
  }
  for (auto& j : jobs) {
    if (auto v = rotsync::validate(j.sim); !v) {
      Error e = v.error();
      e.message = fmt::format("{}: {}", run_name(j.point), e.message);
      // A chain valid as given and not at this scale: the scale is the value to change.
      if (j.point.scheme == smoothing::Scheme::Mcs && rotsync::validate(base))
        e.field = "filter_scales";
      return Unexpected{std::move(e)};
    }
  }
  return jobs;
}

Result<analysis::TradeoffPoint> run_tradeoff_job(const TradeoffSimulation& simulate,
                                                 const kinematics::Machine& machine,
                                                 const TradeoffJob& job,
                                                 const CycleProgress& cycles) {
  analysis::TradeoffPoint p = job.point;
  SimConfig sim = job.sim;
  if (cycles) sim.progress = cycles;
  analysis::AxisLoadAccumulator loads(machine, sim.filter.cycle_s);
  SettleTracker settle;
  auto st = simulate(sim, [&](const Sample& s) {
    loads.add(s);
    settle.add(s);
  });
  if (!st) {
    Error e = st.error();
    e.message = fmt::format("{}: {}", run_name(p), e.message);
    return Unexpected{std::move(e)};
  }
  p.motion_time_s = st->motion_time_s;
  p.settled_time_s = settle.settled_s();
  p.max_abs_error_mm = st->max_abs_error_mm;
  p.loads = loads.finish();
  p.feasible = !p.loads.dynamic_exceeded();
  p.plan = st->plan;
  if (p.scheme != smoothing::Scheme::Planned) {
    // The chain as it ran (constant-acceleration stages at the path's highest feed).
    p.time_constants_s = smoothing::effective_time_constants(sim.filter);
  }
  return p;
}

TradeoffPoints run_tradeoff(const TradeoffSimulation& simulate, const kinematics::Machine& machine,
                            const SimConfig& base, const TradeoffSpec& spec,
                            ProgressMeter* progress) {
  auto jobs = tradeoff_jobs(base, spec);
  if (!jobs) return Unexpected{jobs.error()};
  std::vector<analysis::TradeoffPoint> points(jobs->size());
  ROTSYNC_TRY(
      run_into(points, spec.threads, progress, [&](std::size_t i, const CycleProgress& cycles) {
        return run_tradeoff_job(simulate, machine, (*jobs)[i], cycles);
      }));
  analysis::mark_pareto_front(points);
  return points;
}

TradeoffPoints run_tradeoff(const Path& path, const kinematics::Machine& machine,
                            const SimConfig& base, const TradeoffSpec& spec,
                            ProgressMeter* progress) {
  return run_tradeoff(
      [&](const SimConfig& sim, const SampleSink& sink) {
        return rotsync::simulate(path, machine, sim, sink);
      },
      machine, base, spec, progress);
}

TradeoffPoints run_tradeoff(const testpiece::ReversalConfig& test,
                            const kinematics::Machine& machine, const SimConfig& base,
                            const TradeoffSpec& spec, ProgressMeter* progress) {
  ROTSYNC_TRY(testpiece::validate(test, machine));
  auto path = testpiece::reversal_path(test, machine);
  if (!path) return Unexpected{path.error()};
  return run_tradeoff(*path, machine, analysis::reversal_sim_config(test, base), spec, progress);
}

TradeoffPoints run_tradeoff(const nc::Program& program, const kinematics::Machine& machine,
                            const SimConfig& base, const TradeoffSpec& spec,
                            const std::optional<testpiece::ReversalConfig>& reversal,
                            ProgressMeter* progress) {
  return run_tradeoff(
      [&](const SimConfig& sim, const SampleSink& sink) -> Result<SimStats> {
        auto r = simulate_program(program, machine, sim, sink, reversal);
        if (!r) return Unexpected{r.error()};
        return r->stats;
      },
      machine, base, spec, progress);
}

}  // namespace rotsync::run
