#include "rotsync/parse.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace rotsync {

std::string quote(std::string_view s) {
  constexpr std::size_t k_max = 60;
  if (s.size() <= k_max) return std::string(s);
  return fmt::format("{}... ({} characters)", s.substr(0, k_max), s.size());
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t p = s.find(sep, start);
    out.push_back(p == std::string_view::npos ? s.substr(start) : s.substr(start, p - start));
    if (p == std::string_view::npos) break;
    start = p + 1;
  }
  return out;
}

std::optional<std::pair<std::string_view, std::string_view>> split_once(std::string_view text,
                                                                        char sep) {
  const std::size_t p = text.find(sep);
  if (p == std::string_view::npos) return std::nullopt;
  return std::pair{text.substr(0, p), text.substr(p + 1)};
}

Result<std::pair<std::string_view, std::string_view>> split_key_value(std::string_view item,
                                                                      std::string_view allowed) {
  if (auto pair = split_once(item, '=')) return *pair;
  return fail(ErrorCode::InvalidArgument,
              fmt::format("'{}' is not key=value; allowed: {}", quote(item), allowed));
}

Result<double> parse_finite(std::string_view text) {
  const std::size_t b = text.find_first_not_of(" \t");
  const std::size_t e = text.find_last_not_of(" \t");
  const std::string_view t =
      b == std::string_view::npos ? std::string_view() : text.substr(b, e - b + 1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(v)) {
    return fail(ErrorCode::InvalidArgument, fmt::format("'{}' is not a number", quote(t)));
  }
  return v;
}

Result<std::vector<double>> parse_numbers(std::string_view text) {
  std::vector<double> out;
  for (std::string_view item : split(text, ',')) {
    auto v = parse_finite(item);
    if (!v) return Unexpected{v.error()};
    out.push_back(*v);
  }
  return out;
}

}  // namespace rotsync
