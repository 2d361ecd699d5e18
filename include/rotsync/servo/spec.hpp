#pragma once
/// \file spec.hpp
/// The servo spec language, one text for the CLI (`--servo`, `--axis-servo`) and Python:
/// comma-separated key=value with keys kv (1/s), ff (0..1), aff (0..1, needs kp), and the
/// PI velocity loop kp (1/s), ti (s), td (s), e.g. "kv=30,ff=0.9". Ranges are those of
/// `validate(ServoConfig)`; errors use the spec's own words (a front end prefixes its own).

#include <string_view>

#include "rotsync/error.hpp"
#include "rotsync/servo/servo.hpp"

namespace rotsync::servo {

/// Apply a spec onto `axis` (keys not given keep their values; kp/ti/td add a velocity loop).
/// Checks syntax and finiteness; `validate` checks the ranges.
[[nodiscard]] Result<void> parse_servo(std::string_view text, AxisServo& axis);

}  // namespace rotsync::servo
