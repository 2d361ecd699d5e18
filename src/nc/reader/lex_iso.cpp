// The ISO word lexer of the NC reader (Fanuc, Siemens, LinuxCNC): a line into a Block of
// words, Siemens keywords resolved into flags. See reader_impl.hpp for the reader's parts.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "reader_impl.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::nc::detail {

Result<void> Reader::add_vector_word(Block& b, int component, double v, int col,
                                     const std::string& name) {
  if (!std::isfinite(v) || std::abs(v) > k_max_word_value) {
    return error(
        b.line, col,
        fmt::format("word '{}': number out of range (|value| <= {:g})", name, k_max_word_value));
  }
  if (b.vec_mask & (1u << component)) {
    return error(b.line, col, fmt::format("word '{}' appears twice in the block", name));
  }
  if (!b.vec_mask) b.vec_col = col;
  b.vec_mask |= 1u << component;
  b.vec[static_cast<std::size_t>(component)] = v;
  return {};
}

Result<void> Reader::add_word(Block& b, char letter, double v, int col, bool incremental) {
  const int k = letter - 'A';
  if (k < 0 || k >= 26)
    return error(b.line, col, fmt::format("unexpected character '{}'", printable(letter)));
  if (!std::isfinite(v) || std::abs(v) > k_max_word_value) {
    return error(
        b.line, col,
        fmt::format("word '{}': number out of range (|value| <= {:g})", letter, k_max_word_value));
  }
  if (letter == 'G' || letter == 'M') {
    if (v > 9999.9) {
      return error(b.line, col,
                   fmt::format("word '{}{}' is not a valid {} code", letter, v, letter));
    }
    const double c10 = v * 10.0;
    const double r = std::round(c10);
    if (!(v >= 0.0 && v < 100000.0) || std::abs(c10 - r) > 1e-6) {
      return error(b.line, col,
                   fmt::format("word '{}{}' is not a valid {} code", letter, v, letter));
    }
    if (letter == 'G') {
      if (b.ng == static_cast<int>(b.g.size()))
        return error(b.line, col, "too many G codes in one block");
      b.g[static_cast<std::size_t>(b.ng++)] = {static_cast<int>(r), col};
    } else {
      if (b.nm == static_cast<int>(b.m.size()))
        return error(b.line, col, "too many M codes in one block");
      b.m[static_cast<std::size_t>(b.nm++)] = {static_cast<int>(r), col};
    }
    return {};
  }
  if (b.mask & (1u << k)) {
    return error(b.line, col,
                 fmt::format("word '{}' appears twice in the block (first at column {})", letter,
                             b.col[static_cast<std::size_t>(k)]));
  }
  b.mask |= 1u << k;
  if (incremental) b.incr |= 1u << k;
  b.val[static_cast<std::size_t>(k)] = v;
  b.col[static_cast<std::size_t>(k)] = col;
  return {};
}

namespace {

constexpr std::uint32_t letter_bits(std::string_view letters) {
  std::uint32_t m = 0;
  for (char c : letters) m |= 1u << (c - 'A');
  return m;
}

/// The classes of a character the word loop asks about (one table load instead of a chain
/// of comparisons per character).
enum : std::uint8_t {
  k_blank = 1,      ///< ' ', '\t', '\r'
  k_letter = 2,     ///< A-Z, a-z
  k_num_start = 4,  ///< a digit, '+', '-', '.'
  k_num_more = 8,   ///< what may continue a number beyond parse_num's: '=', 'e', 'E'
};

constexpr std::array<std::uint8_t, 256> k_char_class = [] {
  std::array<std::uint8_t, 256> t{};
  const auto at = [&](char c) -> std::uint8_t& { return t[static_cast<unsigned char>(c)]; };
  at(' ') = at('\t') = at('\r') = k_blank;
  for (char c = 'A'; c <= 'Z'; ++c) at(c) |= k_letter, at(static_cast<char>(c + 32)) |= k_letter;
  for (char c = '0'; c <= '9'; ++c) at(c) |= k_num_start;
  at('+') |= k_num_start, at('-') |= k_num_start, at('.') |= k_num_start;
  at('=') |= k_num_more, at('e') |= k_num_more, at('E') |= k_num_more;
  return t;
}();

inline std::uint8_t char_class(char c) { return k_char_class[static_cast<unsigned char>(c)]; }

}  // namespace

inline bool Reader::plain_word(Block& b, char L, double v, int col, WordKind& kind) {
  // The letters of words with a value (word_value's, but G and M: codes), the N word.
  constexpr std::uint32_t k_plain = letter_bits("XYZABCIJKFSTHDPRQL");
  const std::uint32_t bit = 1u << (L - 'A');
  if (L == 'N') {
    if (!(v >= 0.0 && v <= k_max_block_number)) return false;  // word_value's error
    b.n_number = static_cast<int>(v);
    kind = WordKind::Number;  // block number
    return true;
  }
  // Out of range, twice in the block: word_value's errors.
  if (!(k_plain & bit) || (b.mask & bit) || !(std::abs(v) <= k_max_word_value)) return false;
  b.mask |= bit;
  b.val[static_cast<std::size_t>(L - 'A')] = v;
  b.col[static_cast<std::size_t>(L - 'A')] = col;
  kind = WordKind::Word;
  return true;
}

Result<bool> Reader::parse_iso(std::string_view line, int ln, Block& b) {
  const char* p = line.data();
  const char* const e = p + line.size();
  const char* const base = p;
  // A line of the program's text (they are views of it) ends before its LF or CR: numbers
  // are read without testing for the line's end (parse_num<true>).
  const auto at = [](const char* q) { return reinterpret_cast<std::uintptr_t>(q); };
  const bool terminated = at(p) >= at(text_.data()) && at(e) < at(text_.data() + text_.size()) &&
                          (*e == '\n' || *e == '\r');
  auto colof = [&](const char* q) { return static_cast<int>(q - base) + 1; };
  while (p < e && (*p == ' ' || *p == '\t')) ++p;
  if (p < e && *p == '/') {
    if (opt_.block_delete) return false;
    ++p;
  }
  if (d_ == Dialect::Linuxcnc && p < e && (*p == 'o' || *p == 'O')) {
    return parse_oword(line, static_cast<std::size_t>(p - base), ln, b);
  }
  bool any = false;
  bool first_word = true;
  const bool siemens = d_ == Dialect::Siemens;
  while (p < e) {
    const char c = *p;
    const std::uint8_t cc = char_class(c);
    if (cc & k_blank) {
      ++p;
      continue;
    }
    if (cc & k_letter) {
      const char L = up(c);
      const int col = colof(p);
      if (!any) b.first_col = col;
      ++p;
      IsoWord w{WordKind::Word, nullptr};
      // A word of a letter and a decimal number (nearly every word of a CAM program): read
      // here. Anything else, and what may be more (Siemens R1=, L100, I1=, A3=; an exponent
      // the general path names), goes the general path.
      if (p < e && (char_class(*p) & k_num_start) && !(siemens && (L == 'R' || L == 'L'))) {
        double v = 0.0;
        const char* q = terminated ? parse_num<true>(p, e, v) : parse_num(p, e, v);
        if (q && (q == e || !(char_class(*q) & k_num_more))) {
          if (WordKind plain; plain_word(b, L, v, col, plain)) {
            w = IsoWord{plain, q};
          } else {
            auto kind = word_value(b, L, v, col, first_word, p, q);
            if (!kind) return Unexpected{std::move(kind).error()};
            w = IsoWord{*kind, q};
          }
        }
      }
      if (!w.end) {
        auto g = iso_word(line, p, L, col, ln, b, first_word);
        if (!g) return Unexpected{std::move(g).error()};
        w = *g;
      }
      if (w.kind == WordKind::Stop) return false;
      p = w.end;
      any = any || w.kind == WordKind::Word;
      first_word = false;
      continue;
    }
    if (c == '(' && d_ != Dialect::Siemens) {
      const char* q =
          static_cast<const char*>(std::memchr(p, ')', static_cast<std::size_t>(e - p)));
      if (!q) return error(ln, colof(p), "comment '(' is not closed by ')' on this line");
      comment(std::string_view(p + 1, static_cast<std::size_t>(q - p - 1)));
      p = q + 1;
      continue;
    }
    if (c == ';') {
      comment(std::string_view(p + 1, static_cast<std::size_t>(e - p - 1)));
      break;
    }
    if (c == '%') {
      if (any) return error(ln, colof(p), "'%' must stand alone on its line");
      break;
    }
    if (c == '#' && d_ != Dialect::Siemens) {  // #100 = expression
      std::size_t pos = static_cast<std::size_t>(p - base);
      ExprError pe;
      const auto ref = parse_param(line, pos, ExprStyle::Iso, pe);
      if (!ref) return error(ln, static_cast<int>(pe.pos) + 1, pe.message);
      ROTSYNC_TRY(assignment(line, pos, ln, colof(p), *ref));
      p = base + pos;
      any = true;
      first_word = false;
      continue;
    }
    return error(ln, colof(p), fmt::format("unexpected character '{}'", printable(c)));
  }
  return any;
}

Result<Reader::IsoWord> Reader::iso_word(std::string_view line, const char* p, char L, int col,
                                         int ln, Block& b, bool first_word) {
  const char* const e = line.data() + line.size();
  if (d_ == Dialect::Siemens) {
    auto w = siemens_word(line, p, L, col, ln, b);
    if (!w) return Unexpected{std::move(w).error()};
    if (w->end || w->kind == WordKind::Stop) return *w;
  }
  if (p < e && is_letter(*p)) return iso_keyword(line, p, col, ln, b);  // a keyword
  while (p < e && (*p == ' ' || *p == '\t')) ++p;
  if (d_ == Dialect::Siemens && L == 'T' && p < e && *p == '=') {  // T="BALL_D10"
    const char* r = p + 1;
    while (r < e && (*r == ' ' || *r == '\t')) ++r;
    if (r < e && *r == '"') {
      const char* q =
          static_cast<const char*>(std::memchr(r + 1, '"', static_cast<std::size_t>(e - r - 1)));
      if (!q) {
        return error(ln, static_cast<int>(r - line.data()) + 1,
                     "T=\"...\": the tool's name is not closed by '\"' on this line");
      }
      tool_note(ln, col,
                fmt::format("T=\"{}\"",
                            quote(std::string_view(r + 1, static_cast<std::size_t>(q - r - 1)))));
      return IsoWord{WordKind::Word, q + 1};
    }
  }
  double v = 0.0;
  const char* const num_begin = p;
  const bool siemens_expr = d_ == Dialect::Siemens && p < e && *p == '=';  // X=R1+2
  const bool iso_operand =
      d_ != Dialect::Siemens && p < e &&
      (*p == '#' || *p == '[' ||
       ((*p == '-' || *p == '+') && p + 1 < e && (p[1] == '#' || p[1] == '[')));  // X-#1
  const char* q = nullptr;
  if (siemens_expr || iso_operand) {
    std::size_t pos = static_cast<std::size_t>(p - line.data()) + (siemens_expr ? 1 : 0);
    auto x = value(line, pos, ln, iso_operand);
    if (!x) return Unexpected{x.error()};
    v = *x;
    q = line.data() + pos;
  } else {
    q = parse_num(p, e, v);
  }
  if (!q) return error(ln, col, fmt::format("word '{}' needs a number", L));
  p = q;
  if (!siemens_expr && !iso_operand && p + 1 < e && (*p == 'e' || *p == 'E') &&
      (std::isdigit(static_cast<unsigned char>(p[1])) || p[1] == '+' || p[1] == '-')) {
    const char* x = p + 2;
    while (x < e && std::isdigit(static_cast<unsigned char>(*x))) ++x;
    return error(
        ln, col,
        fmt::format("word '{}': exponent notation ('{}') is not allowed in NC "
                    "programs; write the number in full",
                    L,
                    std::string_view(num_begin, std::min<std::size_t>(
                                                    static_cast<std::size_t>(x - num_begin), 40))));
  }
  auto kind = word_value(b, L, v, col, first_word, num_begin, p);
  if (!kind) return Unexpected{std::move(kind).error()};
  return IsoWord{*kind, p};
}

Result<Reader::WordKind> Reader::word_value(Block& b, char L, double v, int col, bool first_word,
                                            const char* num_begin, const char* num_end) {
  const int ln = b.line;
  if (L == 'O' && first_word && d_ != Dialect::Linuxcnc) {  // program number
    if (!stack_.empty() && d_ == Dialect::Fanuc) {
      return error(ln, col,
                   fmt::format("subprogram {} called at line {} has no M99 before this "
                               "program number",
                               stack_.back().shown, stack_.back().call_line));
    }
    return WordKind::Word;
  }
  if (L == 'N') {
    if (!(v >= 0.0 && v <= k_max_block_number)) {  // range-checked before the conversion
      return error(
          ln, col,
          fmt::format("block number 'N{}' out of range [0, {:.0f}]",
                      std::string_view(num_begin, static_cast<std::size_t>(std::min<std::ptrdiff_t>(
                                                      num_end - num_begin, 40))),
                      k_max_block_number));
    }
    b.n_number = static_cast<int>(v);
    return WordKind::Number;  // block number
  }
  // The letters of words (the others are refused or unknown).
  constexpr std::string_view k_word_letters = "GMXYZABCIJKFSTHDPRQL";
  if (k_word_letters.find(L) != std::string_view::npos) {
    ROTSYNC_TRY(add_word(b, L, v, col));
  } else if (L == 'U' || L == 'V' || L == 'W') {
    ROTSYNC_TRY(refuse(ln, col,
                       fmt::format("axis word '{}' (an axis the machine model does not have)", L)));
  } else {
    ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown word '{}'", L)));
  }
  return WordKind::Word;
}

Result<Reader::IsoWord> Reader::siemens_word(std::string_view line, const char* p, char L, int col,
                                             int ln, Block& b) {
  const char* const e = line.data() + line.size();
  if ((L == 'R' || L == 'L') && p < e && std::isdigit(static_cast<unsigned char>(*p))) {
    const char* q = p;
    while (q < e && std::isdigit(static_cast<unsigned char>(*q))) ++q;
    const char* r = q;
    while (r < e && (*r == ' ' || *r == '\t')) ++r;
    if (L == 'R' && r < e && *r == '=') {  // R1 = expression
      std::size_t pos = static_cast<std::size_t>(p - 1 - line.data());
      ExprError pe;
      const auto ref = parse_param(line, pos, ExprStyle::Siemens, pe);
      if (!ref) return error(ln, static_cast<int>(pe.pos) + 1, pe.message);
      ROTSYNC_TRY(assignment(line, pos, ln, col, *ref));
      return IsoWord{WordKind::Word, line.data() + pos};
    }
    if (L == 'L') {  // L100: call of subprogram L100 (P: the number of runs)
      if (flow_.kind != FlowKind::None) return error(ln, col, "two subprogram calls in one block");
      flow_.kind = FlowKind::Call;
      flow_.label = flow_.shown = std::string(p - 1, q);
      std::transform(flow_.label.begin(), flow_.label.end(), flow_.label.begin(),
                     [](char ch) { return up(ch); });
      flow_.col = col;
      return IsoWord{WordKind::Word, q};
    }
  }
  // CR=, I1= J1= K1= (arcs.cpp)
  auto g = siemens_geometry_word(b, p - 1, e, col);
  if (!g) return Unexpected{g.error()};
  if (*g) return IsoWord{WordKind::Word, *g};
  if ((L == 'A' || L == 'B' || L == 'C') && p + 1 < e && (p[0] == '2' || p[0] == '3') &&
      p[1] == '=') {
    // Orientation programming: A3= B3= C3= direction vector (A2= ... Euler/RPY angles).
    const std::string name = fmt::format("{}{}=", L, p[0]);
    if (p[0] == '2') {
      ROTSYNC_TRY(unknown(ln, col,
                          fmt::format("'{}' (Euler/RPY orientation angles) is not supported; "
                                      "program the direction vector A3= B3= C3=",
                                      name)));
    }
    const bool vector_word = p[0] == '3';
    p += 2;
    double v = 0.0;
    const char* q = parse_num(p, e, v);
    if (!q) return error(ln, col, fmt::format("word '{}' needs a number", name));
    if (vector_word) ROTSYNC_TRY(add_vector_word(b, L - 'A', v, col, name));
    return IsoWord{WordKind::Word, q};
  }
  return IsoWord{WordKind::Word, nullptr};
}

Result<Reader::IsoWord> Reader::iso_keyword(std::string_view line, const char* p, int col, int ln,
                                            Block& b) {
  const char* const base = line.data();
  const char* const e = base + line.size();
  const char* q = p - 1;
  while (p < e && (is_letter(*p) || (*p >= '0' && *p <= '9') || *p == '_')) ++p;
  std::string kw(q, p);
  std::transform(kw.begin(), kw.end(), kw.begin(), [](char ch) { return up(ch); });
  if (kw.size() >= 4 && (kw.compare(1, 3, "NAN") == 0 || kw.compare(1, 3, "INF") == 0)) {
    // "Xnan", "Finf": not a keyword but a word whose value is not a number.
    return error(
        ln, col,
        fmt::format("word '{}' needs a number (got '{}'; a word needs a finite "
                    "number)",
                    kw[0], quote(std::string_view(q + 1, static_cast<std::size_t>(p - q - 1)))));
  }
  if (d_ != Dialect::Siemens) {
    ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown word '{}'", quote(kw))));
    return IsoWord{WordKind::Word, p};
  }
  if (kw == "PROC") {  // a subprogram's first block; the rest of it is its name
    flow_ = Flow{};
    flow_.kind = FlowKind::SubDef;
    flow_.col = col;
    return IsoWord{WordKind::Stop, p};
  }
  if (kw == "RET") {
    flow_.kind = FlowKind::Return;
    flow_.col = col;
    return IsoWord{WordKind::Word, p};
  }
  if (labels().count(kw)) {  // the name of a PROC of this file: its call
    if (p < e && *p == '(') {
      ROTSYNC_TRY(refuse(ln, col, fmt::format("the call of '{}' with arguments", kw)));
    }
    if (flow_.kind != FlowKind::None) return error(ln, col, "two subprogram calls in one block");
    flow_.kind = FlowKind::Call;
    flow_.label = kw;
    flow_.shown = kw;
    flow_.col = col;
    return IsoWord{WordKind::Word, p};
  }
  if (kw == "CYCLE800") {  // swivel plane (cycle800.cpp)
    auto r = parse_cycle800(line, p, ln, col);
    if (!r) return Unexpected{r.error()};
    b.geo.cycle800_col = col;
    return IsoWord{WordKind::Word, *r};
  }
  const char* r = p;
  while (r < e && (*r == ' ' || *r == '\t')) ++r;
  if (kw == "CYCLE832") {  // high-speed settings (modes.cpp)
    if (r >= e || *r != '(') {
      return error(ln, col,
                   "CYCLE832 needs its arguments in brackets: CYCLE832(_TOL, "
                   "_TOLM, _OTOL) or CYCLE832() (deselection)");
    }
    auto call_end = cycle832(line, r, ln, col);
    if (!call_end) return Unexpected{call_end.error()};
    return IsoWord{WordKind::Word, *call_end};
  }
  if (r < e && *r == '=' && !(r + 1 < e && r[1] == '=')) {  // ADIS=0.05, CTOL=0.01
    std::size_t pos = static_cast<std::size_t>(r - base) + 1;
    auto x = value(line, pos, ln, false);
    if (!x) return Unexpected{x.error()};
    ROTSYNC_TRY(siemens_setting(b, kw, *x, col));
    return IsoWord{WordKind::Word, base + pos};
  }
  std::string_view args;
  if (r < e && *r == '(') {  // TRAORI(1), MSG("..."), WORKPIECE(...): the arguments
    const char* close = skip_arguments(r, e);
    if (!close) {
      return error(ln, static_cast<int>(r - base) + 1,
                   fmt::format("'(' after {} is not closed by ')' on this line", kw));
    }
    args = std::string_view(r + 1, static_cast<std::size_t>(close - r - 2));
    p = close;
  }
  ROTSYNC_TRY(siemens_keyword(b, kw, args, col));
  return IsoWord{WordKind::Word, p};
}

}  // namespace rotsync::nc::detail
