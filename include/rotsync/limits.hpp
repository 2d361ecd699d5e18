#pragma once
/// \file limits.hpp
/// One rule for sizes: every quantity that sizes memory or work (filter taps, path points,
/// cycles, scan profiles) is computed in floating point from the inputs and compared with
/// the limit here before anything is allocated. docs/errors.md states the limits and the
/// memory they bound.

#include <string>

#include "rotsync/error.hpp"

namespace rotsync {

/// Shortest interpolation cycle, s (1 µs).
inline constexpr double k_min_cycle_s = 1e-6;
/// Taps of one filter chain, summed over its stages (an exponential stage counts its
/// truncated kernel): 1e6 taps, 40 MB for the five axes.
inline constexpr double k_max_filter_taps = 1e6;
/// Points of one path: generated tests, and NC programs after arcs and machine-axis moves
/// are linearised (about 0.3 kB each with what a simulation keeps per point: 300 MB).
inline constexpr double k_max_path_points = 1e6;
/// Cycles of one run: the hard ceiling above any `max_cycles` a user may set.
inline constexpr double k_max_cycles = 1e12;
/// Lengths of a machine description (axis centres, travels, tool length), mm: 100 m.
inline constexpr double k_max_machine_length_mm = 1e5;
/// Profiles of one surface scan.
inline constexpr double k_max_scan_profiles = 1e5;

/// Fails with InvalidArgument about `field` if `needed` (a count computed in floating point,
/// possibly inf or NaN) exceeds `limit`: "<what> needs <needed> <unit>, more than the limit
/// <limit>". \return nothing when within the limit.
[[nodiscard]] Result<void> check_size(const std::string& field, const std::string& what,
                                      double needed, double limit, const std::string& unit);

/// Fails with InvalidArgument about `field`, saying `message`, unless `v` is in [lo, hi]
/// (NaN is not): `ROTSYNC_TRY(check_range("decimals", d, 3, 9, fmt::format(...)))`.
[[nodiscard]] Result<void> check_range(const std::string& field, double v, double lo, double hi,
                                       std::string message);

}  // namespace rotsync
