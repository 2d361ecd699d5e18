#pragma once
/// \file named.hpp
/// Enumerations and the words users write for them (dialects, branches, formats), kept in one
/// table per enumeration: the name of a value and the value of a name are looked up in it.

#include <cstddef>
#include <optional>
#include <string_view>

namespace rotsync {

/// One row of a name table: a value and its word.
template <class E>
struct Named {
  E value;
  std::string_view name;
};

/// The word of `v` in `table`, `fallback` if the table has none. The words of the tables are
/// string literals, so `.data()` of the result is a C string.
template <class E, std::size_t N>
[[nodiscard]] constexpr std::string_view name_of(const Named<E> (&table)[N], E v,
                                                 std::string_view fallback = "?") noexcept {
  for (const Named<E>& row : table) {
    if (row.value == v) return row.name;
  }
  return fallback;
}

/// The value whose word is `text` in `table`, none if no row has it.
template <class E, std::size_t N>
[[nodiscard]] constexpr std::optional<E> parse_named(const Named<E> (&table)[N],
                                                     std::string_view text) noexcept {
  for (const Named<E>& row : table) {
    if (row.name == text) return row.value;
  }
  return std::nullopt;
}

}  // namespace rotsync
