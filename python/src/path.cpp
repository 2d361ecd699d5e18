// path.hpp and interp/interpolator.hpp: Path, PathPoint, make_path (also from numpy arrays),
// evaluate, closest_point, Interpolator.
#include "rotsync/path.hpp"

#include "common.hpp"
#include "rotsync/interp/interpolator.hpp"

namespace rotsync::python {
namespace {

/// make_path from arrays: tips (N,3) mm, orientations (N,3) unit, rotary (N,2) rad or None,
/// feed_mm_s scalar or (N,) mm/s (entry 0 ignored).
Path make_path_arrays(const py::handle& tips, const py::handle& orientations,
                      const py::handle& rotary, const py::handle& feed_mm_s) {
  auto t = as_matrix(tips, 3, "tips");
  auto o = as_matrix(orientations, 3, "orientations");
  const py::ssize_t n = t.shape(0);
  if (o.shape(0) != n) {
    throw_invalid("orientations: expected " + std::to_string(n) + " rows (one per tip), got " +
                  std::to_string(o.shape(0)));
  }
  const bool has_rotary = !rotary.is_none();
  py::array_t<double, py::array::c_style | py::array::forcecast> r;
  if (has_rotary) {
    r = as_matrix(rotary, 2, "rotary");
    if (r.shape(0) != n) {
      throw_invalid("rotary: expected " + std::to_string(n) + " rows (one per tip), got " +
                    std::to_string(r.shape(0)));
    }
  }
  auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(feed_mm_s);
  if (!f || !(f.ndim() == 0 || (f.ndim() == 1 && f.shape(0) == n))) {
    throw_invalid("feed_mm_s: expected a number or an array of " + std::to_string(n) +
                  " feeds (mm/s, one per point; the first is ignored)");
  }
  const double* fp = f.data();
  std::vector<PathPoint> pts(static_cast<std::size_t>(n));
  auto tv = t.unchecked<2>();
  auto ov = o.unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    PathPoint& p = pts[static_cast<std::size_t>(i)];
    p.tip = Vec3(tv(i, 0), tv(i, 1), tv(i, 2));
    p.orientation = Vec3(ov(i, 0), ov(i, 1), ov(i, 2));
    if (has_rotary) p.rotary = std::array<double, 2>{r.at(i, 0), r.at(i, 1)};
    p.feed_mm_s = f.ndim() == 0 ? fp[0] : fp[i];
  }
  return unwrap(make_path(std::move(pts)));
}

py::array_t<double> rows3(const Path& p, bool tips) {
  std::vector<double> v;
  v.reserve(3 * p.size());
  for (const PathPoint& q : p.points) {
    const Vec3& x = tips ? q.tip : q.orientation;
    v.insert(v.end(), {x.x(), x.y(), x.z()});
  }
  return to_numpy(std::move(v), {static_cast<py::ssize_t>(p.size()), 3});
}

}  // namespace

void init_path(py::module_& m) {
  py::enum_<Motion>(m, "Motion", "How the segment that ends at a point is travelled.")
      .value("Feed", Motion::Feed)
      .value("Rapid", Motion::Rapid);

  readwrite(
      py::class_<PathPoint>(m, "PathPoint",
                            "One vertex of a Path. feed_mm_s, motion and source_line describe the "
                            "straight segment that arrives at this point (ignored on the first).")
          .def(py::init<>())
          .def(py::init([](const Vec3& tip, const Vec3& orientation,
                           std::optional<std::array<double, 2>> rotary, double feed_mm_s,
                           Motion motion, int source_line) {
                 PathPoint p;
                 p.tip = tip, p.orientation = orientation, p.rotary = rotary;
                 p.feed_mm_s = feed_mm_s, p.motion = motion, p.source_line = source_line;
                 return p;
               }),
               py::arg("tip"), py::arg("orientation") = Vec3(Vec3::UnitZ()),
               py::arg("rotary") = py::none(), py::arg("feed_mm_s") = 0.0,
               py::arg("motion") = Motion::Feed, py::arg("source_line") = 0),
      "tip", &PathPoint::tip, "tool tip, WCS, mm", "orientation", &PathPoint::orientation,
      "unit tool vector, tip -> spindle, WCS", "rotary", &PathPoint::rotary,
      "programmed [R1, R2], rad, or None", "feed_mm_s", &PathPoint::feed_mm_s,
      "tool-tip feed on the arriving segment, mm/s", "motion", &PathPoint::motion, "source_line",
      &PathPoint::source_line, "NC line (1-based), 0 if not from a file", "dwell_s",
      &PathPoint::dwell_s, "standstill at this point (G4), s", "exact_stop", &PathPoint::exact_stop,
      "exact stop at this point (G9, G61, rapids)");

  py::class_<Path>(m, "Path",
                   "A validated path (build it with make_path): a polyline of WCS tool-tip "
                   "positions with orientations, optional rotary angles and a feed per segment.")
      .def_readonly("points", &Path::points, "the vertices (a copy, list of PathPoint)")
      .def_property_readonly(
          "s_mm",
          [](const Path& p) {
            return to_numpy(std::vector<double>(p.s_mm), {static_cast<py::ssize_t>(p.s_mm.size())});
          },
          "cumulative tool-tip path length at each point, mm (Eq. 15)")
      .def_property_readonly(
          "tips", [](const Path& p) { return rows3(p, true); }, "tool tips, (N, 3) mm")
      .def_property_readonly(
          "orientations", [](const Path& p) { return rows3(p, false); },
          "tool orientations, (N, 3)")
      .def_property_readonly(
          "rotary",
          [](const Path& p) -> py::object {
            if (p.points.empty() || !p.points.front().rotary) return py::none();
            std::vector<double> v;
            for (const PathPoint& q : p.points) v.insert(v.end(), {(*q.rotary)[0], (*q.rotary)[1]});
            return to_numpy(std::move(v), {static_cast<py::ssize_t>(p.size()), 2});
          },
          "programmed rotary angles, (N, 2) rad, or None")
      .def_property_readonly(
          "feed_mm_s",
          [](const Path& p) {
            std::vector<double> v;
            for (const PathPoint& q : p.points) v.push_back(q.feed_mm_s);
            return to_numpy(std::move(v), {static_cast<py::ssize_t>(p.size())});
          },
          "feed of the segment arriving at each point, (N,) mm/s")
      .def("length_mm", &Path::length_mm, "total tool-tip path length, mm")
      .def("size", &Path::size, "number of points")
      .def("__len__", &Path::size);

  m.def(
      "make_path", [](std::vector<PathPoint> pts) { return unwrap(make_path(std::move(pts))); },
      py::arg("points"),
      "Validate points (finite, unit orientations within 1e-6, feed > 0 on every segment, "
      "rotary on all points or none) and compute cumulative lengths. Raises rotsync.Error "
      "naming the point index.");
  m.def("make_path", &make_path_arrays, py::arg("tips"), py::arg("orientations"),
        py::arg("rotary") = py::none(), py::arg("feed_mm_s"),
        "make_path from numpy arrays: tips (N, 3) mm, orientations (N, 3) unit vectors, "
        "rotary (N, 2) rad or None, feed_mm_s a number or (N,) mm/s (entry 0 is ignored).");

  readonly(py::class_<PathSample>(m, "PathSample", "A pose on the path at a path length."), "tip",
           &PathSample::tip, "orientation", &PathSample::orientation, "rotary", &PathSample::rotary,
           "segment", &PathSample::segment,
           "index of the arriving point of the segment holding s (>= 1)");

  m.def(
      "evaluate",
      [](const Path& p, double s, std::size_t hint) {
        require_finite(s, "s_mm");
        return evaluate(p, s, hint);
      },
      py::arg("path"), py::arg("s_mm"), py::arg("hint") = 0,
      "The pose at path length s_mm (clamped to [0, length]); linear in s within a segment, "
      "orientation interpolated component-wise and normalised.");
  m.def(
      "evaluate",
      [](const Path& p, py::array_t<double, py::array::c_style | py::array::forcecast> s) {
        if (s.ndim() != 1) throw_invalid("s_mm: expected a number or a 1-D array of path lengths");
        const auto n = s.shape(0);
        std::vector<double> tip, ori, rot, seg;
        tip.reserve(3 * static_cast<std::size_t>(n));
        ori.reserve(3 * static_cast<std::size_t>(n));
        std::size_t hint = 0;
        const bool with_rotary = !p.points.empty() && p.points.front().rotary.has_value();
        for (py::ssize_t i = 0; i < n; ++i) {
          require_finite(s.at(i), "s_mm");
          const PathSample q = evaluate(p, s.at(i), hint);
          tip.insert(tip.end(), {q.tip.x(), q.tip.y(), q.tip.z()});
          ori.insert(ori.end(), {q.orientation.x(), q.orientation.y(), q.orientation.z()});
          if (with_rotary) rot.insert(rot.end(), {(*q.rotary)[0], (*q.rotary)[1]});
          seg.push_back(static_cast<double>(q.segment));
        }
        py::dict out;
        out["tip"] = to_numpy(std::move(tip), {n, 3});
        out["orientation"] = to_numpy(std::move(ori), {n, 3});
        out["rotary"] = with_rotary ? py::object(to_numpy(std::move(rot), {n, 2})) : py::none();
        out["segment"] = to_numpy(std::move(seg), {n}).attr("astype")("int64");
        return out;
      },
      py::arg("path"), py::arg("s_mm"),
      "Vectorised evaluate: s_mm an array (N,); returns a dict with tip (N, 3), "
      "orientation (N, 3), rotary (N, 2) or None, segment (N,).");

  readonly(py::class_<ClosestPoint>(m, "ClosestPoint", "Closest point of the polyline to a point."),
           "point", &ClosestPoint::point, "s_mm", &ClosestPoint::s_mm, "distance_mm",
           &ClosestPoint::distance_mm);
  m.def(
      "closest_point",
      [](const Path& p, const Vec3& x, double lo, double hi, std::size_t hint) {
        return closest_point(p, x, lo, hi, hint);
      },
      py::arg("path"), py::arg("p"), py::arg("s_lo_mm"), py::arg("s_hi_mm"), py::arg("hint") = 0,
      "Closest point of the path to p, searched over segments overlapping [s_lo_mm, s_hi_mm].");
  m.def("max_feed_mm_s", &max_feed_mm_s, py::arg("path"),
        "Highest programmed feed of the path's feed segments (all segments if none is a feed), "
        "mm/s: the feed at which ConstAccel stages are resolved.");

  // interp/interpolator.hpp
  readwrite(py::class_<interp::InterpConfig>(m, "InterpConfig", "Interpolation settings.")
                .def(py::init([](double cycle_s, double settle_s) {
                       interp::InterpConfig c{cycle_s, settle_s};
                       unwrap(interp::validate(c));
                       return c;
                     }),
                     py::arg("cycle_s") = 0.001, py::arg("settle_s") = 0.0),
            "cycle_s", &interp::InterpConfig::cycle_s, "interpolation cycle, s", "settle_s",
            &interp::InterpConfig::settle_s, "standstill appended after the end of motion, s");
  readonly(py::class_<interp::RefSample>(m, "RefSample", "One interpolation cycle."), "index",
           &interp::RefSample::index, "t_s", &interp::RefSample::t_s, "s_mm",
           &interp::RefSample::s_mm, "reference path length");
  py::class_<interp::Interpolator>(
      m, "Interpolator",
      "Streaming interpolator: s(t) at each segment's feed, then standstill. Iterate it "
      "(or call next()) for RefSample per cycle.")
      .def(py::init([](const Path& p, const interp::InterpConfig& c) {
             return unwrap(interp::Interpolator::create(p, c));  // validated: every call ends
           }),
           py::arg("path"), py::arg("cfg"), py::keep_alive<1, 2>())
      .def("time_at", &interp::Interpolator::time_at, py::arg("s_mm"),
           "time at which the reference reaches s_mm, s")
      .def("motion_time_s", &interp::Interpolator::motion_time_s)
      .def("cycle_count", &interp::Interpolator::cycle_count)
      .def(
          "next",
          [](interp::Interpolator& it) -> py::object {
            interp::RefSample s;
            if (!it.next(s)) return py::none();
            return py::cast(s);
          },
          "the next cycle, or None when done")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", [](interp::Interpolator& it) {
        interp::RefSample s;
        if (!it.next(s)) throw py::stop_iteration();
        return s;
      });
}

}  // namespace rotsync::python
