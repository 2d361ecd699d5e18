// servo/servo.hpp: position/velocity loops per axis after the filters (SimConfig.servo).
#include "rotsync/servo/servo.hpp"

#include <fmt/format.h>

#include "common.hpp"
#include "rotsync/servo/spec.hpp"

namespace rotsync::python {

using namespace rotsync::servo;

namespace {

std::string repr(const AxisServo& a) {
  std::string loop = "None";
  if (a.velocity_loop) {
    loop = fmt::format("VelocityLoop(kp_per_s={}, ti_s={}, drive_s={})", a.velocity_loop->kp_per_s,
                       a.velocity_loop->ti_s, a.velocity_loop->drive_s);
  }
  return fmt::format("AxisServo(kv_per_s={}, velocity_ff={}, accel_ff={}, velocity_loop={})",
                     a.kv_per_s, a.velocity_ff, a.accel_ff, loop);
}

py::tuple axis_state(const AxisServo& a) {
  py::object loop = py::none();
  if (a.velocity_loop) {
    loop =
        py::make_tuple(a.velocity_loop->kp_per_s, a.velocity_loop->ti_s, a.velocity_loop->drive_s);
  }
  return py::make_tuple(a.kv_per_s, a.velocity_ff, a.accel_ff, loop);
}

AxisServo axis_from(const py::tuple& t) {
  AxisServo a{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>(), std::nullopt};
  if (!t[3].is_none()) {
    auto l = t[3].cast<py::tuple>();
    a.velocity_loop = VelocityLoop{l[0].cast<double>(), l[1].cast<double>(), l[2].cast<double>()};
  }
  return a;
}

}  // namespace

void init_servo(py::module_& m, py::module_& sub) {
  readwrite(
      py::class_<VelocityLoop>(m, "VelocityLoop", "PI velocity loop with a first-order drive.")
          .def(py::init([](double kp, double ti, double td) {
                 return VelocityLoop{kp, ti, td};
               }),
               py::arg("kp_per_s") = 600.0, py::arg("ti_s") = 0.01, py::arg("drive_s") = 0.0005),
      "kp_per_s", &VelocityLoop::kp_per_s, "proportional gain Kp, 1/s (CLI kp)", "ti_s",
      &VelocityLoop::ti_s, "integral time Ti, s (CLI ti)", "drive_s", &VelocityLoop::drive_s,
      "drive time constant Td, s (CLI td)");

  readwrite(
      py::class_<AxisServo>(
          m, "AxisServo",
          "Servo of one axis (CLI --servo kv=,ff=[,aff=,kp=,ti=,td=]): position loop "
          "gain Kv, velocity and acceleration feedforward, optional velocity loop.")
          .def(py::init([](double kv, double ff, double aff, std::optional<VelocityLoop> loop) {
                 return AxisServo{kv, ff, aff, loop};
               }),
               py::arg("kv_per_s") = 30.0, py::arg("velocity_ff") = 0.0, py::arg("accel_ff") = 0.0,
               py::arg("velocity_loop") = py::none()),
      "kv_per_s", &AxisServo::kv_per_s, "position loop gain Kv, 1/s", "velocity_ff",
      &AxisServo::velocity_ff, "velocity feedforward in [0, 1]", "accel_ff", &AxisServo::accel_ff,
      "acceleration feedforward in [0, 1] (needs a velocity loop)", "velocity_loop",
      &AxisServo::velocity_loop,
      "VelocityLoop or None (ideal velocity loop); a copy: assign to change")
      .def(py::pickle([](const AxisServo& a) { return axis_state(a); },
                      [](const py::tuple& t) { return axis_from(t); }))
      .def("__repr__", &repr);

  py::class_<ServoConfig>(m, "ServoConfig", "Servos of the five axes [X, Y, Z, R1, R2].")
      .def(py::init<>())
      .def(py::init([](const AxisServo& all) {
             ServoConfig c;
             c.axes.fill(all);
             return c;
           }),
           py::arg("all"), "every axis with the same servo")
      .def(py::init([](const std::array<AxisServo, 5>& axes) { return ServoConfig{axes}; }),
           py::arg("axes"))
      .def_readwrite("axes", &ServoConfig::axes,
                     "list of 5 AxisServo (a copy: assign a new list to change)")
      .def(py::pickle(
          [](const ServoConfig& c) {
            py::list l;
            for (const AxisServo& a : c.axes) l.append(axis_state(a));
            return py::make_tuple(l);
          },
          [](const py::tuple& t) {
            ServoConfig c;
            auto l = t[0].cast<py::list>();
            for (std::size_t i = 0; i < 5; ++i) c.axes[i] = axis_from(l[i].cast<py::tuple>());
            return c;
          }))
      .def("__repr__", [](const ServoConfig& c) {
        std::string s = "ServoConfig([";
        for (std::size_t i = 0; i < 5; ++i) s += (i ? ", " : "") + repr(c.axes[i]);
        return s + "])";
      });
  m.def(
      "validate", [](const ServoConfig& c) { unwrap(validate(c)); }, py::arg("servo"),
      "Check Kv in [0.01, 1e4] 1/s, feedforwards in [0, 1] (acceleration feedforward only with a "
      "velocity loop), Kp in [0.01, 1e5] 1/s, Ti in [1e-5, 10] s, Td in [1e-6, 1] s; raises "
      "rotsync.Error "
      "naming the axis and the value.");
  m.def(
      "parse_servo",
      [](const std::string& text, const AxisServo& base) {
        AxisServo a = base;
        unwrap(parse_servo(text, a));
        ServoConfig c;
        c.axes.fill(a);
        unwrap(validate(c));
        return a;
      },
      py::arg("spec"), py::arg("base") = AxisServo{},
      "Parse a servo spec as the CLI's --servo takes it (e.g. 'kv=30,ff=0.9,kp=600'), applied "
      "onto `base`; validated, raises rotsync.Error.");
  m.def("settle_time_s", validated<ServoConfig>(settle_time_s), py::arg("servo"),
        "Time after which the loops' transients have decayed: 14/Kv of the slowest axis (+14 Ti).");
  m.def("max_lag_s", validated<ServoConfig>(max_lag_s), py::arg("servo"),
        "Delay of the actual position behind the command on a ramp, (1 - f_v)/Kv of the slowest "
        "axis, s.");

  py::class_<AxisLoop>(m, "AxisLoop", "Streaming servo of one axis at a fixed cycle.")
      .def(py::init([](const AxisServo& a, double cycle_s) {
             ServoConfig c;
             c.axes.fill(a);
             unwrap(validate(c));
             require_cycle(cycle_s);
             return AxisLoop(a, cycle_s);
           }),
           py::arg("servo"), py::arg("cycle_s") = 0.001)
      .def("reset", &AxisLoop::reset, py::arg("position"), "standstill at position")
      .def("step", &AxisLoop::step, py::arg("command"),
           "one cycle: the command at the end of the cycle; returns the actual position")
      .def(
          "run",
          [](AxisLoop& loop,
             const py::array_t<double, py::array::c_style | py::array::forcecast>& c) {
            if (c.ndim() != 1 || c.shape(0) < 1)
              throw_invalid("command: expected an array of shape (N,) with N >= 1");
            const py::ssize_t n = c.shape(0);
            std::vector<double> out(static_cast<std::size_t>(n));
            loop.reset(c.at(0));
            for (py::ssize_t i = 0; i < n; ++i)
              out[static_cast<std::size_t>(i)] = loop.step(c.at(i));
            return to_numpy(std::move(out), {n});
          },
          py::arg("command"), "reset to command[0], then step every sample; (N,) in, (N,) out");

  mirror(m, sub,
         {"VelocityLoop", "AxisServo", "ServoConfig", "validate", "settle_time_s", "max_lag_s",
          "AxisLoop"});
}

}  // namespace rotsync::python
