#pragma once
/// \file error.hpp
/// Error codes, located errors and the Result<T> type every fallible function returns.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace rotsync {

/// Error codes grouped by range: 1xx bad input, 2xx parse, 3xx numerical, 4xx I/O.
enum class ErrorCode : std::uint16_t {
  InvalidArgument = 100,  ///< a parameter outside its allowed range
  Unsupported = 101,      ///< a valid request this machine or build cannot do
  Parse = 200,            ///< malformed text input (NC program, CSV, TOML)
  Singular = 300,         ///< a kinematic singularity without a defined solution
  NoSolution = 301,       ///< a pose the machine cannot reach
  LimitExceeded = 302,    ///< an axis beyond its travel or dynamic limit
  NotFinite = 303,        ///< a computation produced NaN or infinity
  Io = 400,               ///< a file that cannot be read or written
};

/// A position in a text source: file name, 1-based line and column (0 = unknown).
struct SourcePos {
  std::string file;
  int line = 0;
  int column = 0;
};

/// An error: code, message naming the offending parameter/value/limit, optional location.
struct Error {
  ErrorCode code = ErrorCode::InvalidArgument;
  std::string message;
  SourcePos where{};
  /// The configuration field the error is about, in the library's terms (e.g. "feed_mm_min",
  /// "cycle_s", "max_cycles"); empty if none. A front end that took the value under another
  /// name (a CLI flag) maps it and rewrites the message in its own terms.
  std::string field{};
  /// Further errors of the same input, in order (the NC reader reports every located error
  /// of a program, up to `ReadOptions::max_errors`); empty for a single error.
  std::vector<Error> more{};

  /// "file:line:col: error: message" when located, else "error: message"; one such line per
  /// error when there are `more`.
  [[nodiscard]] std::string to_string() const;
  /// The line of this error alone (without `more`).
  [[nodiscard]] std::string line_string() const;
};

/// Process exit status for an error code: 2 for input/parse/I-O, 3 for numerical failures.
[[nodiscard]] int exit_status(ErrorCode code) noexcept;

/// The one exception type; thrown only by `..._or_throw` helpers and bindings.
class Exception : public std::runtime_error {
 public:
  explicit Exception(Error e) : std::runtime_error(e.to_string()), error_(std::move(e)) {}
  [[nodiscard]] const Error& error() const noexcept { return error_; }

 private:
  Error error_;
};

/// Tag to construct a failed Result.
struct Unexpected {
  Error error;
};

/// Build a failed result: `return fail(ErrorCode::InvalidArgument, "the path has no points");`
[[nodiscard]] inline Unexpected fail(ErrorCode code, std::string message, SourcePos where = {}) {
  return Unexpected{Error{code, std::move(message), std::move(where)}};
}

/// Build a failed result about one configuration field: `message` names the field in the
/// library's terms, e.g. `fail_field(ErrorCode::InvalidArgument, "feed_mm_min",
/// "feed_mm_min must be in [0.001, 1e6] mm/min (got 0)")`.
[[nodiscard]] inline Unexpected fail_field(ErrorCode code, std::string field, std::string message) {
  return Unexpected{Error{code, std::move(message), {}, std::move(field)}};
}

namespace detail {

/// An Error held behind a pointer: empty (nothing allocated, nothing to destroy) on success,
/// so that a successful Result builds no Error. Copies copy the Error; a moved-from box is
/// empty.
class ErrorBox {
 public:
  ErrorBox() noexcept = default;
  explicit ErrorBox(Error e) : p_(std::make_unique<Error>(std::move(e))) {}
  ErrorBox(const ErrorBox& o) : p_(o.p_ ? std::make_unique<Error>(*o.p_) : nullptr) {}
  ErrorBox(ErrorBox&&) noexcept = default;
  ErrorBox& operator=(const ErrorBox& o) {
    if (this != &o) p_ = o.p_ ? std::make_unique<Error>(*o.p_) : nullptr;
    return *this;
  }
  ErrorBox& operator=(ErrorBox&&) noexcept = default;
  ~ErrorBox() = default;

  [[nodiscard]] bool empty() const noexcept { return p_ == nullptr; }
  [[nodiscard]] Error& get() const noexcept { return *p_; }

 private:
  std::unique_ptr<Error> p_;
};

}  // namespace detail

/// A value or an Error (a small stand-in for std::expected, which needs C++23). The Error
/// is held behind a pointer: a successful Result neither builds nor destroys one.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value)
      : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Unexpected u)
      : v_(std::in_place_index<1>, std::move(u.error)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool has_value() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return has_value(); }
  [[nodiscard]] T& value() & { return std::get<0>(v_); }
  [[nodiscard]] const T& value() const& { return std::get<0>(v_); }
  [[nodiscard]] T&& value() && { return std::get<0>(std::move(v_)); }
  [[nodiscard]] const Error& error() const& { return std::get<1>(v_).get(); }
  [[nodiscard]] Error&& error() && { return std::move(std::get<1>(v_).get()); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  /// The value, or throws rotsync::Exception.
  T value_or_throw() && {
    if (!has_value()) throw Exception(std::move(std::get<1>(v_).get()));
    return std::get<0>(std::move(v_));
  }

 private:
  std::variant<T, detail::ErrorBox> v_;
};

/// Result without a value: on success only an empty pointer.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() noexcept = default;
  Result(Unexpected u) : err_(std::move(u.error)) {}  // NOLINT
  [[nodiscard]] bool has_value() const noexcept { return err_.empty(); }
  explicit operator bool() const noexcept { return has_value(); }
  /// The error; an empty Error for a successful result.
  [[nodiscard]] const Error& error() const& { return err_.empty() ? no_error() : err_.get(); }
  void value_or_throw() const {
    if (!err_.empty()) throw Exception(err_.get());
  }

 private:
  static const Error& no_error() {
    static const Error k_none{};
    return k_none;
  }
  detail::ErrorBox err_;
};

}  // namespace rotsync

/// Propagate a failed Result<U> from the enclosing function returning Result<T>.
#define ROTSYNC_TRY(expr)                                                      \
  do {                                                                         \
    auto&& rotsync_try_r_ = (expr);                                            \
    if (!rotsync_try_r_) return ::rotsync::Unexpected{rotsync_try_r_.error()}; \
  } while (false)

/// Programmer-error check; on in Debug builds and tests, never triggered by user input.
#ifndef NDEBUG
#include <cstdio>
#include <cstdlib>
#define ROTSYNC_ASSERT(cond)                                                            \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (false)
#else
#define ROTSYNC_ASSERT(cond) ((void)0)
#endif
