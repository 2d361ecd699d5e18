// types.hpp: units and poses. Vectors are numpy arrays; Axes5 is an array of 5 [X Y Z R1 R2].
#include "common.hpp"

namespace rotsync::python {

void init_types(py::module_& m) {
  m.attr("k_pi") = k_pi;
  m.attr("k_axis_count") = k_axis_count;
  m.def("deg_to_rad", &deg_to_rad, py::arg("deg"), "Degrees to radians.");
  m.def("rad_to_deg", &rad_to_deg, py::arg("rad"), "Radians to degrees.");
  m.def("mm_per_min_to_mm_per_s", &mm_per_min_to_mm_per_s, py::arg("f"),
        "mm/min (NC feed) to mm/s.");
  m.def("mm_per_s_to_mm_per_min", &mm_per_s_to_mm_per_min, py::arg("v"), "mm/s to mm/min.");
  m.def("rad_per_s_to_deg_per_min", &rad_per_s_to_deg_per_min, py::arg("w"), "rad/s to deg/min.");

  readwrite(
      py::class_<Pose>(m, "Pose",
                       "A tool pose in the WCS: tool-tip position (mm) and tool orientation (unit "
                       "vector from the tip towards the spindle).")
          .def(py::init<>())
          .def(py::init([](const Vec3& tip, const Vec3& orientation) {
                 return Pose{tip, orientation};
               }),
               py::arg("tip"), py::arg("orientation")),
      "tip", &Pose::tip, "tool tip, WCS, mm (array of 3)", "orientation", &Pose::orientation,
      "unit tool vector, tip -> spindle, WCS")
      .def("__repr__", [](const Pose& p) {
        return "Pose(tip=[" + std::to_string(p.tip.x()) + ", " + std::to_string(p.tip.y()) + ", " +
               std::to_string(p.tip.z()) + "], orientation=[" + std::to_string(p.orientation.x()) +
               ", " + std::to_string(p.orientation.y()) + ", " + std::to_string(p.orientation.z()) +
               "])";
      });
}

}  // namespace rotsync::python
