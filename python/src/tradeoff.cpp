// run/tradeoff.hpp: motion time against contour error of one reversal test (the CLI's
// `tradeoff`), here on threads or on any concurrent.futures-style executor (a Dask
// distributed.Client included): each run is `tradeoff_job(test, machine, base, spec, k)`,
// whose arguments pickle and whose result is the run as exact JSON text.
#include "rotsync/run/tradeoff.hpp"

#include <fmt/format.h>
#include <pybind11/eval.h>

#include "common.hpp"
#include "json_util.hpp"
#include "long_call.hpp"
#include "rotsync/report/tradeoff_report.hpp"
#include "rotsync/report/wire_json.hpp"

namespace rotsync::python {

namespace {

/// The docstring of rotsync.TradeoffSpec.
constexpr const char* k_tradeoff_spec_doc =
    "What rotsync.tradeoff runs (the CLI's `tradeoff`): MCS with the "
    "chains' time constants scaled, the ideal WCS scheme, planned "
    "runs over pairs of tolerances (mm, rad).";

run::TradeoffRequest request(const testpiece::ReversalConfig& test,
                             const kinematics::Machine& machine, const SimConfig& base,
                             const run::TradeoffSpec& spec) {
  run::TradeoffRequest q;
  q.test = test;
  q.machine = machine;
  q.base = detached(base);  // checks for Ctrl-C without the GIL
  q.spec = spec;
  q.out.clear();  // nothing written
  return q;
}

std::string tradeoff_job(const testpiece::ReversalConfig& test, const kinematics::Machine& machine,
                         const SimConfig& base, const run::TradeoffSpec& spec, std::size_t k) {
  const auto q = request(test, machine, base, spec);
  Result<analysis::TradeoffPoint> p = [&] {
    py::gil_scoped_release nogil;
    return run::tradeoff_job(q, k);
  }();
  return report::wire_json(unwrap(std::move(p))).dump();
}

py::object tradeoff(const testpiece::ReversalConfig& test, const kinematics::Machine& machine,
                    const SimConfig& base, const run::TradeoffSpec& spec,
                    const py::object& executor) {
  const auto q = request(test, machine, base, spec);
  if (executor.is_none()) {
    Result<run::TradeoffOutcome> done = [&] {
      py::gil_scoped_release nogil;
      return run::tradeoff(q);
    }();
    return json_text_to_py(report::tradeoff_json(unwrap(std::move(done)).report));
  }
  unwrap(run::validate(spec));
  const std::size_t n = run::tradeoff_runs(spec);
  const py::object job = py::module_::import("rotsync").attr("tradeoff_job");
  const py::object submit = executor.attr("submit");
  py::list futures;
  for (std::size_t k = 0; k < n; ++k) futures.append(submit(job, test, machine, base, spec, k));
  std::vector<analysis::TradeoffPoint> points;
  for (const auto& f : futures) {
    const auto text = f.attr("result")().cast<std::string>();
    points.push_back(unwrap(report::tradeoff_point_from_wire(nlohmann::json::parse(text))));
  }
  return json_text_to_py(report::tradeoff_json(unwrap(run::tradeoff_report(q, std::move(points)))));
}

}  // namespace

void init_tradeoff(py::module_& m) {
  readwrite(
      py::class_<run::TradeoffSpec>(m, "TradeoffSpec", k_tradeoff_spec_doc)
          .def(py::init([](std::vector<double> filter_scales, bool wcs,
                           std::vector<double> tolerances_mm,
                           std::vector<double> rotary_tolerances_rad, unsigned threads) {
                 run::TradeoffSpec s;
                 s.filter_scales = std::move(filter_scales);
                 s.wcs = wcs;
                 s.tolerances_mm = std::move(tolerances_mm);
                 s.rotary_tolerances_rad = std::move(rotary_tolerances_rad);
                 s.threads = threads;
                 return s;
               }),
               py::arg("filter_scales") = run::TradeoffSpec{}.filter_scales, py::arg("wcs") = true,
               py::arg("tolerances_mm") = run::TradeoffSpec{}.tolerances_mm,
               py::arg("rotary_tolerances_rad") = run::TradeoffSpec{}.rotary_tolerances_rad,
               py::arg("threads") = 0u),
      "filter_scales", &run::TradeoffSpec::filter_scales, "wcs", &run::TradeoffSpec::wcs,
      "tolerances_mm", &run::TradeoffSpec::tolerances_mm, "rotary_tolerances_rad",
      &run::TradeoffSpec::rotary_tolerances_rad, "threads", &run::TradeoffSpec::threads,
      "threads of a local run, 0 = every core")
      .def(
          "jobs", [](const run::TradeoffSpec& s) { return run::tradeoff_runs(s); },
          "Number of runs: scales + WCS + planned pairs.")
      .def(pickle_members(&run::TradeoffSpec::filter_scales, &run::TradeoffSpec::wcs,
                          &run::TradeoffSpec::tolerances_mm,
                          &run::TradeoffSpec::rotary_tolerances_rad, &run::TradeoffSpec::threads));
  m.def("_tradeoff_job", &tradeoff_job, py::arg("test"), py::arg("machine"), py::arg("base"),
        py::arg("spec"), py::arg("job"));
  // A Python function, so that pickle (and Dask's cloudpickle) send it by name.
  py::exec(R"PY(
def tradeoff_job(test, machine, base, spec, job):
    """Run job `job` of rotsync.tradeoff (order: MCS by scale, WCS, planned by pair) and
    return it as exact JSON text: what rotsync.tradeoff submits to an executor."""
    return _tradeoff_job(test, machine, base, spec, job)
)PY",
           m.attr("__dict__"));
  m.def("tradeoff", &tradeoff, py::arg("test"), py::arg("machine"), py::arg("base") = SimConfig{},
        py::arg("spec") = run::TradeoffSpec{}, py::arg("executor") = py::none(),
        "The trade-off of a reversal test as tradeoff.json (a dict: 'runs' with each run's "
        "settled time, max contour error, feasibility and 'pareto'). executor=None: here, on "
        "spec.threads threads. Otherwise every run is executor.submit(rotsync.tradeoff_job, "
        "test, machine, base, spec, k) and the front is marked over the results: a "
        "concurrent.futures executor or a Dask distributed.Client (docs/scale.md). Raises "
        "rotsync.Error naming the failed run.");
}

}  // namespace rotsync::python
