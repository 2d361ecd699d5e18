#pragma once
/// \file parse.hpp
/// Numbers and lists in option texts (acc/dec and servo specs, number lists), parsed one way
/// for the CLI and Python: finite numbers only, user text quoted at bounded length.

#include <string>
#include <string_view>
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

/// `text` for a message: at most 60 characters, longer ones cut with their length stated.
[[nodiscard]] std::string quote(std::string_view text);

}  // namespace rotsync
