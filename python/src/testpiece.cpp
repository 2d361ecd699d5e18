// testpiece/reversal.hpp: the reversal test path (§2 of the paper) and its A/B variants.
#include <fmt/format.h>

#include "common.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::python {

using namespace rotsync::testpiece;

namespace {
char one_letter(const std::string& s) {
  // A wrong letter is reported by validate() (as the library's reversal_geometry); only the
  // length here, in the same words.
  if (s.size() != 1) throw_invalid("axis must be one of C, A, B (got '" + s + "')");
  return s[0];
}
}  // namespace

void init_testpiece(py::module_& m, py::module_& sub) {
  readwrite(
      readwrite(py::class_<ReversalConfig>(
                    m, "ReversalConfig",
                    "Parameters of the reversal test (defaults: the paper's C test at "
                    "F9180, X0 = 121.286 mm, 45 deg peak over 183.6 mm).")
                    .def(py::init([](const std::string& axis, double feed, double offset,
                                     std::optional<double> y_start, double length, double peak,
                                     int blocks) {
                           return ReversalConfig{one_letter(axis), feed, offset, y_start,
                                                 length,           peak, blocks};
                         }),
                         py::arg("axis") = "C", py::arg("feed_mm_min") = 9180.0,
                         py::arg("offset_mm") = 121.286, py::arg("y_start_mm") = py::none(),
                         py::arg("length_mm") = 183.6, py::arg("peak_deg") = 45.0,
                         py::arg("blocks_per_half") = 1)
                    .def_property(
                        "axis", [](const ReversalConfig& c) { return std::string(1, c.axis); },
                        [](ReversalConfig& c, const std::string& s) { c.axis = one_letter(s); },
                        "reversing rotary axis: 'A', 'B' or 'C'"),
                "feed_mm_min", &ReversalConfig::feed_mm_min, "tool-tip feed F in the WCS, mm/min",
                "offset_mm", &ReversalConfig::offset_mm,
                "X0: distance of the line from the axis, mm")
          .def_property(
              "y_start_mm", [](const ReversalConfig& c) { return c.y_start(); },
              [](ReversalConfig& c, std::optional<double> y) { c.y_start_mm = y; },
              "start of the line along the feed, mm (None: centred, -length/2)"),
      "length_mm", &ReversalConfig::length_mm, "length of the line, mm", "peak_deg",
      &ReversalConfig::peak_deg, "rotary angle at the middle, deg", "blocks_per_half",
      &ReversalConfig::blocks_per_half, "straight segments per half")
      .def(py::pickle(
          [](const ReversalConfig& c) {
            return py::make_tuple(std::string(1, c.axis), c.feed_mm_min, c.offset_mm, c.y_start_mm,
                                  c.length_mm, c.peak_deg, c.blocks_per_half);
          },
          [](const py::tuple& t) {
            return ReversalConfig{one_letter(t[0].cast<std::string>()),
                                  t[1].cast<double>(),
                                  t[2].cast<double>(),
                                  t[3].cast<std::optional<double>>(),
                                  t[4].cast<double>(),
                                  t[5].cast<double>(),
                                  t[6].cast<int>()};
          }))
      .def("__repr__", [](const ReversalConfig& c) {
        return fmt::format(
            "ReversalConfig(axis='{}', feed_mm_min={}, offset_mm={}, y_start_mm={}, "
            "length_mm={}, peak_deg={}, blocks_per_half={})",
            c.axis, c.feed_mm_min, c.offset_mm, c.y_start(), c.length_mm, c.peak_deg,
            c.blocks_per_half);
      });

  readonly(py::class_<ReversalGeometry>(m, "ReversalGeometry", "Directions of a test variant."),
           "error_dir", &ReversalGeometry::error_dir, "n, WCS", "feed_dir",
           &ReversalGeometry::feed_dir, "f, WCS");
  m.def(
      "reversal_geometry",
      [](const std::string& a) { return unwrap(reversal_geometry(one_letter(a))); },
      py::arg("axis"), "Error and feed directions of the test for axis 'C', 'B' or 'A'.");
  m.def(
      "validate",
      [](const ReversalConfig& c, const kinematics::Machine& mc) { unwrap(validate(c, mc)); },
      py::arg("cfg"), py::arg("machine"),
      "Check test parameters (messages name the fields, e.g. feed_mm_min, and the error's "
      "field attribute is that name) and that the machine has the axis; raises rotsync.Error.");
  m.def("clamp_peak_to_travel", &clamp_peak_to_travel, py::arg("cfg"), py::arg("machine"),
        "Clamp cfg.peak_deg (in place) into the reversing axis's travel; the warning when it was "
        "clamped, else None (CLI --allow-travel).");
  m.def("reversal_omega", &reversal_omega, py::arg("cfg"),
        "Angular velocity of the reversing axis, |peak| / (half length / F), rad/s.");
  m.def(
      "reversal_path",
      [](const ReversalConfig& c, const kinematics::Machine& mc) {
        return unwrap(reversal_path(c, mc));
      },
      py::arg("cfg"), py::arg("machine"),
      "The test as a Path (rotary angles on every point, orientation from FK).");

  mirror(m, sub,
         {"ReversalConfig", "ReversalGeometry", "reversal_geometry", "validate",
          "clamp_peak_to_travel", "reversal_omega", "reversal_path"});
}

}  // namespace rotsync::python
