// analysis/log_import.hpp and analysis/surface.hpp: logged axes (read, convert to the WCS,
// contour error) and scans of the finished surface (straightness, step).
#include <fmt/format.h>

#include "common.hpp"
#include "long_call.hpp"
#include "rotsync/analysis/log_import.hpp"
#include "rotsync/analysis/surface.hpp"
#include "rotsync/report/scan.hpp"
#include "rotsync/run/analyze.hpp"
#include "sim_series.hpp"

namespace rotsync::python {

using namespace rotsync::analysis;
using rotsync::report::parse_scan;
using rotsync::report::read_scan;
using rotsync::report::ScanData;
using rotsync::report::ScanFormat;
using rotsync::report::ScanOptions;
using rotsync::report::ScanSeparator;

namespace {

/// A log read by read_log/parse_log, kept in C++ (records convert to Python one at a time).
struct Log {
  std::vector<LogRecord> records;
};

/// A log as numpy arrays: t (N,), axes (N, 5), program_line (N,), file_line (N,).
py::dict log_arrays(const std::vector<LogRecord>& log) {
  const auto n = static_cast<py::ssize_t>(log.size());
  std::vector<double> t, axes;
  t.reserve(log.size());
  axes.reserve(5 * log.size());
  py::array_t<int> pl(n), fl(n);
  for (std::size_t i = 0; i < log.size(); ++i) {
    t.push_back(log[i].t_s);
    axes.insert(axes.end(), log[i].axes.v.begin(), log[i].axes.v.end());
    pl.mutable_at(static_cast<py::ssize_t>(i)) = log[i].program_line;
    fl.mutable_at(static_cast<py::ssize_t>(i)) = log[i].file_line;
  }
  py::dict d;
  d["t"] = to_numpy(std::move(t), {n});
  d["axes"] = to_numpy(std::move(axes), {n, 5});
  d["program_line"] = pl;
  d["file_line"] = fl;
  return d;
}

/// A numpy view of a vector owned by the Python object `owner` (kept alive by the array).
py::array_t<double> view(const py::object& owner, std::vector<double>& v) {
  return py::array_t<double>({static_cast<py::ssize_t>(v.size())},
                             {static_cast<py::ssize_t>(sizeof(double))}, v.data(), owner);
}

std::vector<double> vec1(const py::handle& obj, const char* param) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1) throw_invalid(std::string(param) + ": expected an array of shape (N,)");
  return {a.data(), a.data() + a.shape(0)};
}

std::pair<std::vector<double>, std::vector<double>> xz(const py::handle& x, const py::handle& z) {
  auto xs = vec1(x, "x");
  auto zs = vec1(z, "z");
  if (xs.size() != zs.size()) {
    throw_invalid(fmt::format("z: expected {} values (one per x), got {}", xs.size(), zs.size()));
  }
  return {std::move(xs), std::move(zs)};
}

/// `f(x, z)` of the samples x and z as arrays of the same length (xz), to bind.
template <class F>
auto on_xz(F f) {
  return [f](const py::handle& x, const py::handle& z) {
    auto [a, b] = xz(x, z);
    return f(a, b);
  };
}

}  // namespace

void init_measured(py::module_& m, py::module_& sub) {
  // analysis/log_import.hpp
  py::enum_<LogUnit>(m, "LogUnit", "Unit of a logged column.")
      .value("S", LogUnit::S)
      .value("Ms", LogUnit::Ms)
      .value("Us", LogUnit::Us)
      .value("Mm", LogUnit::Mm)
      .value("Um", LogUnit::Um)
      .value("Deg", LogUnit::Deg)
      .value("Rad", LogUnit::Rad);
  m.def("unit_factor", &unit_factor, py::arg("unit"), "Factor from the unit to s, mm or rad.");
  readwrite(
      py::class_<ColumnMap>(m, "ColumnMap",
                            "One mapped column: value = sign * scale * raw * unit + offset.")
          .def(py::init([](std::string c, LogUnit u, double sign, double scale, double offset) {
                 return ColumnMap{std::move(c), u, sign, scale, offset};
               }),
               py::arg("column"), py::arg("unit") = LogUnit::Mm, py::arg("sign") = 1.0,
               py::arg("scale") = 1.0, py::arg("offset") = 0.0),
      "column", &ColumnMap::column, "header name, or '#N' for the N-th field (1-based)", "unit",
      &ColumnMap::unit, "sign", &ColumnMap::sign, "scale", &ColumnMap::scale, "offset",
      &ColumnMap::offset, "added after scaling, internal unit (mm, rad, s)");
  readwrite(py::class_<LogMapping>(m, "LogMapping",
                                   "Which columns are time, the five axes and the program line.")
                .def(py::init<>()),
            "time", &LogMapping::time, "ColumnMap or None (then period_s)", "period_s",
            &LogMapping::period_s,
            "sampling period without a time column, s, in (0, 10] (CLI --period)", "axes",
            &LogMapping::axes, "5 ColumnMap [X Y Z R1 R2] (a copy: assign a new list)", "line",
            &LogMapping::line, "ColumnMap or None")
      .def_property(
          "constant", [](const LogMapping& mp) { return mp.constant; },
          [](LogMapping& mp, const std::array<std::optional<double>, 5>& c) {
            for (const auto& v : c) {
              if (v && !std::isfinite(*v))
                throw_invalid("constant: every value must be finite (mm, rad) or None");
            }
            mp.constant = c;
          },
          "5 values [X Y Z R1 R2] (mm, rad) or None: axes not logged, their value on every row "
          "(CLI --constant; an axis given here needs no column)")
      .def_property(
          "skip_rows", [](const LogMapping& mp) { return mp.skip_rows; },
          [](LogMapping& mp, const std::optional<int>& n) {
            if (n && (*n < 0 || *n > k_max_log_skip_rows)) {
              throw_invalid(
                  fmt::format("skip_rows must be None (detect a preamble) or in [0, {}] (got {})",
                              k_max_log_skip_rows, *n));
            }
            mp.skip_rows = n;
          },
          "lines to skip before the header or first row (CLI --skip-rows), None: a preamble is "
          "detected");
  m.def(
      "validate", [](const LogMapping& mp) { unwrap(validate(mp)); }, py::arg("mapping"),
      "Check a mapping: without a time column period_s in (0, 10] s, skip_rows in [0, 1e6]; "
      "raises rotsync.Error naming the field (its field attribute). parse_log and read_log "
      "check it too.");
  m.def(
      "apply_constant_spec",
      [](LogMapping base, const std::string& spec, const kinematics::Machine& mc) {
        return unwrap(apply_constant_spec(std::move(base), spec, mc));
      },
      py::arg("base"), py::arg("spec"), py::arg("machine"),
      "Apply a --constant spec 'KEY=VALUE,...' (axis names of the machine; mm, deg) on top of "
      "base.");
  m.def("linuxcnc_preset", &linuxcnc_preset, py::arg("machine"),
        "Mapping of LinuxCNC logs (header t,X,Y,Z,B,C,...,line; s, mm, deg).");
  m.def("csv_preset", &csv_preset, py::arg("machine"), "Mapping of rotsync's own time series CSV.");
  m.def(
      "log_preset",
      [](const std::string& n, const kinematics::Machine& mc) { return unwrap(log_preset(n, mc)); },
      py::arg("name"), py::arg("machine"), "A preset by name ('linuxcnc' or 'csv').");
  m.def(
      "apply_column_spec",
      [](LogMapping base, const std::string& spec, const kinematics::Machine& mc) {
        return unwrap(apply_column_spec(std::move(base), spec, mc));
      },
      py::arg("base"), py::arg("spec"), py::arg("machine"),
      "Apply a --columns spec 'KEY=[-]COLUMN[:UNIT][:scale=K][:offset=V],...' on top of base.");
  py::enum_<Delimiter>(m, "Delimiter", "Field separator of a log.")
      .value("Auto", Delimiter::Auto)
      .value("Comma", Delimiter::Comma)
      .value("Semicolon", Delimiter::Semicolon)
      .value("Whitespace", Delimiter::Whitespace);
  readonly(py::class_<LogRecord>(m, "LogRecord", "One row of a log, in internal units.")
               .def_readonly("t_s", &LogRecord::t_s)
               .def_property_readonly("axes", [](const LogRecord& r) { return from_axes(r.axes); }),
           "program_line", &LogRecord::program_line, "file_line", &LogRecord::file_line);
  py::class_<Log>(m, "Log",
                  "A log read by read_log/parse_log: len(), log[i] (LogRecord), "
                  "arrays() (numpy t, axes, program_line, file_line).")
      .def("__len__", [](const Log& l) { return l.records.size(); })
      .def("__getitem__",
           [](const Log& l, py::ssize_t i) {
             const auto& v = l.records;
             const auto n = static_cast<py::ssize_t>(v.size());
             if (i < 0) i += n;
             if (i < 0 || i >= n) throw py::index_error();
             return v[static_cast<std::size_t>(i)];
           })
      .def(
          "select",
          [](const Log& l,
             const py::array_t<bool, py::array::c_style | py::array::forcecast>& mask) {
            if (mask.ndim() != 1 || mask.shape(0) != static_cast<py::ssize_t>(l.records.size())) {
              throw_invalid(
                  fmt::format("mask: expected a boolean array of shape ({},) (one per record)",
                              l.records.size()));
            }
            Log out;
            for (std::size_t i = 0; i < l.records.size(); ++i) {
              if (mask.at(static_cast<py::ssize_t>(i))) out.records.push_back(l.records[i]);
            }
            return out;
          },
          py::arg("mask"),
          "the records where mask (N,) is true, e.g. log.select((a['program_line'] >= 4) & "
          "(a['program_line'] <= 5)) for the CLI's --lines 4-5")
      .def(
          "arrays", [](const Log& l) { return log_arrays(l.records); },
          "dict: t (N,) s, axes (N, 5) mm/rad, program_line (N,), file_line (N,)");
  m.def(
      "read_log",
      [](const std::string& f, const LogMapping& mp, Delimiter d) {
        return Log{unwrap(run::read_log(f, mp, d))};
      },
      py::arg("file"), py::arg("mapping"), py::arg("delimiter") = Delimiter::Auto,
      "Read a log file. Raises rotsync.Error: Parse at FILE:LINE:COLUMN (unknown column, missing "
      "or "
      "extra field, non-numeric value, time not increasing), Io if unreadable.");
  m.def(
      "parse_log",
      [](const std::string& text, const std::string& name, const LogMapping& mp, Delimiter d) {
        return Log{unwrap(parse_log(text, name, mp, d))};
      },
      py::arg("text"), py::arg("name"), py::arg("mapping"), py::arg("delimiter") = Delimiter::Auto,
      "Same as read_log, from text (name is used in error locations).");
  m.def(
      "motion_start_s", [](const Log& l, double tol) { return motion_start_s(l.records, tol); },
      py::arg("log"), py::arg("tol") = 1e-9,
      "Time of the last record before the axes start moving (the simulation's t = 0).");
  readwrite(
      py::class_<LogAnalysisConfig>(m, "LogAnalysisConfig", "Settings of analyze_log.")
          .def(py::init([](std::optional<Vec3> dir, double t0, double margin, bool feed_only) {
                 return LogAnalysisConfig{dir, t0, margin, feed_only};
               }),
               py::arg("error_dir") = py::none(), py::arg("t0_s") = 0.0,
               py::arg("search_margin_mm") = 5.0, py::arg("feed_moves_only") = false),
      "feed_moves_only", &LogAnalysisConfig::feed_moves_only,
      "keep only the rows of the nominal path's feed moves (by program line if the log "
      "has one, else from the arrival at the path's start); `rotsync analyze --program` "
      "does this unless --all-rows",
      "error_dir", &LogAnalysisConfig::error_dir, "signed error along this WCS direction, or None",
      "t0_s", &LogAnalysisConfig::t0_s, "subtracted from the log's times", "search_margin_mm",
      &LogAnalysisConfig::search_margin_mm);
  m.def(
      "analyze_log",
      [](const Log& log, const Path& nominal, const kinematics::Machine& mc,
         const LogAnalysisConfig& cfg, bool record) {
        Series s;
        const kinematics::Machine machine_copy = mc;  // copies: used without the GIL
        const LogAnalysisConfig c = cfg;
        Result<SimStats> r = run_recorded(s, record, std::nullopt, [&](const SampleSink& k) {
          return analyze_log(log.records, nominal, machine_copy, c, k);
        });
        return py::make_tuple(unwrap(std::move(r)), record ? std::move(s).to_dict() : py::dict());
      },
      py::arg("log"), py::arg("nominal"), py::arg("machine"),
      py::arg_v("cfg", LogAnalysisConfig{}, "LogAnalysisConfig()"), py::arg("record") = true,
      (std::string(
           "Convert every record to the WCS (FK) and compare with the nominal path. Returns a "
           "tuple (SimStats, series dict: ") +
       k_series_doc + "; ref = cmd = the logged axes).")
          .c_str());

  // analysis/surface.hpp
  readwrite(
      readonly(py::class_<Profile>(m, "Profile",
                                   "One scanned profile: heights z (mm) at positions x (mm).")
                   .def(py::init([](const py::handle& x, const py::handle& z, double y, int line) {
                          auto [xs, zs] = xz(x, z);
                          Profile p;
                          p.x_mm = std::move(xs);
                          p.z_mm = std::move(zs);
                          p.y_mm = y;
                          p.source_line = line;
                          return p;
                        }),
                        py::arg("x_mm"), py::arg("z_mm"), py::arg("y_mm") = 0.0,
                        py::arg("source_line") = 0),
               "invalid_points", &Profile::invalid_points,
               "points dropped by the reader: invalid marker", "blank_points",
               &Profile::blank_points, "points dropped by the reader: NaN or blank")
          .def_property_readonly(
              "x_mm", [](py::object self) { return view(self, self.cast<Profile&>().x_mm); },
              "positions, (N,) mm: a view of the profile's memory (no copy)")
          .def_property_readonly(
              "z_mm", [](py::object self) { return view(self, self.cast<Profile&>().z_mm); },
              "heights, (N,) mm: a view of the profile's memory (no copy)"),
      "y_mm", &Profile::y_mm, "source_line", &Profile::source_line);
  py::enum_<ScanFormat>(m, "ScanFormat", "Layout of a scan file.")
      .value("Points", ScanFormat::Points, "rows 'x y z' (mm); profiles are the groups of y")
      .value("Rows", ScanFormat::Rows, "one profile per line: z at x = x0 + i dx")
      .value("Xz", ScanFormat::Xz, "rows 'x z': one profile")
      .value("Column", ScanFormat::Column, "one z per row at x = x0 + i dx: one profile")
      .value("Auto", ScanFormat::Auto,
             "from the first data line: 3 fields Points, 2 Xz, 1 Column, more Rows");
  py::enum_<ScanSeparator>(m, "ScanSeparator", "Field separator of a scan file.")
      .value("Auto", ScanSeparator::Auto)
      .value("Comma", ScanSeparator::Comma)
      .value("Semicolon", ScanSeparator::Semicolon)
      .value("Tab", ScanSeparator::Tab)
      .value("Whitespace", ScanSeparator::Whitespace);
  readwrite(py::class_<ScanOptions>(m, "ScanOptions", "Reading options of a scan.")
                .def(py::init([](ScanFormat f, double zu, double dx, double x0) {
                       ScanOptions o;
                       o.format = f;
                       o.z_unit_mm = zu;
                       o.dx_mm = dx;
                       o.x0_mm = x0;
                       return o;
                     }),
                     py::arg("format") = ScanFormat::Auto, py::arg("z_unit_mm") = 1.0,
                     py::arg("dx_mm") = 1.0, py::arg("x0_mm") = 0.0),
            "format", &ScanOptions::format, "z_unit_mm", &ScanOptions::z_unit_mm,
            "factor of the z values to mm (1e-3 for um)", "dx_mm", &ScanOptions::dx_mm,
            "pitch of the Column and Rows layouts, mm", "x0_mm", &ScanOptions::x0_mm, "skip_rows",
            &ScanOptions::skip_rows, "header lines to skip; None: auto-detected", "separator",
            &ScanOptions::separator, "decimal_comma", &ScanOptions::decimal_comma,
            "None: auto (semicolon separator with commas)", "invalid", &ScanOptions::invalid,
            "raw values meaning no reading (dropped and counted)", "y_tolerance_mm",
            &ScanOptions::y_tolerance_mm, "Points: rows within this in y are one profile");
  m.def("parse_scan",
        unwrapped<const std::string&, const std::string&, const ScanOptions&>(parse_scan),
        py::arg("text"), py::arg("name") = "<string>",
        py::arg_v("opt", ScanOptions{}, "ScanOptions()"),
        "Profiles of a scan from text; rotsync.Error (Parse) at NAME:LINE:COLUMN.");
  m.def(
      "read_scan",
      [](const std::string& f, const ScanOptions& o) { return unwrap(read_scan(f, o)); },
      py::arg("file"), py::arg_v("opt", ScanOptions{}, "ScanOptions()"),
      "Profiles of a scan file.");
  readonly(py::class_<Line2>(m, "Line2", "A straight line z = slope x + intercept."), "slope",
           &Line2::slope, "intercept", &Line2::intercept)
      .def("at", &Line2::at, py::arg("x"));
  m.def("fit_line", on_xz(fit_line), py::arg("x"), py::arg("z"),
        "Least-squares line of z over x, or None (fewer than 2 distinct x).");
  m.def("straightness_least_squares", on_xz(straightness_least_squares), py::arg("x"), py::arg("z"),
        "max - min of the residuals to the least-squares line, mm.");
  readonly(py::class_<MinimumZone>(m, "MinimumZone",
                                   "Minimum-zone straightness along z and the zone's slope."),
           "width_mm", &MinimumZone::width_mm, "slope", &MinimumZone::slope);
  m.def("straightness_minimum_zone", on_xz(straightness_minimum_zone), py::arg("x"), py::arg("z"),
        "Minimum-zone straightness (exact, from the convex hull).");
  readwrite(
      py::class_<StepOptions>(
          m, "StepOptions", "Reversal position (None: middle of the x range) and transition width.")
          .def(py::init([](std::optional<double> x, double w, std::optional<double> k) {
                 return StepOptions{x, w, k};
               }),
               py::arg("reversal_x_mm") = py::none(), py::arg("transition_mm") = 10.0,
               py::arg("outlier_mad_k") = py::none()),
      "outlier_mad_k", &StepOptions::outlier_mad_k, "K of mad:K outlier rejection; None: none",
      "reversal_x_mm", &StepOptions::reversal_x_mm, "transition_mm", &StepOptions::transition_mm);
  readonly(py::class_<ProfileResult>(m, "ProfileResult", "Results for one profile."), "points",
           &ProfileResult::points, "y_mm", &ProfileResult::y_mm, "straightness_ls_mm",
           &ProfileResult::straightness_ls_mm, "straightness_mz_mm",
           &ProfileResult::straightness_mz_mm, "reversal_x_mm", &ProfileResult::reversal_x_mm,
           "step_mm", &ProfileResult::step_mm, "None if a side has fewer than 2 points", "left",
           &ProfileResult::left, "right", &ProfileResult::right, "note", &ProfileResult::note,
           "invalid_points", &ProfileResult::invalid_points, "blank_points",
           &ProfileResult::blank_points, "outlier_x_mm", &ProfileResult::outlier_x_mm,
           "x of the points rejected as outliers");
  m.def(
      "analyze_profile",
      [](const Profile& p, const StepOptions& o) { return unwrap(analyze_profile(p, o)); },
      py::arg("profile"), py::arg_v("opt", StepOptions{}, "StepOptions()"),
      "Straightness (least squares, minimum zone) and step of one profile; rotsync.Error for fewer "
      "than 3 points or a negative transition.");

  mirror(m, sub,
         {"LogUnit",
          "unit_factor",
          "ColumnMap",
          "LogMapping",
          "validate",
          "linuxcnc_preset",
          "csv_preset",
          "log_preset",
          "apply_constant_spec",
          "apply_column_spec",
          "Delimiter",
          "LogRecord",
          "Log",
          "read_log",
          "parse_log",
          "motion_start_s",
          "LogAnalysisConfig",
          "analyze_log",
          "Profile",
          "ScanFormat",
          "ScanSeparator",
          "ScanOptions",
          "parse_scan",
          "read_scan",
          "Line2",
          "fit_line",
          "straightness_least_squares",
          "MinimumZone",
          "straightness_minimum_zone",
          "StepOptions",
          "ProfileResult",
          "analyze_profile"});
}

}  // namespace rotsync::python
