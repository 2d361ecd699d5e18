#include "rotsync/error.hpp"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "rotsync/limits.hpp"

namespace rotsync {

std::string Error::to_string() const {
  std::string s = line_string();
  for (const Error& e : more) {
    s += '\n';  // appended apart: GCC 12 warns falsely (-Wrestrict) on "\n" + string
    s += e.line_string();
  }
  return s;
}

std::string Error::line_string() const {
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

Result<void> check_size(const std::string& field, const std::string& what, double needed,
                        double limit, const std::string& unit) {
  if (needed <= limit) return {};
  const std::string amount =
      std::isfinite(needed) ? fmt::format("{:.3g}", needed) : "unboundedly many";
  return fail_field(
      ErrorCode::InvalidArgument, field,
      fmt::format("{} needs {} {}, more than the limit {:.3g}", what, amount, unit, limit));
}

Result<void> check_range(const std::string& field, double v, double lo, double hi,
                         std::string message) {
  if (v >= lo && v <= hi) return {};
  return fail_field(ErrorCode::InvalidArgument, field, std::move(message));
}

}  // namespace rotsync
