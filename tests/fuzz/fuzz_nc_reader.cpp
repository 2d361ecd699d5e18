// Fuzzer for the NC reader: any bytes, in any dialect, lenient or not, either fail with a
// located error or give a valid path (finite, at least two points) — never crash or hang.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "rotsync/nc/reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rotsync;
  if (size < 1 || size > 4096) return 0;
  nc::ReadOptions o;
  static constexpr nc::Dialect k_dialects[] = {nc::Dialect::Auto, nc::Dialect::Fanuc,
                                               nc::Dialect::Siemens, nc::Dialect::Heidenhain,
                                               nc::Dialect::Linuxcnc};
  o.dialect = k_dialects[data[0] % 5];
  o.lenient = (data[0] / 5) % 2 == 1;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  auto r = nc::read_program(text, "fuzz.nc", o);
  if (!r) {
    if (r.error().message.empty()) std::abort();
    return 0;
  }
  if (r->path.size() < 2) std::abort();
  for (const PathPoint& p : r->path.points) {
    if (!p.tip.allFinite() || !(p.feed_mm_s >= 0.0) || !p.rotary) std::abort();
  }
  return 0;
}
