#include "rotsync/servo/spec.hpp"

#include <fmt/format.h>

#include "rotsync/parse.hpp"

namespace rotsync::servo {

Result<void> parse_servo(std::string_view text, AxisServo& a) {
  constexpr const char* allowed =
      "comma-separated key=value with keys kv (1/s), ff (0..1), aff (0..1), kp (1/s), ti (s), "
      "td (s)";
  for (std::string_view kv : split(text, ',')) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string_view::npos) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("'{}' is not key=value; allowed: {}", quote(kv), allowed));
    }
    const std::string_view key = kv.substr(0, eq);
    auto v = parse_finite(kv.substr(eq + 1));
    if (!v) {
      Error e = std::move(v).error();
      e.message += fmt::format(" (key '{}'); allowed: {}", quote(key), allowed);
      return Unexpected{std::move(e)};
    }
    auto loop = [&]() -> VelocityLoop& {
      if (!a.velocity_loop) a.velocity_loop = VelocityLoop{};
      return *a.velocity_loop;
    };
    if (key == "kv") a.kv_per_s = *v;
    else if (key == "ff") a.velocity_ff = *v;
    else if (key == "aff") a.accel_ff = *v;
    else if (key == "kp") loop().kp_per_s = *v;
    else if (key == "ti") loop().ti_s = *v;
    else if (key == "td") loop().drive_s = *v;
    else {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("unknown key '{}'; allowed: {}", quote(key), allowed));
    }
  }
  return {};
}

}  // namespace rotsync::servo
