#include "rotsync/report/series.hpp"

#include <iterator>

#include <fmt/format.h>

namespace rotsync::report {

namespace {

void append_axis_names(std::string& h, const kinematics::Machine& m, const char* kind) {
  const auto names = m.axis_names();
  for (std::size_t i = 0; i < 5; ++i) {
    h += fmt::format(",{}_{}_{}", names[i], kind, i < 3 ? "mm" : "deg");
  }
}

void append_axes(std::back_insert_iterator<std::string> it, const Axes5& a) {
  fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9f},{:.9f}", a[0], a[1], a[2], rad_to_deg(a[3]),
                 rad_to_deg(a[4]));
}

}  // namespace

std::string series_header(const kinematics::Machine& m, bool actual) {
  std::string h = "t_s,s_ref_mm";
  append_axis_names(h, m, "ref");
  append_axis_names(h, m, "cmd");
  h += ",tip_x_mm,tip_y_mm,tip_z_mm,contour_error_mm,distance_mm";
  if (actual) {
    append_axis_names(h, m, "act");
    h += ",tip_act_x_mm,tip_act_y_mm,tip_act_z_mm,contour_error_act_mm,distance_act_mm";
  }
  return h + ",line\n";
}

void append_series_row(std::string& out, const Sample& s, bool actual) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, "{:.6f},{:.9g}", s.t_s, s.s_ref_mm);
  append_axes(it, s.ref);
  append_axes(it, s.cmd);
  fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9e},{:.9e}", s.tip.x(), s.tip.y(), s.tip.z(),
                 s.error_mm, s.distance_mm);
  if (actual) {
    append_axes(it, s.act);
    fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9e},{:.9e}", s.tip_act.x(), s.tip_act.y(),
                   s.tip_act.z(), s.error_act_mm, s.distance_act_mm);
  }
  fmt::format_to(it, ",{}\n", s.line);
}

Result<SeriesWriter> SeriesWriter::open(const std::filesystem::path& file,
                                        const kinematics::Machine& m, bool actual) {
  auto f = AtomicFile::open(file);
  if (!f) return Unexpected{f.error()};
  SeriesWriter w;
  w.file_ = std::move(*f);
  w.buf_ = series_header(m, actual);
  w.actual_ = actual;
  return w;
}

void SeriesWriter::add(const Sample& s) {
  append_series_row(buf_, s, actual_);
  if (buf_.size() > (1u << 20)) {
    file_.write(buf_);
    buf_.clear();
  }
}

Result<void> SeriesWriter::commit() {
  file_.write(buf_);
  buf_.clear();
  return file_.commit();
}

}  // namespace rotsync::report
