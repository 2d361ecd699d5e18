#pragma once
/// \file scheme.hpp
/// Where the acc/dec filters act.
///
/// - `Mcs` (conventional, Fig. 8 of the paper): inverse kinematics of the reference every
///   cycle, then each machine axis filtered by the chain.
/// - `Wcs` (proposed, §4.4, Fig. 11-13): the path length S (Eq. 15) is filtered, the pose
///   (tip, orientation, programmed rotary angles) is interpolated at the filtered S*, then
///   inverse kinematics.
/// - `Planned` (docs/math/planner.md): no filters; the path is blended within tolerances and
///   the feed planned under every axis's limits (interp::Planner), the pose at the planned
///   S is commanded directly.

#include <optional>
#include <string_view>

namespace rotsync::smoothing {

enum class Scheme { Mcs, Wcs, Planned };

[[nodiscard]] constexpr std::string_view to_string(Scheme s) noexcept {
  return s == Scheme::Mcs ? "mcs" : s == Scheme::Wcs ? "wcs" : "planned";
}
[[nodiscard]] constexpr std::optional<Scheme> parse_scheme(std::string_view s) noexcept {
  if (s == "mcs") return Scheme::Mcs;
  if (s == "wcs") return Scheme::Wcs;
  if (s == "planned") return Scheme::Planned;
  return std::nullopt;
}

}  // namespace rotsync::smoothing
