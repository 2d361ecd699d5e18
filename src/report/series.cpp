#include "rotsync/report/series.hpp"

#include <iterator>

#include <fmt/format.h>

namespace rotsync::report {

std::string series_header(const kinematics::Machine& m) {
  const auto names = m.axis_names();
  std::string h = "t_s,s_ref_mm";
  for (const char* kind : {"ref", "cmd"}) {
    for (std::size_t i = 0; i < 5; ++i) {
      h += fmt::format(",{}_{}_{}", names[i], kind, i < 3 ? "mm" : "deg");
    }
  }
  h += ",tip_x_mm,tip_y_mm,tip_z_mm,contour_error_mm,distance_mm\n";
  return h;
}

void append_series_row(std::string& out, const Sample& s) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, "{:.6f},{:.9g}", s.t_s, s.s_ref_mm);
  for (const Axes5* a : {&s.ref, &s.cmd}) {
    fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9f},{:.9f}", (*a)[0], (*a)[1], (*a)[2],
                   rad_to_deg((*a)[3]), rad_to_deg((*a)[4]));
  }
  fmt::format_to(it, ",{:.9f},{:.9f},{:.9f},{:.9e},{:.9e}\n", s.tip.x(), s.tip.y(), s.tip.z(),
                 s.error_mm, s.distance_mm);
}

Result<SeriesWriter> SeriesWriter::open(const std::filesystem::path& file,
                                        const kinematics::Machine& m) {
  auto f = AtomicFile::open(file);
  if (!f) return Unexpected{f.error()};
  SeriesWriter w;
  w.file_ = std::move(*f);
  w.buf_ = series_header(m);
  return w;
}

void SeriesWriter::add(const Sample& s) {
  append_series_row(buf_, s);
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
