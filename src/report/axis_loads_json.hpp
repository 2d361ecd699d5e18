#pragma once
// Private helper of the report module: axis loads and feed limits as JSON.
#include <optional>

#include <nlohmann/json.hpp>

#include "rotsync/analysis/axis_loads.hpp"

namespace rotsync::report::detail {

/// {"X": {"peak_velocity_mm_per_s": ..., ...}, ..., "violations": [...], "any_exceeded": b}.
/// Rotary axes in deg, deg/s, ...; limits of 0 (not limited) are null.
nlohmann::json axis_loads_json(const analysis::AxisLoads& loads);

/// The feed search of the WCS scheme; `programmed_feed_mm_min` turns the scale into a feed.
nlohmann::json feed_limit_json(const analysis::FeedLimit& f, double programmed_feed_mm_min);

}  // namespace rotsync::report::detail
