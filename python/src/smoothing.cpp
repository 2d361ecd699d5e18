// smoothing/filter.hpp and smoothing/scheme.hpp: FIR chains, kernels, moments, schemes.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/operators.h>

#include <variant>

#include "common.hpp"
#include "rotsync/interp/feed_profile.hpp"
#include "rotsync/interp/planner.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/smoothing/scheme.hpp"
#include "rotsync/smoothing/spec.hpp"

namespace rotsync::python {

using namespace rotsync::smoothing;
using interp::FeedProfile;
using interp::FeedProfileConfig;

namespace {

/// FilterChain<N> for the channel counts the simulation uses (1: path length, 5: axes).
class PyFilterChain {
 public:
  PyFilterChain(const FilterConfig& cfg, int channels) {
    unwrap(validate(cfg));
    if (channels == 1) {
      chain_ = FilterChain<1>(cfg);
    } else if (channels == 5) {
      chain_ = FilterChain<5>(cfg);
    } else {
      throw_invalid("channels must be 1 or 5 (got " + std::to_string(channels) + ")");
    }
  }
  [[nodiscard]] int channels() const { return chain_.index() == 0 ? 1 : 5; }

  void reset(const py::handle& v) {
    const std::vector<double> x = row(v);
    std::visit([&](auto& c) { c.reset(to_arr<decltype(c)>(x.data())); }, chain_);
  }
  py::array_t<double> step(const py::handle& v) {
    const std::vector<double> x = row(v);
    std::vector<double> out;
    std::visit(
        [&](auto& c) {
          const auto y = c.step(to_arr<decltype(c)>(x.data()));
          out.assign(y.begin(), y.end());
        },
        chain_);
    return to_numpy(std::move(out), {static_cast<py::ssize_t>(channels())});
  }
  /// Reset to x[0], then step every row; (N,) or (N, channels) in, same shape out.
  py::array_t<double> run(const py::handle& obj) {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    const int ch = channels();
    const bool flat = a && a.ndim() == 1 && ch == 1;
    if (!a || !(flat || (a.ndim() == 2 && a.shape(1) == ch)) || a.shape(0) < 1) {
      throw_invalid("x: expected an array of shape (N, " + std::to_string(ch) + ")" +
                    (ch == 1 ? " or (N,)" : "") + " with N >= 1");
    }
    const py::ssize_t n = a.shape(0);
    const double* p = a.data();
    std::vector<double> out(static_cast<std::size_t>(n * ch));
    std::visit(
        [&](auto& c) {
          using C = std::decay_t<decltype(c)>;
          c.reset(to_arr<C>(p));
          for (py::ssize_t i = 0; i < n; ++i) {
            const auto y = c.step(to_arr<C>(p + i * ch));
            std::copy(y.begin(), y.end(), out.begin() + i * ch);
          }
        },
        chain_);
    return flat ? to_numpy(std::move(out), {n}) : to_numpy(std::move(out), {n, ch});
  }

 private:
  template <class C>
  static typename std::decay_t<C>::Vec to_arr(const double* p) {
    typename std::decay_t<C>::Vec v{};
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = p[i];
    return v;
  }
  std::vector<double> row(const py::handle& obj) const {
    auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
    const auto ch = static_cast<py::ssize_t>(channels());
    if (!a || a.size() != ch || a.ndim() > 1) {
      throw_invalid("expected " + std::to_string(ch) + " value(s), one per channel");
    }
    return {a.data(), a.data() + ch};
  }
  std::variant<FilterChain<1>, FilterChain<5>> chain_{FilterChain<1>(FilterConfig{})};
};

}  // namespace

void init_smoothing(py::module_& m, py::module_& sub) {
  py::enum_<StageKind>(m, "StageKind",
                       "Filter family of one stage (docs/math/accdec-families.md): MovingAverage "
                       "(CLI fir), Exponential (exp), Bell (bell), ConstAccel (const-acc: moving "
                       "average of T = feed / accel_mm_s2).")
      .value("MovingAverage", StageKind::MovingAverage)
      .value("Exponential", StageKind::Exponential)
      .value("Bell", StageKind::Bell)
      .value("ConstAccel", StageKind::ConstAccel);
  m.def("stage_kind_name", &enum_name<StageKind>, py::arg("kind"),
        "The CLI's name of a stage kind: fir, exp, bell, const-acc (C++ to_string(StageKind)).");
  readwrite(py::class_<Stage>(m, "Stage", "One stage of a filter chain.")
                .def(py::init([](StageKind k, double t, double a) {
                       return Stage{k, t, a};
                     }),
                     py::arg("kind") = StageKind::MovingAverage, py::arg("time_constant_s") = 0.1,
                     py::arg("accel_mm_s2") = 0.0),
            "kind", &Stage::kind, "time_constant_s", &Stage::time_constant_s,
            "T, s (ConstAccel: set by resolve_feed)", "accel_mm_s2", &Stage::accel_mm_s2,
            "ConstAccel only: steady acceleration A, mm/s^2")
      .def(py::self == py::self)
      .def(pickle_members(&Stage::kind, &Stage::time_constant_s, &Stage::accel_mm_s2))
      .def("__repr__", [](const Stage& s) {
        return s.kind == StageKind::ConstAccel
                   ? fmt::format("Stage(ConstAccel, accel_mm_s2={}, time_constant_s={})",
                                 s.accel_mm_s2, s.time_constant_s)
                   : fmt::format("Stage({}, time_constant_s={})", to_string(s.kind),
                                 s.time_constant_s);
      });
  readwrite(py::class_<FilterConfig>(
                m, "FilterConfig",
                "A chain of stages at a fixed cycle. Default: the paper's two moving "
                "averages T1 = 0.1 s, T2 = 0.064 s, 1 ms cycle.")
                .def(py::init<>())
                .def(py::init([](std::vector<Stage> st, double c) {
                       return FilterConfig{std::move(st), c};
                     }),
                     py::arg("stages"), py::arg("cycle_s") = 0.001),
            "stages", &FilterConfig::stages, "list of Stage (assign a new list to change)",
            "cycle_s", &FilterConfig::cycle_s, "s")
      .def(py::self == py::self)
      .def(pickle_members(&FilterConfig::stages, &FilterConfig::cycle_s))
      .def("__repr__", [](const FilterConfig& c) {
        std::vector<std::string> t;
        for (const Stage& s : c.stages) {
          t.push_back(s.kind == StageKind::ConstAccel
                          ? fmt::format("const-acc:{}", s.accel_mm_s2)
                          : fmt::format("{}:{}", to_string(s.kind), s.time_constant_s));
        }
        return fmt::format("FilterConfig([{}], cycle_s={})", fmt::join(t, ", "), c.cycle_s);
      });
  m.def("paper_filter", &paper_filter,
        "Two moving averages, T1 = 0.1 s, T2 = 0.064 s, 1 ms cycle (§4.5).");
  m.def("moving_average_chain", &moving_average_chain, py::arg("t_s"), py::arg("cycle_s") = 0.001,
        "A moving-average chain from time constants (s).");
  m.def(
      "validate", [](const FilterConfig& c) { unwrap(validate(c)); }, py::arg("filter"),
      "Check a filter (1 to 16 stages, cycle in (0, 0.1] s, each T in [cycle, 10] s); raises "
      "rotsync.Error naming the value and its range.");
  m.def("taps", validated<FilterConfig>(taps), py::arg("filter"),
        "Taps n = round(T / cycle) of each stage.");
  m.def("effective_time_constants", validated<FilterConfig>(effective_time_constants),
        py::arg("filter"), "Time constants actually used, n * cycle (s).");
  m.def("span_cycles", validated<FilterConfig>(span_cycles), py::arg("filter"),
        "Cycles from the first input sample to the last that affects the output.");
  m.def(
      "kernel",
      [](const FilterConfig& c) {
        unwrap(validate(c));
        std::vector<double> k = kernel(c);
        const auto n = static_cast<py::ssize_t>(k.size());
        return to_numpy(std::move(k), {n});
      },
      py::arg("filter"),
      "Impulse response of the chain, one weight per cycle of delay (sums to 1).");
  readonly(py::class_<KernelMoments>(m, "KernelMoments", "Moments of a kernel (delays in s)."),
           "mean_delay_s", &KernelMoments::mean_delay_s, "variance_s2", &KernelMoments::variance_s2)
      .def("__repr__", [](const KernelMoments& k) {
        return fmt::format("KernelMoments(mean_delay_s={}, variance_s2={})", k.mean_delay_s,
                           k.variance_s2);
      });
  m.def(
      "moments",
      [](const std::vector<double>& h, double cycle_s) {
        require_cycle(cycle_s);
        for (double w : h) require_finite(w, "kernel weight");
        return moments(h, cycle_s);
      },
      py::arg("kernel"), py::arg("cycle_s"),
      "Mean delay and variance of a kernel (weights per cycle).");
  m.def(
      "stage_moments",
      [](const Stage& st, double cycle_s) {
        FilterConfig c;
        c.cycle_s = cycle_s;
        c.stages = {st};
        if (st.kind == StageKind::ConstAccel) c.stages[0].kind = StageKind::MovingAverage;
        unwrap(validate(c));  // the stage at its current time constant
        return stage_moments(st, cycle_s);
      },
      py::arg("stage"), py::arg("cycle_s"),
      "Closed-form moments of one stage at a cycle (ConstAccel: its current time constant).");
  m.def("chain_moments", validated<FilterConfig>(chain_moments), py::arg("filter"),
        "Sum of stage_moments over the chain.");
  m.def("depends_on_feed", &depends_on_feed, py::arg("filter"),
        "True if the chain has ConstAccel stages (time constants depend on the feed).");
  m.def("resolve_feed", unwrapped<const FilterConfig&, double>(resolve_feed), py::arg("filter"),
        py::arg("feed_mm_s"),
        "The chain for a run at programmed feed F (mm/s): ConstAccel stages get T = F / A. Raises "
        "rotsync.Error naming feed and acceleration if a T leaves [cycle, 10] s.");
  m.def("is_symmetric", &is_symmetric, py::arg("filter"),
        "True if every stage kernel is symmetric about its mean (no Exponential stage).");
  m.def(
      "exponential_length",
      [](double t, double cycle_s) {
        unwrap(validate(FilterConfig{{Stage{StageKind::Exponential, t}}, cycle_s}));
        return exponential_length(t, cycle_s);
      },
      py::arg("time_constant_s"), py::arg("cycle_s"),
      "Truncated kernel length of an Exponential stage, ceil(ln(1e9) T / cycle) + 1.");

  // smoothing/spec.hpp: the CLI's --accdec language
  m.def(
      "parse_accdec",
      [](const std::string& text, double cycle_s) {
        const AccDecSpec spec = unwrap(parse_accdec(text));
        FilterConfig f = unwrap(accdec_filter(spec, cycle_s));
        return py::make_tuple(f, spec.before ? py::cast(*spec.before) : py::none());
      },
      py::arg("spec"), py::arg("cycle_s") = 0.001,
      "Parse an acc/dec spec as the CLI's --accdec takes it (e.g. 'fir:0.1,0.064', "
      "'before:acc=2000,jerk=50000+exp:0.01'): returns (FilterConfig, FeedProfileConfig or "
      "None), validated; raises rotsync.Error.");

  // interp/feed_profile.hpp
  readwrite(py::class_<FeedProfileConfig>(
                m, "FeedProfileConfig",
                "Acc/dec before interpolation: S-curve feed profile along the path "
                "(CLI --accdec before:acc=A,jerk=J[,axis-limits=0|1]).")
                .def(py::init([](double a, double j, bool lim) {
                       return FeedProfileConfig{a, j, lim};
                     }),
                     py::arg("accel_mm_s2") = 2000.0, py::arg("jerk_mm_s3") = 50000.0,
                     py::arg("axis_limits") = true),
            "accel_mm_s2", &FeedProfileConfig::accel_mm_s2, "A: path acceleration limit, mm/s^2",
            "jerk_mm_s3", &FeedProfileConfig::jerk_mm_s3, "J: path jerk limit, mm/s^3",
            "axis_limits", &FeedProfileConfig::axis_limits,
            "also respect the machine's axis velocity/acceleration limits")
      .def(pickle_members(&FeedProfileConfig::accel_mm_s2, &FeedProfileConfig::jerk_mm_s3,
                          &FeedProfileConfig::axis_limits))
      .def("__repr__", [](const FeedProfileConfig& c) {
        return fmt::format("FeedProfileConfig(accel_mm_s2={}, jerk_mm_s3={}, axis_limits={})",
                           c.accel_mm_s2, c.jerk_mm_s3, c.axis_limits ? "True" : "False");
      });
  m.def(
      "validate", [](const FeedProfileConfig& c) { unwrap(validate(c)); }, py::arg("profile"),
      "Check A in (0, 1e8] mm/s^2, J in (0, 1e12] mm/s^3, A/J <= 10 s; raises rotsync.Error.");
  // interp/planner.hpp
  readwrite(
      py::class_<interp::PlannerConfig>(
          m, "PlannerConfig",
          "Settings of the planned scheme (docs/math/planner.md): blend tolerances at the path's "
          "kinks (CLI --tolerance MM, --rotary-tolerance DEG; here in mm and rad), the planning "
          "grid and the verification rounds.")
          .def(py::init([](double tol, double rtol, double grid, int repairs) {
                 return interp::PlannerConfig{tol, rtol, grid, repairs};
               }),
               py::arg("tolerance_mm") = interp::PlannerConfig{}.tolerance_mm,
               py::arg("rotary_tolerance_rad") = interp::PlannerConfig{}.rotary_tolerance_rad,
               py::arg("grid_mm") = interp::PlannerConfig{}.grid_mm,
               py::arg("max_repairs") = interp::PlannerConfig{}.max_repairs),
      "tolerance_mm", &interp::PlannerConfig::tolerance_mm,
      "tip blend tolerance, mm, [0, 10] (0 = exact path)", "rotary_tolerance_rad",
      &interp::PlannerConfig::rotary_tolerance_rad,
      "orientation (rotary) blend tolerance, rad, [0, 0.2] (0 = exact path)", "grid_mm",
      &interp::PlannerConfig::grid_mm,
      "grid spacing along the path, mm, (0, 100] (programmed angles: up to 64 "
      "times that in the middle of slowly turning segments)",
      "max_repairs", &interp::PlannerConfig::max_repairs, "verification rounds, [0, 1000]")
      .def(pickle_members(&interp::PlannerConfig::tolerance_mm,
                          &interp::PlannerConfig::rotary_tolerance_rad,
                          &interp::PlannerConfig::grid_mm, &interp::PlannerConfig::max_repairs))
      .def("__repr__", [](const interp::PlannerConfig& c) {
        return fmt::format(
            "PlannerConfig(tolerance_mm={}, rotary_tolerance_rad={}, grid_mm={}, "
            "max_repairs={})",
            c.tolerance_mm, c.rotary_tolerance_rad, c.grid_mm, c.max_repairs);
      });
  m.def(
      "validate", [](const interp::PlannerConfig& c) { unwrap(validate(c)); }, py::arg("planner"),
      "Check the PlannerConfig ranges; raises rotsync.Error.");
  readonly(
      py::class_<interp::PlanStats>(m, "PlanStats",
                                    "What the planned scheme reports: tolerances used, largest tip "
                                    "and orientation deviations of the blended path, jerk window, "
                                    "grid nodes, repairs, verified."),
      "tolerance_mm", &interp::PlanStats::tolerance_mm, "rotary_tolerance_rad",
      &interp::PlanStats::rotary_tolerance_rad, "max_tip_deviation_mm",
      &interp::PlanStats::max_tip_deviation_mm, "max_orientation_deviation_rad",
      &interp::PlanStats::max_orientation_deviation_rad, "jerk_window_s",
      &interp::PlanStats::jerk_window_s, "nodes", &interp::PlanStats::nodes, "repairs",
      &interp::PlanStats::repairs, "verified", &interp::PlanStats::verified,
      "the last verification found every axis within its limits")
      .def("__repr__", [](const interp::PlanStats& p) {
        return fmt::format(
            "PlanStats(tolerance_mm={}, rotary_tolerance_rad={}, "
            "max_tip_deviation_mm={}, max_orientation_deviation_rad={}, verified={})",
            p.tolerance_mm, p.rotary_tolerance_rad, p.max_tip_deviation_mm,
            p.max_orientation_deviation_rad, p.verified ? "True" : "False");
      });
  py::class_<FeedProfile>(m, "FeedProfile", "The planned S-curve profile, sampled at the cycle.")
      .def_static(
          "plan",
          [](const Path& p, const kinematics::Machine& mc, const FeedProfileConfig& c,
             double cycle_s,
             double settle_s) { return unwrap(FeedProfile::plan(p, mc, c, cycle_s, settle_s)); },
          py::arg("path"), py::arg("machine"), py::arg("cfg"), py::arg("cycle_s") = 0.001,
          py::arg("settle_s") = 0.0, "Plan for a path on a machine; raises rotsync.Error.")
      .def("motion_time_s", &FeedProfile::motion_time_s,
           "planned motion plus the jerk filter's span, s")
      .def_property_readonly(
          "speed_limits",
          [](const FeedProfile& f) { return std::vector<double>(f.speed_limits()); },
          "speed limit of each segment (index of its arriving point), mm/s")
      .def_property_readonly(
          "junction_speeds",
          [](const FeedProfile& f) { return std::vector<double>(f.junction_speeds()); },
          "planned speed at each path point, mm/s")
      .def(
          "run",
          [](FeedProfile& f) {
            std::vector<double> t, s;
            interp::RefSample r;
            while (f.next(r)) {
              t.push_back(r.t_s);
              s.push_back(r.s_mm);
            }
            const auto n = static_cast<py::ssize_t>(t.size());
            py::dict out;
            out["t"] = to_numpy(std::move(t), {n});
            out["s"] = to_numpy(std::move(s), {n});
            return out;
          },
          "every remaining cycle: dict of t (N,) s and s (N,) reference path length, mm");

  py::class_<PyFilterChain>(m, "FilterChain",
                            "Streaming filter chain over 1 or 5 channels (FilterChain<N>).")
      .def(py::init<const FilterConfig&, int>(), py::arg("filter"), py::arg("channels") = 5)
      .def_property_readonly("channels", &PyFilterChain::channels)
      .def("reset", &PyFilterChain::reset, py::arg("value"),
           "fill every stage with a constant value (standstill)")
      .def("step", &PyFilterChain::step, py::arg("x"), "one cycle: push x, return the output")
      .def("run", &PyFilterChain::run, py::arg("x"),
           "reset to x[0], then filter every row of x ((N, channels) or (N,) for 1 channel)");

  py::enum_<Scheme>(m, "Scheme",
                    "Where the filters act: Mcs (each machine axis) or Wcs (the path length).")
      .value("Mcs", Scheme::Mcs)
      .value("Wcs", Scheme::Wcs)
      .value("Planned", Scheme::Planned);
  def_names<Scheme>(m, "scheme", "'mcs' or 'wcs'", "parse_scheme", &parse_scheme,
                    "Scheme from 'mcs' / 'wcs', or None");

  mirror(m, sub,
         {"stage_kind_name", "stage_moments", "chain_moments", "depends_on_feed", "resolve_feed",
          "is_symmetric", "exponential_length", "FeedProfileConfig", "FeedProfile", "PlannerConfig",
          "PlanStats"});
  mirror(m, sub,
         {"StageKind", "Stage", "FilterConfig", "paper_filter", "moving_average_chain", "validate",
          "taps", "effective_time_constants", "span_cycles", "kernel", "KernelMoments", "moments",
          "FilterChain", "Scheme", "to_string", "parse_scheme"});
}

}  // namespace rotsync::python
