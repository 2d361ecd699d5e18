#include "rotsync/report/analyze_parameters.hpp"

namespace rotsync::report {

nlohmann::json to_json(const AnalyzeParameters& p) {
  auto opt = [](const std::optional<double>& v) {
    return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
  };
  return {{"command", "analyze"},    {"log", p.log},
          {"preset", p.preset},      {"columns", p.columns},
          {"period", opt(p.period)}, {"t0", p.t0},
          {"lines", p.lines},        {"skip_rows", p.skip_rows},
          {"constant", p.constant},  {"t_range", p.t_range},
          {"all_rows", p.all_rows},  {"tool_length", opt(p.tool_length)},
          {"test", p.test},          {"polyline", p.polyline},
          {"feed", p.feed},          {"x0", p.x0},
          {"length", p.length},      {"peak", p.peak},
          {"axis", p.axis},          {"fir", p.fir},
          {"cycle", p.cycle},        {"simulate", p.simulate}};
}

}  // namespace rotsync::report
