#include "rotsync/run/sweep.hpp"

#include <optional>

#include <fmt/format.h>

namespace rotsync::run {

namespace {

Result<void> check_spec(const SweepSpec& spec) {
  if (spec.tests.size() != spec.machines.size()) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("sweep: {} machines but tests for {}", spec.machines.size(),
                            spec.tests.size()));
  }
  return {};
}

}  // namespace

std::vector<double> sweep_weights(const SweepSpec& spec) {
  std::vector<double> w;
  if (!check_spec(spec)) return w;
  for (std::size_t mi = 0; mi < spec.machines.size(); ++mi)
    for (std::size_t fi = 0; fi < spec.filters.size(); ++fi)
      for (const auto& t : spec.tests[mi])
        for (std::size_t s = 0; s < spec.schemes.size(); ++s) {
          w.push_back(t.feed_mm_min > 0.0 ? t.length_mm / mm_per_min_to_mm_per_s(t.feed_mm_min) : 0.0);
        }
  return w;
}

Result<std::vector<SweepRun>> run_sweep(const SweepSpec& spec, ProgressMeter* progress) {
  ROTSYNC_TRY(check_spec(spec));
  std::vector<SweepRun> runs;
  for (std::size_t mi = 0; mi < spec.machines.size(); ++mi)
    for (std::size_t fi = 0; fi < spec.filters.size(); ++fi)
      for (std::size_t v = 0; v < spec.tests[mi].size(); ++v)
        for (std::size_t s = 0; s < spec.schemes.size(); ++s) runs.push_back({mi, fi, v, s, {}});
  std::vector<std::optional<Error>> errors(runs.size());
  parallel_for(
      runs.size(), spec.threads,
      [&](std::size_t k) {
        SweepRun& r = runs[k];
        SimConfig sim = spec.sims.empty() ? SimConfig{} : spec.sims[r.machine][r.filter];
        sim.scheme = spec.schemes[r.scheme];
        sim.filter = spec.filters[r.filter];
        if (progress) sim.progress = progress->for_run(k);
        auto got = analysis::run_reversal(spec.tests[r.machine][r.feed], spec.machines[r.machine], sim);
        if (got) {
          r.summary = *got;
        } else {
          errors[k] = got.error();
        }
        if (progress) progress->run_done(k);
      });
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (!errors[k]) continue;
    const SweepRun& r = runs[k];
    Error e = *errors[k];
    e.message = fmt::format("machine '{}', filter {}, feed {:g} mm/min, scheme {}: {}",
                            spec.machines[r.machine].name, r.filter + 1,
                            spec.tests[r.machine][r.feed].feed_mm_min,
                            smoothing::to_string(spec.schemes[r.scheme]), e.message);
    return Unexpected{std::move(e)};
  }
  return runs;
}

}  // namespace rotsync::run
