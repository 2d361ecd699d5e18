// The arithmetic of NC programs (parameters, operators, brackets, functions), one
// recursive-descent evaluator for the four dialects. See expr.hpp.

#include "expr.hpp"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <iterator>
#include <numbers>

#include "reader_impl.hpp"
#include "rotsync/named.hpp"

namespace rotsync::nc::detail {

std::string ParamRef::spelled(ExprStyle s) const {
  if (index < 0) return fmt::format("#<{}>", name);
  switch (s) {
    case ExprStyle::Iso:
      return fmt::format("#{}", index);
    case ExprStyle::Siemens:
      return fmt::format("R{}", index);
    case ExprStyle::Heidenhain:
      return fmt::format("Q{}", index);
  }
  return {};
}

std::unordered_map<std::string, double> Params::take_local_names() {
  std::unordered_map<std::string, double> out;
  for (auto it = named_.begin(); it != named_.end();) {
    if (!it->first.empty() && it->first[0] != '_') {
      out.emplace(it->first, it->second);
      it = named_.erase(it);
    } else {
      ++it;
    }
  }
  return out;
}

void Params::restore_local_names(std::unordered_map<std::string, double> saved) {
  for (auto it = named_.begin(); it != named_.end();) {
    it = !it->first.empty() && it->first[0] != '_' ? named_.erase(it) : std::next(it);
  }
  named_.merge(saved);
}

namespace {

constexpr int k_max_index = 99999;
constexpr int k_max_nesting = 64;
constexpr double k_rad_per_deg = std::numbers::pi / 180.0;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

class Evaluator {
 public:
  Evaluator(std::string_view t, std::size_t pos, ExprStyle s, const Params& p, ExprError& e)
      : t_(t), pos_(pos), s_(s), params_(p), err_(e) {}

  std::optional<double> expr() {
    auto v = term();
    while (v) {
      const std::size_t save = pos_;
      skip();
      const char c = peek();
      if (c != '+' && c != '-') {
        pos_ = save;
        break;
      }
      const std::size_t at = pos_++;
      auto r = term();
      if (!r) return std::nullopt;
      v = check(c == '+' ? *v + *r : *v - *r, at);
    }
    return v;
  }

  std::optional<double> operand() {
    skip();
    return unary();
  }

  std::size_t pos() const { return pos_; }

 private:
  std::optional<double> term() {
    auto v = power();
    while (v) {
      const std::size_t save = pos_;
      skip();
      const std::size_t at = pos_;
      char op = 0;
      if (peek() == '*' && !(s_ == ExprStyle::Iso && peek(1) == '*')) {
        op = '*';
        ++pos_;
      } else if (peek() == '/') {
        op = '/';
        ++pos_;
      } else if (s_ == ExprStyle::Iso && keyword_at("MOD")) {
        op = '%';
        pos_ += 3;
      } else if (s_ == ExprStyle::Heidenhain && keyword_at("DIV")) {
        op = '/';
        pos_ += 3;
      } else {
        pos_ = save;
        break;
      }
      auto r = power();
      if (!r) return std::nullopt;
      if ((op == '/' || op == '%') && *r == 0.0) return fail(at, "division by zero");
      v = check(op == '*' ? *v * *r : op == '/' ? *v / *r : std::fmod(*v, *r), at);
    }
    return v;
  }

  std::optional<double> power() {
    auto v = unary();
    while (v && s_ == ExprStyle::Iso) {
      const std::size_t save = pos_;
      skip();
      if (!(peek() == '*' && peek(1) == '*')) {
        pos_ = save;
        break;
      }
      const std::size_t at = pos_;
      pos_ += 2;
      auto r = unary();
      if (!r) return std::nullopt;
      v = check(std::pow(*v, *r), at);
    }
    return v;
  }

  std::optional<double> unary() {
    skip();
    if (peek() == '+' || peek() == '-') {
      const bool neg = t_[pos_++] == '-';
      if (++depth_ > k_max_nesting) return fail(pos_, "expression nested too deeply");
      auto v = unary();
      --depth_;
      if (!v) return std::nullopt;
      return neg ? -*v : *v;
    }
    return primary();
  }

  std::optional<double> group() {
    const char close = s_ == ExprStyle::Iso ? ']' : ')';
    const std::size_t open_at = pos_++;
    if (++depth_ > k_max_nesting) return fail(open_at, "expression nested too deeply");
    auto v = expr();
    --depth_;
    if (!v) return std::nullopt;
    skip();
    if (peek() != close) {
      return fail(pos_, at_end() ? fmt::format("'{}' is not closed by '{}'", t_[open_at], close)
                                 : fmt::format("expected '{}' or an operator, got '{}'", close,
                                               printable(t_[pos_])));
    }
    ++pos_;
    return v;
  }

  std::optional<double> primary() {
    skip();
    const std::size_t at = pos_;
    if (at_end()) return fail(at, "expected a value at the end of the expression");
    const char c = t_[pos_];
    const char open = s_ == ExprStyle::Iso ? '[' : '(';
    if (c == open) return group();
    if (is_digit(c) || c == '.') {
      double v = 0.0;
      const char* b = t_.data() + pos_;
      const char* q = parse_num(b, t_.data() + t_.size(), v);
      if (!q) return fail(at, "expected a number");
      pos_ += static_cast<std::size_t>(q - b);
      if ((peek() == 'e' || peek() == 'E') &&
          (is_digit(peek(1)) || peek(1) == '+' || peek(1) == '-')) {
        return fail(at,
                    "exponent notation is not allowed in NC programs; write the number in full");
      }
      return v;
    }
    const bool param_start = (s_ == ExprStyle::Iso && c == '#') ||
                             (s_ == ExprStyle::Siemens && up(c) == 'R' && is_digit(peek(1))) ||
                             (s_ == ExprStyle::Heidenhain && up(c) == 'Q');
    if (param_start) {
      auto ref = parse_param(t_, pos_, s_, err_);
      if (!ref) return std::nullopt;
      const double* v = params_.find(*ref);
      if (!v) return fail(at, fmt::format("parameter {} is not defined", ref->spelled(s_)));
      return *v;
    }
    if (is_letter(c)) return function(at);
    return fail(at, fmt::format("expected a value, got '{}'", printable(c)));
  }

  std::optional<double> function(std::size_t at) {
    std::size_t e = pos_;
    std::string name;
    while (e < t_.size() && is_letter(t_[e])) name += up(t_[e++]);
    enum class F { Sin, Cos, Tan, Asin, Acos, Atan, Sqrt, Abs };
    constexpr Named<F> k_functions[] = {{F::Sin, "SIN"},   {F::Cos, "COS"},   {F::Tan, "TAN"},
                                        {F::Asin, "ASIN"}, {F::Acos, "ACOS"}, {F::Atan, "ATAN"},
                                        {F::Sqrt, "SQRT"}, {F::Abs, "ABS"}};
    const std::optional<F> named = parse_named(k_functions, name);
    if (!named) {
      return fail(at, fmt::format("unknown function or operand '{}' (read: SIN COS TAN ASIN ACOS "
                                  "ATAN SQRT ABS)",
                                  name.substr(0, 40)));
    }
    const F f = *named;
    pos_ = e;
    skip();
    const char open = s_ == ExprStyle::Iso ? '[' : '(';
    if (peek() != open && s_ != ExprStyle::Heidenhain) {
      return fail(pos_, fmt::format("{} needs its argument in '{}'", name, open));
    }
    if (++depth_ > k_max_nesting) return fail(at, "expression nested too deeply");
    auto x = peek() == open ? group() : unary();  // Heidenhain FN 5..7: SQRT 25, SIN-Q5
    --depth_;
    if (!x) return std::nullopt;
    switch (f) {
      case F::Sin:
        return check(std::sin(*x * k_rad_per_deg), at);
      case F::Cos:
        return check(std::cos(*x * k_rad_per_deg), at);
      case F::Tan:
        return check(std::tan(*x * k_rad_per_deg), at);
      case F::Asin:
      case F::Acos:
        if (!(*x >= -1.0 && *x <= 1.0)) {
          return fail(at, fmt::format("{} of {:g}: the argument must be in [-1, 1]", name, *x));
        }
        return (f == F::Asin ? std::asin(*x) : std::acos(*x)) / k_rad_per_deg;
      case F::Atan: {
        // ISO's two-argument form ATAN[y]/[x] (the angle of the point x, y).
        const std::size_t save = pos_;
        skip();
        if (s_ == ExprStyle::Iso && peek() == '/') {
          ++pos_;
          skip();
          if (peek() == '[') {
            auto xx = group();
            if (!xx) return std::nullopt;
            return std::atan2(*x, *xx) / k_rad_per_deg;
          }
        }
        pos_ = save;
        return std::atan(*x) / k_rad_per_deg;
      }
      case F::Sqrt:
        if (!(*x >= 0.0)) return fail(at, fmt::format("SQRT of {:g}, a negative number", *x));
        return std::sqrt(*x);
      case F::Abs:
        return std::abs(*x);
    }
    return std::nullopt;
  }

  std::optional<double> check(double v, std::size_t at) {
    if (!std::isfinite(v)) return fail(at, "the result is not a finite number (overflow)");
    return v;
  }
  std::optional<double> fail(std::size_t at, std::string msg) {
    err_.pos = at;
    err_.message = std::move(msg);
    return std::nullopt;
  }
  bool keyword_at(std::string_view kw) const {
    if (pos_ + kw.size() > t_.size()) return false;
    for (std::size_t i = 0; i < kw.size(); ++i) {
      if (up(t_[pos_ + i]) != kw[i]) return false;
    }
    return pos_ + kw.size() == t_.size() || !is_letter(t_[pos_ + kw.size()]);
  }
  void skip() {
    while (pos_ < t_.size() && is_space(t_[pos_])) ++pos_;
  }
  bool at_end() const { return pos_ >= t_.size(); }
  char peek(std::size_t k = 0) const { return pos_ + k < t_.size() ? t_[pos_ + k] : '\0'; }

  std::string_view t_;
  std::size_t pos_;
  ExprStyle s_;
  const Params& params_;
  ExprError& err_;
  int depth_ = 0;
};

}  // namespace

std::optional<ParamRef> parse_param(std::string_view t, std::size_t& pos, ExprStyle style,
                                    ExprError& err) {
  const std::size_t at = pos;
  ParamRef ref;
  std::size_t p = pos + 1;  // after '#', 'R' or 'Q'
  if (style == ExprStyle::Iso) {
    while (p < t.size() && is_space(t[p])) ++p;
    if (p < t.size() && t[p] == '<') {
      const std::size_t close = t.find('>', p);
      if (close == std::string_view::npos) {
        err = {p, "named parameter '#<' is not closed by '>'"};
        return std::nullopt;
      }
      for (std::size_t i = p + 1; i < close; ++i) {
        if (!is_space(t[i]))
          ref.name += static_cast<char>(std::tolower(static_cast<unsigned char>(t[i])));
      }
      if (ref.name.empty()) {
        err = {p, "named parameter '#<>' has no name"};
        return std::nullopt;
      }
      pos = close + 1;
      return ref;
    }
    if (p < t.size() && t[p] == '[') {
      err = {at, "indirect parameters '#[...]' are not read"};
      return std::nullopt;
    }
  } else if (style == ExprStyle::Heidenhain && p < t.size() && is_letter(t[p])) {
    err = {at, fmt::format("'Q{}' parameters are not read (only Q numbers)", up(t[p]))};
    return std::nullopt;
  }
  long n = 0;
  const std::size_t d0 = p;
  while (p < t.size() && is_digit(t[p])) {
    if (n <= k_max_index) n = n * 10 + (t[p] - '0');
    ++p;
  }
  if (p == d0) {
    err = {at, fmt::format("'{}' needs a parameter number", printable(t[at]))};
    return std::nullopt;
  }
  if (n > k_max_index) {
    err = {at, fmt::format("parameter number out of range (at most {})", k_max_index)};
    return std::nullopt;
  }
  ref.index = static_cast<int>(n);
  pos = p;
  return ref;
}

namespace {

/// An expression (or, with `operand_only`, one operand) at `pos`; `pos` past it if read.
std::optional<double> evaluate(std::string_view text, std::size_t& pos, ExprStyle style,
                               const Params& params, ExprError& err, bool operand_only) {
  Evaluator ev(text, pos, style, params, err);
  auto v = operand_only ? ev.operand() : ev.expr();
  if (v) pos = ev.pos();
  return v;
}

}  // namespace

std::optional<double> eval_expr(std::string_view text, std::size_t& pos, ExprStyle style,
                                const Params& params, ExprError& err) {
  return evaluate(text, pos, style, params, err, false);
}

std::optional<double> eval_operand(std::string_view text, std::size_t& pos, ExprStyle style,
                                   const Params& params, ExprError& err) {
  return evaluate(text, pos, style, params, err, true);
}

}  // namespace rotsync::nc::detail
