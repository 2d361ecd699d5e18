// run/sweep.hpp: the reversal test over machines x filters x feeds x schemes, on threads here
// or on any concurrent.futures-style executor (a Dask distributed.Client included): each job
// is `sweep_job(spec, k, ...)`, whose arguments and result (a summary.json record) pickle.
#include "rotsync/run/sweep.hpp"

#include <fmt/format.h>
#include <pybind11/eval.h>

#include "common.hpp"
#include "json_util.hpp"
#include "long_call.hpp"
#include "rotsync/report/reversal_report.hpp"

namespace rotsync::python {

namespace {

/// The docstring of rotsync.SweepSpec.
constexpr const char* k_sweep_spec_doc =
    "What rotsync.sweep runs: every machine x filter x feed x scheme "
    "(the CLI's `sweep`). tests[m][f] is the test at feed f on machine "
    "m; sims (optional) the controller model per machine x filter.";

using Labels = std::optional<std::vector<std::string>>;
using Warnings = std::optional<std::vector<std::vector<std::string>>>;

/// The filter settings' names: as given, else "1", "2", ...
std::vector<std::string> labels_of(const run::SweepSpec& spec, const Labels& labels) {
  if (labels) return *labels;
  std::vector<std::string> out;
  for (std::size_t i = 0; i < spec.filters.size(); ++i) out.push_back(std::to_string(i + 1));
  return out;
}

/// The runs' summary.json records (dicts), in the runs' order.
py::list records(const run::SweepSpec& spec, const std::vector<run::SweepRun>& runs,
                 const Labels& labels, bool accdec, const Warnings& warnings) {
  const auto table =
      unwrap(run::sweep_table(spec, runs, labels_of(spec, labels), accdec,
                              warnings.value_or(std::vector<std::vector<std::string>>{})));
  std::vector<report::ReversalRun> rr;
  for (const auto& c : table.cells) rr.push_back(c.run);
  return json_text_to_py(report::reversal_summary_json(rr));
}

/// `spec` for a call without the GIL: every controller model checks for Ctrl-C.
run::SweepSpec detached_spec(const run::SweepSpec& spec) {
  run::SweepSpec s = spec;
  if (s.sims.empty()) {
    s.sims.assign(s.machines.size(), std::vector<SimConfig>(s.filters.size()));
  }
  for (auto& row : s.sims) {
    for (auto& sim : row) sim = detached(sim);
  }
  return s;
}

py::dict sweep_job(const run::SweepSpec& spec, std::size_t k, const Labels& labels, bool accdec,
                   const Warnings& warnings) {
  const std::vector<run::SweepRun> jobs = run::sweep_jobs(spec);
  if (k >= jobs.size()) {
    throw_invalid(fmt::format("sweep_job: job must be in [0, {}) (got {})", jobs.size(), k));
  }
  const run::SweepSpec s = detached_spec(spec);
  Result<run::SweepRun> got = [&] {
    py::gil_scoped_release nogil;
    return run::run_sweep_job(s, jobs[k]);
  }();
  return records(spec, {unwrap(std::move(got))}, labels, accdec, warnings)[0];
}

py::list sweep(const run::SweepSpec& spec, const Labels& labels, bool accdec,
               const Warnings& warnings, const py::object& executor) {
  if (labels && labels->size() != spec.filters.size()) {
    throw_invalid(
        fmt::format("labels: one per filter ({}), got {}", spec.filters.size(), labels->size()));
  }
  if (executor.is_none()) {
    const run::SweepSpec s = detached_spec(spec);
    Result<std::vector<run::SweepRun>> runs = [&] {
      py::gil_scoped_release nogil;
      return run::run_sweep(s);
    }();
    return records(spec, unwrap(std::move(runs)), labels, accdec, warnings);
  }
  const std::size_t n = run::sweep_jobs(spec).size();
  if (n == 0) unwrap(run::run_sweep(spec));  // an inconsistent spec: its error
  const py::object job = py::module_::import("rotsync").attr("sweep_job");
  const py::object submit = executor.attr("submit");
  py::list futures;
  for (std::size_t k = 0; k < n; ++k) {
    futures.append(submit(job, spec, k, labels, accdec, warnings));
  }
  py::list rows;
  for (const auto& f : futures) rows.append(f.attr("result")());
  return rows;
}

}  // namespace

void init_sweep(py::module_& m) {
  readwrite(
      py::class_<run::SweepSpec>(m, "SweepSpec", k_sweep_spec_doc)
          .def(py::init([](std::vector<kinematics::Machine> machines,
                           std::vector<smoothing::FilterConfig> filters,
                           std::vector<std::vector<testpiece::ReversalConfig>> tests,
                           std::vector<smoothing::Scheme> schemes,
                           std::vector<std::vector<SimConfig>> sims, unsigned threads) {
                 return run::SweepSpec{std::move(machines),
                                       std::move(filters),
                                       std::move(tests),
                                       std::move(schemes),
                                       threads,
                                       std::move(sims)};
               }),
               py::arg("machines"), py::arg("filters"), py::arg("tests"), py::arg("schemes"),
               py::arg("sims") = std::vector<std::vector<SimConfig>>{}, py::arg("threads") = 0u),
      "machines", &run::SweepSpec::machines, "filters", &run::SweepSpec::filters, "tests",
      &run::SweepSpec::tests, "schemes", &run::SweepSpec::schemes, "sims", &run::SweepSpec::sims,
      "threads", &run::SweepSpec::threads, "threads of a local sweep, 0 = every core")
      .def(
          "jobs", [](const run::SweepSpec& s) { return run::sweep_jobs(s).size(); },
          "Number of runs (jobs): machines x filters x feeds x schemes.")
      .def(pickle_members(&run::SweepSpec::machines, &run::SweepSpec::filters,
                          &run::SweepSpec::tests, &run::SweepSpec::schemes, &run::SweepSpec::sims,
                          &run::SweepSpec::threads));
  m.def("_sweep_job", &sweep_job, py::arg("spec"), py::arg("job"), py::arg("labels") = py::none(),
        py::arg("accdec") = false, py::arg("warnings") = py::none());
  // A Python function, so that pickle (and Dask's cloudpickle) send it by name: a bound C++
  // function does not pickle.
  py::exec(R"PY(
def sweep_job(spec, job, labels=None, accdec=False, warnings=None):
    """Run job `job` of rotsync.sweep(spec) (order machine, filter, feed, scheme, the last
    fastest) and return its summary.json record (a dict): what rotsync.sweep submits to an
    executor; workers find it by name (import rotsync)."""
    return _sweep_job(spec, job, labels, accdec, warnings)
)PY",
           m.attr("__dict__"));
  m.def("sweep", &sweep, py::arg("spec"), py::arg("labels") = py::none(), py::arg("accdec") = false,
        py::arg("warnings") = py::none(), py::arg("executor") = py::none(),
        "Every run of the sweep as summary.json records (dicts, the records of `rotsync sweep`'s "
        "summary.json), in job order. executor=None: here, on spec.threads threads. Otherwise "
        "every job is executor.submit(rotsync.sweep_job, spec, k, labels, accdec, warnings) and "
        "the records are the futures' results in job order: a concurrent.futures executor or a "
        "Dask distributed.Client (docs/scale.md). labels name the filters (default '1', '2', "
        "...); accdec: the labels are --accdec specs; warnings[m]: kept in machine m's runs. "
        "Raises rotsync.Error naming the failed run.");
}

}  // namespace rotsync::python
