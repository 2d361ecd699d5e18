#include "rotsync/report/linuxcnc_log.hpp"

#include <fmt/format.h>

#include <iterator>

namespace rotsync::report {

std::string linuxcnc_log_header() {
  return "t,X,Y,Z,B,C,Xc,Yc,Zc,Bc,Cc,wx,wy,wz,wb,wc,vel,line\n";
}

void append_linuxcnc_log_row(std::string& out, const sim::LinuxcncSample& s) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, "{:.6f}", s.t_s);
  for (double v : s.joint) fmt::format_to(it, ",{:.9f}", v);
  for (double v : s.coarse) fmt::format_to(it, ",{:.9f}", v);
  for (std::size_t i : {0, 1, 2, 4, 5}) fmt::format_to(it, ",{:.9f}", s.world[i]);
  fmt::format_to(it, ",{:.9f},{}\n", s.vel, s.line);
}

}  // namespace rotsync::report
