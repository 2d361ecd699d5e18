#pragma once
/// \file parse.hpp
/// Numbers and lists in option texts (acc/dec and servo specs, number lists), parsed one way
/// for the CLI and Python: finite numbers only, user text quoted at bounded length.

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "rotsync/error.hpp"

namespace rotsync {

/// Parse one finite number (surrounding blanks allowed, nothing else): "1e400", "nan", "inf"
/// and "" are errors quoting the text.
[[nodiscard]] Result<double> parse_finite(std::string_view text);

/// Parse a comma-separated list of finite numbers ("0.1,0.064").
[[nodiscard]] Result<std::vector<double>> parse_numbers(std::string_view text);

/// Split at every `sep` (an empty text gives one empty item).
[[nodiscard]] std::vector<std::string_view> split(std::string_view text, char sep);

/// `text` cut at its first `sep` into what stands before and after it; none without one.
[[nodiscard]] std::optional<std::pair<std::string_view, std::string_view>> split_once(
    std::string_view text, char sep);

/// `item` ("key=value") cut at its first '=', or an error "'item' is not key=value; allowed:
/// `allowed`".
[[nodiscard]] Result<std::pair<std::string_view, std::string_view>> split_key_value(
    std::string_view item, std::string_view allowed);

/// `text` for a message: at most 60 characters, longer ones cut with their length stated.
[[nodiscard]] std::string quote(std::string_view text);

}  // namespace rotsync
