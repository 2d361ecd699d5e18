#include "rotsync/error.hpp"

#include <fmt/format.h>

namespace rotsync {

std::string Error::to_string() const {
  if (where.file.empty() && where.line == 0) return "error: " + message;
  if (where.column > 0) {
    return fmt::format("{}:{}:{}: error: {}", where.file, where.line, where.column, message);
  }
  return fmt::format("{}:{}: error: {}", where.file, where.line, message);
}

int exit_status(ErrorCode code) noexcept {
  const auto c = static_cast<unsigned>(code);
  if (c >= 300 && c < 400) return 3;
  return 2;
}

}  // namespace rotsync
