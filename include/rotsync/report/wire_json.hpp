#pragma once
/// \file wire_json.hpp
/// Results as exact JSON, for sending them between processes (a sweep's or trade-off's jobs
/// on a Dask cluster, run/sweep.hpp): every field, in the internal units (mm, s, rad), each
/// number read back bit for bit (17 significant digits; NaN and ±inf as "nan", "inf",
/// "-inf"). Not a report (those are summary.json, tradeoff.json): a round trip.

#include <nlohmann/json.hpp>

#include "rotsync/analysis/axis_loads.hpp"
#include "rotsync/analysis/reversal.hpp"
#include "rotsync/analysis/tradeoff.hpp"
#include "rotsync/error.hpp"

namespace rotsync::report {

[[nodiscard]] nlohmann::json wire_json(const analysis::ReversalSummary& s);
[[nodiscard]] nlohmann::json wire_json(const analysis::AxisLoads& l);
[[nodiscard]] nlohmann::json wire_json(const analysis::TradeoffPoint& p);

/// The value `wire_json` wrote; an error naming the missing or mistyped field otherwise.
[[nodiscard]] Result<analysis::ReversalSummary> reversal_summary_from_wire(const nlohmann::json& j);
[[nodiscard]] Result<analysis::AxisLoads> axis_loads_from_wire(const nlohmann::json& j);
[[nodiscard]] Result<analysis::TradeoffPoint> tradeoff_point_from_wire(const nlohmann::json& j);

}  // namespace rotsync::report
