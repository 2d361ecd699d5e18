#pragma once
// The axis loads of a summary (its "axis_loads" object) against their limits, read from the
// JSON alone: every limited velocity, acceleration and jerk peak within its limit.
#include <string>

#include <nlohmann/json.hpp>

namespace rotsync::test {

/// True if every "peak_*" with a non-null "limit_*" of every axis is at most limit·(1 + rel).
inline bool within_limits(const nlohmann::json& loads, double rel) {
  for (const auto& [axis, a] : loads.items()) {
    if (!a.is_object()) continue;
    for (const auto& [key, v] : a.items()) {
      if (key.rfind("limit_", 0) != 0 || v.is_null()) continue;
      if (a.at("peak_" + key.substr(6)).get<double>() > v.get<double>() * (1.0 + rel)) return false;
    }
  }
  return true;
}

}  // namespace rotsync::test
