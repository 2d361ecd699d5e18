#include "rotsync/testpiece/markers.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace rotsync::testpiece {

std::string reversal_marker(const ReversalConfig& c) {
  return fmt::format("ROTSYNC REVERSAL AXIS={} FEED={} X0={} YSTART={} LENGTH={} PEAK={} BLOCKS={}",
                     c.axis, c.feed_mm_min, c.offset_mm, c.y_start(), c.length_mm, c.peak_deg,
                     c.blocks_per_half);
}

namespace {

/// The KEY=VALUE pairs after `tag` in a comment (upper-cased), in order; std::nullopt if the
/// tag is missing or a pair is malformed.
std::optional<std::vector<std::pair<std::string, std::string>>> marker_pairs(
    std::string_view comment, std::string_view tag) {
  std::string s(comment);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  const auto p = s.find(tag);
  if (p == std::string::npos) return std::nullopt;
  std::istringstream in(s.substr(p + tag.size()));
  std::vector<std::pair<std::string, std::string>> out;
  std::string kv;
  while (in >> kv) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) return std::nullopt;
    out.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  return out;
}

std::optional<double> marker_number(const std::string& v) {
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || ptr != v.data() + v.size()) return std::nullopt;
  return x;
}

}  // namespace

std::optional<ReversalConfig> parse_reversal_marker(std::string_view comment) {
  const auto pairs = marker_pairs(comment, "ROTSYNC REVERSAL ");
  if (!pairs) return std::nullopt;
  ReversalConfig c;
  int seen = 0;
  for (const auto& [k, v] : *pairs) {
    if (k == "AXIS") {
      if (v.size() != 1) return std::nullopt;
      c.axis = v[0];
      ++seen;
      continue;
    }
    const auto n = marker_number(v);
    if (!n) return std::nullopt;
    const double x = *n;
    if (k == "FEED")
      c.feed_mm_min = x;
    else if (k == "X0")
      c.offset_mm = x;
    else if (k == "YSTART")
      c.y_start_mm = x;
    else if (k == "LENGTH")
      c.length_mm = x;
    else if (k == "PEAK")
      c.peak_deg = x;
    else if (k == "BLOCKS") {
      if (!(x >= 1.0 && x <= 1e7) || x != std::floor(x)) return std::nullopt;
      c.blocks_per_half = static_cast<int>(x);
    } else
      return std::nullopt;
    ++seen;
  }
  if (seen != 7) return std::nullopt;
  return c;
}

std::string singularity_marker(const SingularityConfig& c) {
  return fmt::format(
      "ROTSYNC SINGULARITY FEED={} TILT={} LENGTH={} Y={} RADIUS={} TRANSITION={} BLOCKS={}",
      c.feed_mm_min, c.tilt_deg, c.length_mm, c.y_mm, c.ball_radius_mm, c.transition_mm,
      c.transition_blocks);
}

std::optional<SingularityConfig> parse_singularity_marker(std::string_view comment) {
  const auto pairs = marker_pairs(comment, "ROTSYNC SINGULARITY ");
  if (!pairs || pairs->size() != 7) return std::nullopt;
  SingularityConfig c;
  static constexpr const char* k_keys[] = {"FEED",   "TILT",       "LENGTH", "Y",
                                           "RADIUS", "TRANSITION", "BLOCKS"};
  for (std::size_t i = 0; i < pairs->size(); ++i) {
    const auto& [k, v] = (*pairs)[i];
    const auto n = marker_number(v);
    if (k != k_keys[i] || !n) return std::nullopt;
    double* dst[] = {&c.feed_mm_min, &c.tilt_deg, &c.length_mm, &c.y_mm, &c.ball_radius_mm,
                     &c.transition_mm};
    if (i < 6) {
      *dst[i] = *n;
    } else {
      if (!(*n >= 1.0 && *n <= 1e6) || *n != std::floor(*n)) return std::nullopt;
      c.transition_blocks = static_cast<int>(*n);
    }
  }
  if (!validate(c)) return std::nullopt;
  return c;
}

template <class Config, class Parse>
std::optional<Config> find_marker(std::span<const std::string> comments, Parse parse) {
  for (const std::string& c : comments) {
    if (auto r = parse(c)) return r;
  }
  return std::nullopt;
}

std::optional<ReversalConfig> find_reversal_marker(std::span<const std::string> comments) {
  return find_marker<ReversalConfig>(comments, parse_reversal_marker);
}

std::optional<SingularityConfig> find_singularity_marker(std::span<const std::string> comments) {
  return find_marker<SingularityConfig>(comments, parse_singularity_marker);
}

}  // namespace rotsync::testpiece
