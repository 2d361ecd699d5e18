#pragma once
/// \file expr.hpp
/// Internal to the NC reader (not installed): the parameters of a program and the one
/// arithmetic evaluator all dialects share. Fanuc and LinuxCNC write `#100`, `#<name>` and
/// `[ ]` brackets; Siemens `R1` and `( )`; Heidenhain `Q1`, `( )` and `DIV` (FN 4).
/// Angles of SIN, COS, TAN and results of ASIN, ACOS, ATAN are in degrees, as the controls do.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace rotsync::nc::detail {

/// The spelling of expressions of one dialect family.
enum class ExprStyle : std::uint8_t {
  Iso,         ///< Fanuc, LinuxCNC: `#n`, `#<name>`, `[ ]`, `**` (power), functions SIN[x]
  Siemens,     ///< `Rn`, `( )`, functions SIN(x)
  Heidenhain,  ///< `Qn`, `( )`, `DIV`, functions SIN(x) or SIN x (FN 5..7: SQRT 25, SIN-Q5)
};

/// A parameter: numbered (`#100`, `R1`, `Q1`) or named (LinuxCNC `#<depth>`).
struct ParamRef {
  int index = -1;    ///< the number, or -1 for a named parameter
  std::string name;  ///< lower case, for a named parameter
  [[nodiscard]] std::string spelled(ExprStyle s) const;
};

/// The values of a program's parameters (an unset parameter has none).
class Params {
 public:
  [[nodiscard]] const double* find(const ParamRef& p) const {
    if (p.index >= 0) {
      const auto it = num_.find(p.index);
      return it == num_.end() ? nullptr : &it->second;
    }
    const auto it = named_.find(p.name);
    return it == named_.end() ? nullptr : &it->second;
  }
  [[nodiscard]] std::optional<double> get(int index) const {
    const auto it = num_.find(index);
    return it == num_.end() ? std::nullopt : std::optional<double>(it->second);
  }
  void set(const ParamRef& p, double v) {
    if (p.index >= 0) {
      num_[p.index] = v;
    } else {
      named_[p.name] = v;
    }
  }
  void erase(int index) { num_.erase(index); }
  /// LinuxCNC: the named parameters local to a subroutine (those without a leading `_`).
  std::unordered_map<std::string, double> take_local_names();
  void restore_local_names(std::unordered_map<std::string, double> saved);

 private:
  std::unordered_map<int, double> num_;
  std::unordered_map<std::string, double> named_;
};

/// Where and why an expression failed; `pos` is an offset into the text.
struct ExprError {
  std::size_t pos = 0;
  std::string message;
};

/// Reads a parameter reference at `pos` (`#12`, `#<name>`, `R3`, `Q4`, per `style`); on
/// success `pos` is after it. Indices are in [0, 99999].
[[nodiscard]] std::optional<ParamRef> parse_param(std::string_view text, std::size_t& pos,
                                                  ExprStyle style, ExprError& err);

/// Evaluates the expression at `pos` in `text`: numbers, parameters, + - * / (and `**`, MOD
/// for ISO, DIV for Heidenhain), brackets, unary signs, SIN COS TAN ASIN ACOS ATAN SQRT ABS.
/// Spaces are allowed between tokens; the expression ends where no operator follows an
/// operand (or at the closing bracket of a `[ ]` group when `style` is Iso and the caller
/// gave the opening one). `pos` is then after its last token. An undefined parameter,
/// division by zero, a function outside its domain, a non-finite or malformed value fails
/// with the offset of the offending token.
[[nodiscard]] std::optional<double> eval_expr(std::string_view text, std::size_t& pos,
                                              ExprStyle style, const Params& params,
                                              ExprError& err);

/// One operand only (a number, a parameter, a bracketed group or a function of one),
/// with an optional sign: the value of an ISO word (`X#1`, `X-#2`, `X[#1+2]`).
[[nodiscard]] std::optional<double> eval_operand(std::string_view text, std::size_t& pos,
                                                 ExprStyle style, const Params& params,
                                                 ExprError& err);

}  // namespace rotsync::nc::detail
