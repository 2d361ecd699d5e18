#include "rotsync/servo/spec.hpp"

#include <fmt/format.h>

#include "rotsync/parse.hpp"

namespace rotsync::servo {

Result<void> parse_servo(std::string_view text, AxisServo& a) {
  constexpr const char* allowed =
      "comma-separated key=value with keys kv (1/s), ff (0..1), aff (0..1), kp (1/s), ti (s), "
      "td (s)";
  for (std::string_view kv : split(text, ',')) {
    const auto pair = split_key_value(kv, allowed);
    if (!pair) return Unexpected{pair.error()};
    const auto [key, value] = *pair;
    auto v = parse_finite(value);
    if (!v) {
      Error e = std::move(v).error();
      e.message += fmt::format(" (key '{}'); allowed: {}", quote(key), allowed);
      return Unexpected{std::move(e)};
    }
    auto loop = [&]() -> VelocityLoop& {
      if (!a.velocity_loop) a.velocity_loop = VelocityLoop{};
      return *a.velocity_loop;
    };
    double* const field = key == "kv"    ? &a.kv_per_s
                          : key == "ff"  ? &a.velocity_ff
                          : key == "aff" ? &a.accel_ff
                          : key == "kp"  ? &loop().kp_per_s
                          : key == "ti"  ? &loop().ti_s
                          : key == "td"  ? &loop().drive_s
                                         : nullptr;
    if (!field) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("unknown key '{}'; allowed: {}", quote(key), allowed));
    }
    *field = *v;
  }
  return {};
}

}  // namespace rotsync::servo
