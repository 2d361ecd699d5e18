#include "rotsync/nc/reader.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

#ifdef __linux__
#include <sys/mman.h>
#endif

#include <fmt/format.h>

#include "rotsync/limits.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::nc {

std::string Diagnostic::to_string() const {
  return fmt::format("{}:{}:{}: warning: {}", where.file, where.line, where.column, message);
}

namespace {

constexpr double k_mm_per_inch = 25.4;
constexpr std::size_t k_max_header_comments = 1000;

/// Words of one block, as parsed.
struct Block {
  int line = 0;
  int n_number = -1;       ///< N word of the block, -1 if none
  std::uint32_t mask = 0;  ///< letters present (bit = letter - 'A')
  std::uint32_t incr = 0;  ///< letters given incrementally (Heidenhain IX, IC, ...)
  std::array<double, 26> val{};
  std::array<int, 26> col{};
  struct Code {
    int code10;  ///< code × 10 (G43.4 -> 434)
    int col;
  };
  std::array<Code, 16> g{};
  int ng = 0;
  std::array<Code, 8> m{};
  int nm = 0;
  // Dialect keywords resolved by the parsers into flags.
  bool tcp_on = false, tcp_off = false, tcp_vector = false;
  bool rapid_once = false;        ///< Heidenhain FMAX
  bool arc_block = false;         ///< Heidenhain C block (arc about CC)
  int arc_dir = 0;                ///< Heidenhain DR-: 2, DR+: 3
  bool radius_arc = false;        ///< Heidenhain CR block
  bool set_centre = false;        ///< Heidenhain CC block
  std::optional<double> dwell_s;  ///< Heidenhain cycle 9
  bool end = false;               ///< END PGM
  int tcp_col = 0;
  int first_col = 1;  ///< column of the block's first word
  /// Tool vector words: Siemens A3= B3= C3=, Heidenhain TX TY TZ (bit i = component i).
  std::array<double, 3> vec{};
  unsigned vec_mask = 0;
  int vec_col = 0;        ///< column of the first vector word
  bool ln_block = false;  ///< Heidenhain LN block

  void clear(int ln) {
    line = ln;
    n_number = -1;
    first_col = 1;
    mask = incr = 0;
    ng = nm = 0;
    tcp_on = tcp_off = tcp_vector = rapid_once = arc_block = radius_arc = set_centre = end = false;
    arc_dir = 0;
    dwell_s.reset();
    tcp_col = 0;
    vec = {};
    vec_mask = 0;
    vec_col = 0;
    ln_block = false;
  }
  [[nodiscard]] bool has(char c) const { return (mask >> (c - 'A')) & 1u; }
  [[nodiscard]] double get(char c) const { return val[static_cast<std::size_t>(c - 'A')]; }
  [[nodiscard]] int column(char c) const { return col[static_cast<std::size_t>(c - 'A')]; }
};

/// Fast decimal number: [+-] digits [. digits]; exact (correctly rounded) for up to 15
/// significant digits, else std::from_chars. Returns the end, or nullptr if no number.
const char* parse_num(const char* p, const char* end, double& out) {
  const char* s = p;
  bool neg = false;
  if (p < end && (*p == '+' || *p == '-')) neg = *p++ == '-';
  std::uint64_t mant = 0;
  int digits = 0, frac = 0;
  bool any = false;
  while (p < end && static_cast<unsigned>(*p - '0') < 10u) {
    mant = mant * 10 + static_cast<unsigned>(*p - '0');
    digits += mant != 0;
    ++p;
    any = true;
  }
  if (p < end && *p == '.') {
    ++p;
    while (p < end && static_cast<unsigned>(*p - '0') < 10u) {
      mant = mant * 10 + static_cast<unsigned>(*p - '0');
      digits += mant != 0;
      ++frac;
      ++p;
      any = true;
    }
  }
  if (!any) return nullptr;
  if (digits <= 15 && frac <= 22) {
    static constexpr double k_pow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                         1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                         1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    const double v = static_cast<double>(mant) / k_pow10[frac];
    out = neg ? -v : v;
    return p;
  }
  std::string tmp(neg ? s + 1 : s, p);
  if (!tmp.empty() && tmp[0] == '+') tmp.erase(0, 1);
  double v = 0.0;
  const auto r = std::from_chars(tmp.data(), tmp.data() + tmp.size(), v);
  if (r.ec != std::errc() || !std::isfinite(v)) return nullptr;  // out of range
  out = neg ? -v : v;
  return p;
}

/// Largest magnitude of a word value (mm, deg, mm/min, s): beyond it a value is a typo, and
/// arithmetic on it (arc chords, durations) would overflow.
constexpr double k_max_word_value = 1e9;

/// A character for a message: printable as is, else as \xNN (binary data).
std::string printable(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) return std::string(1, c);
  return fmt::format("\\x{:02X}", static_cast<unsigned>(u));
}

bool is_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
char up(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 32) : c; }

/// Modal group of a G code (×10) other than motion, for the one-code-per-group rule of
/// RS274 / ISO 6983: 0 = none, else an index into `k_group_names`.
int modal_group(int code10) {
  switch (code10) {
    case 170: case 180: case 190: return 1;
    case 900: case 910: return 2;
    case 901: case 911: return 3;
    case 930: case 940: case 950: return 4;
    case 200: case 210: case 700: case 710: case 7000: case 7100: return 5;
    case 400: case 410: case 420: return 6;
    case 430: case 434: case 435: case 490: return 7;
    case 540: case 550: case 560: case 570: case 580: case 590: case 541: case 591: case 592:
    case 593: return 8;
    case 600: case 610: case 611: case 640: case 6410: case 6420: case 6430: case 6440: return 9;
    default: return 0;
  }
}
constexpr const char* k_group_names[] = {"",
                                         "plane selection",
                                         "distance mode",
                                         "arc distance mode",
                                         "feed mode",
                                         "units",
                                         "cutter compensation",
                                         "tool length / tool center point",
                                         "work offset",
                                         "path control mode"};

std::string g_name(int code10) {
  return code10 % 10 ? fmt::format("G{}.{}", code10 / 10, code10 % 10)
                     : fmt::format("G{}", code10 / 10);
}

/// The reader: parses lines into Blocks and executes them on a modal machine state.
class Reader {
 public:
  Reader(std::string_view text, std::string file, const ReadOptions& opt)
      : text_(text), file_(std::move(file)), opt_(opt), m_(opt.machine) {}

  Result<Program> run();

 private:
  // --- diagnostics
  Unexpected error(int line, int col, std::string msg) const {
    return fail(ErrorCode::Parse, std::move(msg), SourcePos{file_, line, col});
  }
  /// An unknown code: an error, or with `lenient` a warning (returns true = go on).
  Result<void> unknown(int line, int col, std::string msg) {
    if (!opt_.lenient) return error(line, col, std::move(msg) + " (use --lenient to ignore it)");
    warn(line, col, std::move(msg) + ": ignored");
    return {};
  }
  /// A code that would change the path but is not read: an error even under --lenient
  /// (ignoring it would simulate another path than the program's).
  Result<void> refuse(int line, int col, const std::string& what) {
    return error(line, col,
                 what + " is not read; it changes the path, so it is an error even with --lenient");
  }
  void mode(int line, int col, std::string code) {
    prog_.modes.push_back(Diagnostic{SourcePos{file_, line, col}, std::move(code)});
  }
  void warn(int line, int col, std::string msg) {
    prog_.warnings.push_back(Diagnostic{SourcePos{file_, line, col}, std::move(msg)});
  }
  void comment(std::string_view text) {
    if (prog_.motion_blocks == 0 && prog_.header_comments.size() < k_max_header_comments) {
      prog_.header_comments.emplace_back(text);
    }
  }

  // --- parsing
  Result<bool> parse_iso(std::string_view line, int ln, Block& b);
  Result<bool> parse_heidenhain(std::string_view line, int ln, Block& b);
  Result<void> add_word(Block& b, char letter, double v, int col, bool incremental = false);
  Result<void> siemens_keyword(Block& b, std::string_view kw, int col);

  // --- execution
  Result<void> execute(const Block& b);
  Result<void> move(const Block& b, int motion, int motion_col);
  Result<void> emit(const Block& b, const std::array<double, 5>& target, int motion,
                    const std::optional<Vec3>& centre, int arc_dir, double turns, int col);
  void push_point(const Vec3& tip, const std::array<double, 2>& r, double feed_mm_s, Motion mo,
                  int line);
  /// A tool-vector component word (Siemens A3=, Heidenhain TX, ...); `component` 0..2.
  Result<void> add_vector_word(Block& b, int component, double v, int col,
                               const std::string& name);
  [[nodiscard]] std::array<double, 5> programmed() const;
  [[nodiscard]] double rotary_to_rad(int i, double deg) const {
    return deg_to_rad(deg) * sign_[static_cast<std::size_t>(i)];
  }

  std::string_view text_;
  std::string file_;
  const ReadOptions& opt_;
  const kinematics::Machine& m_;
  Dialect d_ = Dialect::Fanuc;
  Program prog_;
  std::vector<PathPoint> pts_;
  std::array<double, 2> sign_{1.0, 1.0};

  // Modal state.
  int motion_ = 0;  ///< 0 rapid, 1 feed, 2 cw, 3 ccw
  int motion_line_ = 0;
  bool absolute_ = true;
  bool arc_abs_ = false;  ///< LinuxCNC G90.1
  bool inch_ = false;
  bool inverse_time_ = false;
  int plane_ = 17;
  bool tcp_ = false;
  bool tcp_vector_ = false;
  bool exact_stop_mode_ = false;
  double feed_mm_min_ = 0.0;  ///< in program units per min
  // Position: tool tip (WCS), rotary angles, machine linear axes.
  Vec3 tip_ = Vec3::Zero();
  std::array<double, 2> rot_{0.0, 0.0};
  Vec3 lin_ = Vec3::Zero();
  bool started_ = false;
  double pending_dwell_ = 0.0;
  int block_n_ = -1;               ///< N number of the block being executed
  bool hh_cycle_def_ = false;      ///< Heidenhain: inside a CYCL DEF (its Q parameter lines)
  std::optional<Vec3> hh_centre_;  ///< Heidenhain CC (programmed coordinates, mm)
  bool stopped_ = false;           ///< after M2/M30/END PGM
  bool zero_time_warned_ = false;
  // Orientation cache.
  std::array<double, 2> orient_rot_{1e300, 1e300};
  Vec3 orient_ = Vec3::UnitZ();
};

Result<void> Reader::add_vector_word(Block& b, int component, double v, int col,
                                     const std::string& name) {
  if (!std::isfinite(v) || std::abs(v) > k_max_word_value) {
    return error(b.line, col, fmt::format("word '{}': number out of range (|value| <= {:g})",
                                          name, k_max_word_value));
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
  if (k < 0 || k >= 26) return error(b.line, col, fmt::format("unexpected character '{}'", printable(letter)));
  if (!std::isfinite(v) || std::abs(v) > k_max_word_value) {
    return error(b.line, col, fmt::format("word '{}': number out of range (|value| <= {:g})",
                                          letter, k_max_word_value));
  }
  if (letter == 'G' || letter == 'M') {
    if (v > 9999.9) {
      return error(b.line, col, fmt::format("word '{}{}' is not a valid {} code", letter, v, letter));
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

Result<void> Reader::siemens_keyword(Block& b, std::string_view kw, int col) {
  if (kw == "TRAORI") {
    b.tcp_on = true;
    b.tcp_col = col;
    return {};
  }
  if (kw == "TRAFOOF") {
    b.tcp_off = true;
    b.tcp_col = col;
    return {};
  }
  // Orientation interpolation and reference: ORIVECT/ORIPLANE (large circle) are read as
  // ORIAXES (rotary axes linear between the block ends' IK solutions).
  if (kw == "ORIAXES" || kw == "ORIVECT" || kw == "ORIPLANE" || kw == "ORIWKS" || kw == "ORIMKS" ||
      kw == "CFTCP" || kw == "CFC" ||
      kw == "BRISK" || kw == "SOFT" || kw == "FFWON" || kw == "FFWOF" || kw == "MSG") {
    return {};
  }
  // Look-ahead and smoothing: program state, the path is unchanged.
  if (kw == "CYCLE832" || kw == "COMPCAD" || kw == "COMPCURV" || kw == "COMPSURF" ||
      kw == "COMPOF" || kw == "G641" || kw == "G642" || kw == "G643" || kw == "G644" ||
      kw == "G645") {
    mode(b.line, col, std::string(kw));
    return {};
  }
  if (kw == "SUPA" || kw == "CIP" || kw == "CR" || kw == "CT" || kw == "TRANS" ||
      kw == "ATRANS" || kw == "ROT" || kw == "AROT" || kw == "SCALE" || kw == "ASCALE" ||
      kw == "MIRROR" || kw == "AMIRROR" || kw == "CYCLE800" || kw == "TOROT" || kw == "TCARR" ||
      kw == "CALL" || kw == "PCALL" || kw == "MCALL" || kw == "REPEAT" || kw == "GOTOF" ||
      kw == "GOTOB" || kw == "IF" || kw == "WHILE" || kw == "FOR" || kw == "DEF") {
    return refuse(b.line, col, fmt::format("Siemens instruction '{}'", quote(kw)));
  }
  return unknown(b.line, col, fmt::format("unknown Siemens instruction '{}'", quote(kw)));
}

Result<bool> Reader::parse_iso(std::string_view line, int ln, Block& b) {
  const char* p = line.data();
  const char* const e = p + line.size();
  const char* const base = p;
  auto colof = [&](const char* q) { return static_cast<int>(q - base) + 1; };
  while (p < e && (*p == ' ' || *p == '\t')) ++p;
  if (p < e && *p == '/') {
    if (opt_.block_delete) return false;
    ++p;
  }
  bool any = false;
  bool first_word = true;
  while (p < e) {
    const char c = *p;
    if (c == ' ' || c == '\t' || c == '\r') {
      ++p;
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
    if (!is_letter(c)) {
      return error(ln, colof(p), fmt::format("unexpected character '{}'", printable(c)));
    }
    const char L = up(c);
    const int col = colof(p);
    if (!any) b.first_col = col;
    ++p;
    if (d_ == Dialect::Siemens && (L == 'A' || L == 'B' || L == 'C') && p + 1 < e &&
        (p[0] == '2' || p[0] == '3') && p[1] == '=') {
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
      p = q;
      if (vector_word) ROTSYNC_TRY(add_vector_word(b, L - 'A', v, col, name));
      any = true;
      first_word = false;
      continue;
    }
    if (p < e && is_letter(*p)) {  // a keyword
      const char* q = p - 1;
      while (p < e && (is_letter(*p) || (*p >= '0' && *p <= '9') || *p == '_')) ++p;
      std::string kw(q, p);
      std::transform(kw.begin(), kw.end(), kw.begin(), [](char ch) { return up(ch); });
      if (kw.size() >= 4 && (kw.compare(1, 3, "NAN") == 0 || kw.compare(1, 3, "INF") == 0)) {
        // "Xnan", "Finf": not a keyword but a word whose value is not a number.
        return error(ln, col, fmt::format("word '{}' needs a number (got '{}'; a word needs a finite "
                                          "number)",
                                          L, quote(std::string_view(q + 1, static_cast<std::size_t>(p - q - 1)))));
      }
      if (d_ == Dialect::Siemens) {
        if (p < e && *p == '(') {  // TRAORI(1) and the like: skip the arguments
          const char* r =
              static_cast<const char*>(std::memchr(p, ')', static_cast<std::size_t>(e - p)));
          p = r ? r + 1 : e;
        }
        ROTSYNC_TRY(siemens_keyword(b, kw, col));
      } else {
        ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown word '{}'", quote(kw))));
      }
      any = true;
      first_word = false;
      continue;
    }
    while (p < e && (*p == ' ' || *p == '\t')) ++p;
    double v = 0.0;
    const char* const num_begin = p;
    const char* q = parse_num(p, e, v);
    if (!q) {
      return error(ln, col, fmt::format("word '{}' needs a number", L));
    }
    p = q;
    if (p + 1 < e && (*p == 'e' || *p == 'E') &&
        (std::isdigit(static_cast<unsigned char>(p[1])) || p[1] == '+' || p[1] == '-')) {
      const char* x = p + 2;
      while (x < e && std::isdigit(static_cast<unsigned char>(*x))) ++x;
      return error(ln, col,
                   fmt::format("word '{}': exponent notation ('{}') is not allowed in NC "
                               "programs; write the number in full",
                               L, std::string_view(num_begin, std::min<std::size_t>(static_cast<std::size_t>(x - num_begin), 40))));
    }
    if (L == 'O' && first_word && d_ != Dialect::Linuxcnc) {  // program number
      any = true;
      first_word = false;
      continue;
    }
    if (L == 'N') {
      first_word = false;
      if (v >= 0.0 && v < 2147483647.0) b.n_number = static_cast<int>(v);
      continue;  // block number
    }
    switch (L) {
      case 'G':
      case 'M':
      case 'X':
      case 'Y':
      case 'Z':
      case 'A':
      case 'B':
      case 'C':
      case 'I':
      case 'J':
      case 'K':
      case 'F':
      case 'S':
      case 'T':
      case 'H':
      case 'D':
      case 'P':
      case 'R':
      case 'Q':
        ROTSYNC_TRY(add_word(b, L, v, col));
        break;
      case 'U':
      case 'V':
      case 'W':
        ROTSYNC_TRY(refuse(ln, col, fmt::format("axis word '{}' (an axis the machine model does not have)", L)));
        break;
      default:
        ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown word '{}'", L)));
    }
    any = true;
    first_word = false;
  }
  return any;
}

/// Heidenhain conversational (Klartext) blocks.
Result<bool> Reader::parse_heidenhain(std::string_view line, int ln, Block& b) {
  std::size_t i = 0;
  const std::size_t n = line.size();
  auto skip = [&] {
    while (i < n && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
  };
  auto word = [&] {
    skip();
    const std::size_t s = i;
    while (i < n && line[i] != ' ' && line[i] != '\t' && line[i] != '\r' && line[i] != ';') ++i;
    return std::string(line.substr(s, i - s));
  };
  skip();
  if (i < n && line[i] == '/') {
    if (opt_.block_delete) return false;
    ++i;
  }
  {
    const std::size_t n0 = i;
    long num = 0;
    while (i < n && std::isdigit(static_cast<unsigned char>(line[i]))) {  // block number
      if (num < 100000000) num = num * 10 + (line[i] - '0');
      ++i;
    }
    if (i > n0) b.n_number = static_cast<int>(num);
  }
  skip();
  if (i >= n) return false;
  if (line[i] == ';' || line[i] == '*') {
    comment(line.substr(i + 1));
    return false;
  }
  const int kcol = static_cast<int>(i) + 1;
  b.first_col = kcol;
  // Comment at the end of any block.
  std::string_view body = line.substr(i);
  if (const auto sc = body.find(';'); sc != std::string_view::npos) {
    comment(body.substr(sc + 1));
    body = body.substr(0, sc);
  }
  const std::size_t body_end = i + body.size();
  std::string kw = word();
  std::string up_kw = kw;
  std::transform(up_kw.begin(), up_kw.end(), up_kw.begin(), [](char ch) { return up(ch); });
  auto rest_upper = [&] {
    std::string r(line.substr(i, body_end - i));
    std::transform(r.begin(), r.end(), r.begin(), [](char ch) { return up(ch); });
    return r;
  };
  if (up_kw == "BEGIN" || up_kw == "END") {
    const std::string r = rest_upper();
    if (r.find("PGM") == std::string::npos) return error(ln, kcol, "expected 'PGM' after " + up_kw);
    if (up_kw == "BEGIN")
      inch_ = r.find(" INCH") != std::string::npos;
    else
      b.end = true;
    return up_kw == "END";
  }
  if (up_kw == "BLK" || up_kw == "STOP" || up_kw == "TOOL")
    return false;  // TOOL CALL/DEF: no motion
  if (up_kw == "FUNCTION") {
    const std::string r = rest_upper();
    if (r.find("RESET TCPM") != std::string::npos) {
      b.tcp_off = true;
    } else if (r.find("TCPM") != std::string::npos) {
      if (r.find("AXIS SPAT") != std::string::npos) {
        return error(ln, kcol,
                     "FUNCTION TCPM AXIS SPAT (spatial angles) is not supported; use AXIS POS");
      }
      if (r.find("PATHCTRL VECTOR") != std::string::npos) {
        warn(ln, kcol,
             "PATHCTRL VECTOR: read as PATHCTRL AXIS (rotary axes linear between blocks)");
      }
      b.tcp_on = true;
    } else {
      ROTSYNC_TRY(unknown(ln, kcol, "unknown FUNCTION '" + r + "'"));
      return false;
    }
    b.tcp_col = kcol;
    return true;
  }
  if (up_kw == "CYCL") {
    const std::string r = rest_upper();
    if (r.find("DEF 9.1") != std::string::npos) {
      const auto p = r.find("DWELL");
      double v = 0.0;
      const char* s = r.c_str() + (p == std::string::npos ? r.size() : p + 5);
      while (*s == ' ') ++s;
      if (p == std::string::npos || !parse_num(s, r.c_str() + r.size(), v) || v < 0) {
        return error(ln, kcol, "CYCL DEF 9.1 needs 'DWELL <seconds>'");
      }
      b.dwell_s = v;
      return true;
    }
    hh_cycle_def_ = true;  // Q lines that follow are the cycle's parameters
    if (r.find("DEF 9.0") != std::string::npos || r.find("DEF 247") != std::string::npos)
      return false;
    if (r.find("DEF 32") != std::string::npos) {  // TOLERANCE: smoothing, program state
      mode(ln, kcol, "CYCL" + r);
      return false;
    }
    if (r.find("CALL") != std::string::npos || r.find("DEF 7") != std::string::npos ||
        r.find("DEF 8") != std::string::npos || r.find("DEF 10") != std::string::npos ||
        r.find("DEF 11") != std::string::npos || r.find("DEF 19") != std::string::npos ||
        r.find("DEF 26") != std::string::npos) {
      ROTSYNC_TRY(refuse(ln, kcol, "'CYCL" + r + "' (cycle call, datum shift, mirror, rotation, "
                                   "scaling or tilted plane)"));
    }
    ROTSYNC_TRY(unknown(ln, kcol, "unknown cycle 'CYCL " + r + "'"));
    return false;
  }
  if (up_kw.size() > 1 && up_kw[0] == 'Q' && std::isdigit(static_cast<unsigned char>(up_kw[1]))) {
    // Cycle parameter lines continue a CYCL DEF; elsewhere a Q line sets a parameter.
    if (hh_cycle_def_) return false;
    ROTSYNC_TRY(refuse(ln, kcol, "Q parameter assignment '" + kw + "'"));
    return false;
  }
  hh_cycle_def_ = false;
  if (up_kw == "PLANE" && rest_upper().find("RESET") != std::string::npos) {
    return false;  // no tilted plane can be active (PLANE SPATIAL & co. are refused)
  }
  if (up_kw == "CALL" || up_kw == "LBL" || up_kw == "PLANE" || up_kw == "FN" ||
      up_kw == "APPR" || up_kw == "DEP" || up_kw == "RND" || up_kw == "CHF" || up_kw == "CT" ||
      up_kw == "CP" || up_kw == "FL" || up_kw == "FLT" || up_kw == "FC" || up_kw == "FCT" ||
      up_kw == "FPOL" || up_kw == "TRANS" || up_kw == "DECLARE") {
    ROTSYNC_TRY(refuse(ln, kcol, "Heidenhain block '" + kw + "'"));
    return false;
  }
  if (up_kw == "L" || up_kw == "LN" || up_kw == "C" || up_kw == "CC" || up_kw == "CR") {
    b.ln_block = up_kw == "LN";
    b.arc_block = up_kw == "C";
    b.radius_arc = up_kw == "CR";
    b.set_centre = up_kw == "CC";
    while (true) {
      skip();
      if (i >= body_end) break;
      const int col = static_cast<int>(i) + 1;
      std::string w = word();
      std::transform(w.begin(), w.end(), w.begin(), [](char ch) { return up(ch); });
      if (w == "FMAX") {
        b.rapid_once = true;
        continue;
      }
      if (w == "R0") continue;
      if (w == "RL" || w == "RR") {
        ROTSYNC_TRY(unknown(ln, col, "radius compensation '" + w + "' is not supported"));
        continue;
      }
      if (w == "DR-" || w == "DR+") {
        b.arc_dir = w == "DR-" ? 2 : 3;
        continue;
      }
      if (w.size() > 1 && (w[0] == 'T' || w[0] == 'N') && w[1] >= 'X' && w[1] <= 'Z') {
        // LN: TX TY TZ the normalised tool vector; NX NY NZ the surface normal (3-D tool
        // compensation, not simulated).
        if (w[0] == 'N') {
          ROTSYNC_TRY(unknown(ln, col, fmt::format("surface normal '{}' (3-D tool compensation) is "
                                                   "not supported",
                                                   w.substr(0, 2))));
          continue;
        }
        if (!b.ln_block) {
          return error(ln, col, fmt::format("tool vector word '{}' needs an LN block", w.substr(0, 2)));
        }
        double v = 0.0;
        const char* q = parse_num(w.c_str() + 2, w.c_str() + w.size(), v);
        if (!q || q != w.c_str() + w.size()) {
          return error(ln, col, fmt::format("word '{}' needs a number", w));
        }
        ROTSYNC_TRY(add_vector_word(b, w[1] - 'X', v, col, w.substr(0, 2)));
        continue;
      }
      bool incr = false;
      std::size_t k = 0;
      if (w.size() > 1 && w[0] == 'I' && is_letter(w[1])) {
        incr = true;
        k = 1;
      }
      const char L = w[k];
      double v = 0.0;
      const char* s = w.c_str() + k + 1;
      const char* q = parse_num(s, w.c_str() + w.size(), v);
      if (!q || q != w.c_str() + w.size()) {
        return error(ln, col, fmt::format("word '{}' needs a number", w));
      }
      switch (L) {
        case 'X':
        case 'Y':
        case 'Z':
        case 'A':
        case 'B':
        case 'C':
        case 'F':
        case 'R':
          ROTSYNC_TRY(add_word(b, L, v, col, incr));
          break;
        case 'M':
          ROTSYNC_TRY(add_word(b, 'M', v, col));
          break;
        default:
          ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown word '{}'", w)));
      }
    }
    return true;
  }
  if (up_kw.size() > 1 && up_kw[0] == 'M') {  // "5 M30"
    double v = 0.0;
    if (!parse_num(up_kw.c_str() + 1, up_kw.c_str() + up_kw.size(), v)) {
      return error(ln, kcol, "word '" + kw + "' needs a number");
    }
    ROTSYNC_TRY(add_word(b, 'M', v, kcol));
    return true;
  }
  ROTSYNC_TRY(unknown(ln, kcol, "unknown Heidenhain block '" + kw + "'"));
  return false;
}

std::array<double, 5> Reader::programmed() const {
  if (tcp_) return {tip_.x(), tip_.y(), tip_.z(), rot_[0], rot_[1]};
  return {lin_.x(), lin_.y(), lin_.z(), rot_[0], rot_[1]};
}

void Reader::push_point(const Vec3& tip, const std::array<double, 2>& r, double feed_mm_s,
                        Motion mo, int line) {
  if (r != orient_rot_) {
    Axes5 a;
    a.v = {0.0, 0.0, 0.0, r[0], r[1]};
    orient_ = kinematics::forward(m_, a).orientation;
    orient_rot_ = r;
  }
  PathPoint& p = pts_.emplace_back();
  p.tip = tip;
  p.orientation = orient_;
  p.rotary = r;
  p.feed_mm_s = feed_mm_s;
  p.motion = mo;
  p.source_line = line;
  p.block_number = block_n_;
}

Result<void> Reader::execute(const Block& b) {
  const int ln = b.line;
  block_n_ = b.n_number;
  // 1. G codes: modal groups, in RS274 order of execution.
  int motion = -1, motion_col = b.first_col;
  bool dwell = false, one_shot_stop = false;
  std::array<int, std::size(k_group_names)> group_code{};
  group_code.fill(-1);
  for (int k = 0; k < b.ng; ++k) {
    const int g = b.g[static_cast<std::size_t>(k)].code10;
    const int col = b.g[static_cast<std::size_t>(k)].col;
    if (const int grp = modal_group(g); grp > 0) {
      int& prev = group_code[static_cast<std::size_t>(grp)];
      if (prev >= 0 && prev != g) {
        // RS274/NGC (LinuxCNC) rejects this; Fanuc takes the last one: so does --lenient.
        const std::string msg = fmt::format("{} and {} in one block: two codes of the {} group",
                                            g_name(prev), g_name(g), k_group_names[grp]);
        if (!opt_.lenient) return error(ln, col, msg + " (use --lenient to take the last one)");
        warn(ln, col, msg + ": the last one is taken");
      }
      prev = g;
    }
    auto set_motion = [&](int mo) -> Result<void> {
      if (motion >= 0 && motion != mo) {
        return error(ln, col,
                     fmt::format("{} and G{} in one block: two motion codes", g_name(g), motion));
      }
      motion = mo;
      motion_col = col;
      return {};
    };
    const bool fanuc_like = d_ == Dialect::Fanuc;
    switch (g) {
      case 0:
        ROTSYNC_TRY(set_motion(0));
        break;
      case 10:
        ROTSYNC_TRY(set_motion(1));
        break;
      case 20:
        ROTSYNC_TRY(set_motion(2));
        break;
      case 30:
        ROTSYNC_TRY(set_motion(3));
        break;
      case 40:
        dwell = true;
        break;
      case 90:
        one_shot_stop = true;
        break;
      case 170:
        plane_ = 17;
        break;
      case 180:
        plane_ = 18;
        break;
      case 190:
        plane_ = 19;
        break;
      case 200:
      case 210:
        if (d_ == Dialect::Siemens) {
          ROTSYNC_TRY(
              unknown(ln, col, fmt::format("{} is not a Siemens unit code (G70/G71)", g_name(g))));
        } else {
          inch_ = g == 200;
        }
        break;
      case 700:
      case 710:
      case 7000:
      case 7100:
        if (d_ == Dialect::Siemens)
          inch_ = g == 700 || g == 7000;
        else
          ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown G code '{}'", g_name(g))));
        break;
      case 400:
      case 800:
      case 150:
      case 690:
        break;  // cutter comp off, canned cycle off, polar off, tilt off
      case 410:
      case 420:
        ROTSYNC_TRY(refuse(ln, col, fmt::format("{} (cutter radius compensation)", g_name(g))));
        break;
      case 280:
      case 300:
        ROTSYNC_TRY(refuse(ln, col, fmt::format("{} (reference point return)", g_name(g))));
        break;
      case 530:
        ROTSYNC_TRY(refuse(ln, col, "G53 (move in machine coordinates)"));
        break;
      case 520:
      case 920:
      case 921:
      case 922:
      case 923:
      case 100:
        ROTSYNC_TRY(refuse(ln, col, fmt::format("{} (coordinate system shift)", g_name(g))));
        break;
      case 680:
      case 681:
      case 682:
      case 683:
      case 510:
      case 511:
        ROTSYNC_TRY(refuse(ln, col, fmt::format("{} (rotation, tilted plane or scaling)", g_name(g))));
        break;
      case 650:
      case 660:
      case 661:
        ROTSYNC_TRY(refuse(ln, col, fmt::format("{} (macro call)", g_name(g))));
        break;
      case 50:
      case 51:
      case 80:
        // Fanuc high-speed / AI contour control, look-ahead: program state, path unchanged.
        if (fanuc_like && d_ != Dialect::Linuxcnc) {
          mode(ln, col, g_name(g));
        } else {
          ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown G code '{}' in {}", g_name(g), to_string(d_))));
        }
        break;
      case 430:
        break;  // tool length offset (H): the tip is the controlled point
      case 434:
      case 435:
        if (!fanuc_like) {
          ROTSYNC_TRY(
              unknown(ln, col, fmt::format("unknown G code '{}' in {}", g_name(g), to_string(d_))));
          break;
        }
        if (!started_) {
          // nothing to convert yet
        } else if (!tcp_) {
          tip_ =
              kinematics::forward_tip(m_, Axes5{{lin_.x(), lin_.y(), lin_.z(), rot_[0], rot_[1]}});
        }
        tcp_ = true;
        tcp_vector_ = g == 435;
        break;
      case 490:
        if (tcp_ && d_ != Dialect::Linuxcnc) {
          lin_ = kinematics::linear_for(m_, tip_, rot_[0], rot_[1]);
          tcp_ = false;
        }
        tcp_vector_ = false;
        break;
      case 540:
      case 550:
      case 560:
      case 570:
      case 580:
      case 590:
      case 541:
      case 591:
      case 592:
      case 593:
        break;  // work offsets: program coordinates are taken as the WCS
      case 600:
        exact_stop_mode_ = d_ == Dialect::Siemens;
        break;
      case 610:
        // Fanuc G61: exact stop mode; LinuxCNC G61: exact path (no stop).
        exact_stop_mode_ = d_ != Dialect::Linuxcnc;
        break;
      case 611:
        exact_stop_mode_ = true;
        break;
      case 640:
      case 6410:
      case 6420:
      case 6430:
      case 6440:
        exact_stop_mode_ = false;
        if (g != 640) {
          mode(ln, col, g_name(g));
        } else if (b.has('P')) {
          mode(ln, col, fmt::format("G64 P{:g}", b.get('P')));
        }
        break;
      case 900:
        absolute_ = true;
        break;
      case 910:
        absolute_ = false;
        break;
      case 901:
        arc_abs_ = true;
        break;
      case 911:
        arc_abs_ = false;
        break;
      case 930:
        inverse_time_ = true;
        break;
      case 940:
        inverse_time_ = false;
        break;
      case 950:
        ROTSYNC_TRY(unknown(ln, col, "G95 (feed per revolution) is not supported"));
        break;
      default:
        ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown G code '{}'", g_name(g))));
    }
  }
  if (b.tcp_on) {
    if (started_ && !tcp_) {
      tip_ = kinematics::forward_tip(m_, Axes5{{lin_.x(), lin_.y(), lin_.z(), rot_[0], rot_[1]}});
    }
    tcp_ = true;
  }
  if (b.tcp_off) {
    if (tcp_) lin_ = kinematics::linear_for(m_, tip_, rot_[0], rot_[1]);
    tcp_ = false;
  }
  // 2. M codes.
  bool stop_after = false;
  for (int k = 0; k < b.nm; ++k) {
    const int mc = b.m[static_cast<std::size_t>(k)].code10;
    const int col = b.m[static_cast<std::size_t>(k)].col;
    if (mc % 10 != 0) {
      ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown M code 'M{}'", mc / 10.0)));
      continue;
    }
    switch (mc / 10) {
      case 0:
      case 1:
      case 3:
      case 4:
      case 5:
      case 6:
      case 7:
      case 8:
      case 9:
        break;
      case 2:
      case 30:
        stop_after = true;
        break;
      case 17:
        if (d_ == Dialect::Siemens)
          stop_after = true;
        else
          ROTSYNC_TRY(unknown(ln, col, "unknown M code 'M17'"));
        break;
      case 126:
      case 127:
        if (d_ != Dialect::Heidenhain)
          ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown M code 'M{}'", mc / 10)));
        break;
      case 128:
      case 129:
        if (d_ != Dialect::Heidenhain) {
          ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown M code 'M{}'", mc / 10)));
        } else if (mc == 1280) {
          if (started_ && !tcp_) {
            tip_ = kinematics::forward_tip(m_,
                                           Axes5{{lin_.x(), lin_.y(), lin_.z(), rot_[0], rot_[1]}});
          }
          tcp_ = true;
        } else {
          if (tcp_) lin_ = kinematics::linear_for(m_, tip_, rot_[0], rot_[1]);
          tcp_ = false;
        }
        break;
      case 97:
      case 98:
      case 99:
        ROTSYNC_TRY(refuse(ln, col, fmt::format("M{} (subprogram call or return)", mc / 10)));
        break;
      case 428:
      case 429:
        // LinuxCNC switchable kinematics (remapped M codes of the xyz[ab]c-trt configs):
        // M428 the machine's kinematics (TCP: programmed coordinates are the tool tip),
        // M429 identity kinematics (programmed coordinates are the machine axes).
        if (d_ != Dialect::Linuxcnc) {
          ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown M code 'M{}'", mc / 10)));
        } else if (mc == 4280) {
          if (started_ && !tcp_) {
            tip_ = kinematics::forward_tip(m_,
                                           Axes5{{lin_.x(), lin_.y(), lin_.z(), rot_[0], rot_[1]}});
          }
          tcp_ = true;
        } else {
          if (tcp_) lin_ = kinematics::linear_for(m_, tip_, rot_[0], rot_[1]);
          tcp_ = false;
        }
        break;
      default:
        ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown M code 'M{}'", mc / 10)));
    }
  }
  // 3. Dwell.
  if (dwell || b.dwell_s) {
    double s = 0.0;
    if (b.dwell_s) {
      s = *b.dwell_s;
    } else if (d_ == Dialect::Siemens) {
      if (!b.has('F')) return error(ln, motion_col, "G4 needs F<seconds> in Siemens");
      s = b.get('F');
    } else if (d_ == Dialect::Linuxcnc) {
      if (!b.has('P')) return error(ln, motion_col, "G4 needs P<seconds>");
      s = b.get('P');
    } else if (b.has('X')) {
      s = b.get('X');
    } else if (b.has('P')) {
      s = b.get('P') / 1000.0;  // Fanuc: P in ms
    } else {
      return error(ln, motion_col, "G4 needs X<seconds> or P<milliseconds>");
    }
    if (!(s >= 0.0) || !std::isfinite(s)) return error(ln, motion_col, "G4: dwell must be >= 0 s");
    if (pts_.empty()) {
      pending_dwell_ += s;
    } else {
      pts_.back().dwell_s += s;
      pts_.back().exact_stop = true;
    }
    if (motion >= 0) return error(ln, motion_col, "G4 and a motion code in one block");
    if (stop_after) stopped_ = true;
    return {};
  }
  // 4. Feed (not in a Siemens G4 block: handled above).
  if (b.has('F')) {
    const double f = b.get('F');
    if (!(f > 0.0)) return error(ln, b.column('F'), fmt::format("F must be > 0 (got {})", f));
    feed_mm_min_ = f;
  }
  // 5. Motion.
  if (b.rapid_once) {
    motion = 0;
  } else if (b.arc_block || b.radius_arc) {
    motion = b.arc_dir ? b.arc_dir : (motion_ >= 2 ? motion_ : 2);
    if (!b.arc_dir && motion_ < 2) return error(ln, b.first_col, "circle block needs DR- or DR+");
  } else if (d_ == Dialect::Heidenhain && !b.set_centre &&
             (b.vec_mask ||
              (b.mask & ((1u << ('X' - 'A')) | (1u << ('Y' - 'A')) | (1u << ('Z' - 'A')) |
                         (1u << ('A' - 'A')) | (1u << ('B' - 'A')) | (1u << ('C' - 'A')))))) {
    motion = 1;
  }
  if (motion >= 0 && d_ != Dialect::Heidenhain) {
    motion_ = motion;
    motion_line_ = ln;
  }
  if (b.set_centre) {
    Vec3 c = hh_centre_.value_or(Vec3::Zero());
    const auto p = programmed();
    for (int a = 0; a < 2; ++a) {
      const char L = a == 0 ? 'X' : 'Y';
      if (b.has(L)) {
        const double v = b.get(L) * (inch_ ? k_mm_per_inch : 1.0);
        c[a] = (b.incr >> (L - 'A')) & 1u ? p[static_cast<std::size_t>(a)] + v : v;
      } else if (!hh_centre_) {
        c[a] = p[static_cast<std::size_t>(a)];
      }
    }
    hh_centre_ = c;
    return {};
  }
  const std::uint32_t axis_mask = (1u << ('X' - 'A')) | (1u << ('Y' - 'A')) | (1u << ('Z' - 'A')) |
                                  (1u << ('A' - 'A')) | (1u << ('B' - 'A')) | (1u << ('C' - 'A'));
  const bool has_axes = (b.mask & axis_mask) != 0 || b.vec_mask != 0;
  const bool has_ijk = b.has('I') || b.has('J') || b.has('K');
  const int mo = d_ == Dialect::Heidenhain ? (motion >= 0 ? motion : -1) : motion_;
  if (has_axes || (has_ijk && mo >= 0) || b.arc_block) {
    if (mo < 0) return error(ln, b.first_col, "axis words without a motion");
    if ((mo == 2 || mo == 3) && b.has('P') && b.get('P') != 1.0) {
      // RS274NGC: P full turns of a helix (or circle) before the end point.
      ROTSYNC_TRY(refuse(ln, b.column('P'), fmt::format("an arc of P{:g} turns", b.get('P'))));
    }
    ROTSYNC_TRY(move(b, mo, motion_col));
    if (one_shot_stop || exact_stop_mode_) pts_.back().exact_stop = true;
  }
  if (stop_after || b.end) stopped_ = true;
  return {};
}

Result<void> Reader::move(const Block& b, int mo, int motion_col) {
  const int ln = b.line;
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  const std::array<double, 5> p0 = programmed();
  std::array<double, 5> p1 = p0;
  static constexpr char k_lin[3] = {'X', 'Y', 'Z'};
  for (int a = 0; a < 3; ++a) {
    const char L = k_lin[a];
    if (!b.has(L)) continue;
    const double v = b.get(L) * unit;
    const bool inc = !absolute_ || ((b.incr >> (L - 'A')) & 1u);
    p1[static_cast<std::size_t>(a)] = inc ? p0[static_cast<std::size_t>(a)] + v : v;
  }
  for (char L : {'A', 'B', 'C'}) {
    if (!b.has(L)) continue;
    const int idx = m_.rotary_index(L);
    if (idx < 0) {
      return error(ln, b.column(L),
                   fmt::format("word '{}': machine '{}' has no {} axis (its rotary axes are {} and "
                               "{}; choose the machine with --machine)",
                               L, m_.name, L, m_.rotary[0].name, m_.rotary[1].name));
    }
    const double v = rotary_to_rad(idx, b.get(L));
    const bool inc = !absolute_ || ((b.incr >> (L - 'A')) & 1u);
    p1[static_cast<std::size_t>(3 + idx)] = inc ? p0[static_cast<std::size_t>(3 + idx)] + v : v;
  }
  // Tool vector (Fanuc G43.5 I J K, Siemens A3= B3= C3=, Heidenhain LN TX TY TZ): the
  // orientation at the block's end; the rotary angles follow by IK. Components left out
  // are 0 (Fanuc, Siemens; Heidenhain writes all three).
  const bool fanuc_vec = tcp_ && tcp_vector_ && mo <= 1 && (b.has('I') || b.has('J') || b.has('K'));
  if (b.vec_mask) {
    const char* what = d_ == Dialect::Siemens ? "A3= B3= C3=" : "TX TY TZ";
    if (!tcp_) {
      return error(ln, b.vec_col,
                   fmt::format("tool vector {} needs tool center point control ({})", what,
                               d_ == Dialect::Siemens ? "TRAORI" : "FUNCTION TCPM or M128"));
    }
    if (mo >= 2) return error(ln, b.vec_col, fmt::format("tool vector {} in a circle block is not supported", what));
  }
  if (fanuc_vec || b.vec_mask) {
    const Vec3 v = b.vec_mask ? Vec3(b.vec[0], b.vec[1], b.vec[2])
                              : Vec3(b.has('I') ? b.get('I') : 0.0, b.has('J') ? b.get('J') : 0.0,
                                     b.has('K') ? b.get('K') : 0.0);
    const int col = b.vec_mask     ? b.vec_col
                    : b.has('I') ? b.column('I')
                    : b.has('J') ? b.column('J')
                                 : b.column('K');
    const char* what = b.vec_mask ? (d_ == Dialect::Siemens ? "A3= B3= C3=" : "TX TY TZ") : "I J K";
    if (v.norm() < 1e-9) return error(ln, col, fmt::format("tool vector {} must not be zero", what));
    Axes5 prev;
    prev.v = {0.0, 0.0, 0.0, rot_[0], rot_[1]};
    auto ik = kinematics::inverse(m_, Pose{Vec3::Zero(), v.normalized()}, prev, opt_.ik);
    if (!ik) {
      return fail(ErrorCode::NoSolution,
                  fmt::format("tool vector ({}, {}, {}) is not reachable on machine '{}'", v.x(),
                              v.y(), v.z(), m_.name),
                  SourcePos{file_, ln, col});
    }
    p1[3] = (*ik)[3];
    p1[4] = (*ik)[4];
  }
  // Arc centre.
  std::optional<Vec3> centre;
  double turns = 0.0;
  if (mo >= 2) {
    // Plane axes (u, v) and normal w, right-handed: G17 (X,Y,Z), G18 (Z,X,Y), G19 (Y,Z,X).
    const int u = plane_ == 17 ? 0 : plane_ == 18 ? 2 : 1;
    const int v = plane_ == 17 ? 1 : plane_ == 18 ? 0 : 2;
    static constexpr char k_off[3] = {'I', 'J', 'K'};
    Vec3 c;
    if (d_ == Dialect::Heidenhain) {
      if (b.radius_arc) {
        if (!b.has('R')) return error(ln, b.first_col, "CR block needs R");
      } else if (!hh_centre_) {
        return error(ln, b.first_col, "circle block C without a centre: program CC first");
      }
      if (!b.radius_arc) {
        c = Vec3(p0[0], p0[1], p0[2]);
        c[0] = (*hh_centre_)[0];
        c[1] = (*hh_centre_)[1];
        centre = c;
      }
    }
    if (!centre) {
      if (b.has('R')) {
        // Radius format: centre on the perpendicular bisector; R < 0 takes the long way.
        const double r = b.get('R') * unit;
        const double du = p1[static_cast<std::size_t>(u)] - p0[static_cast<std::size_t>(u)];
        const double dv = p1[static_cast<std::size_t>(v)] - p0[static_cast<std::size_t>(v)];
        const double d = std::hypot(du, dv);
        if (d < 1e-12)
          return error(ln, b.column('R'), "R arc with the end point equal to the start");
        if (std::abs(r) < d / 2 - 1e-6) {
          return error(ln, b.column('R'),
                       fmt::format("arc radius R{} is shorter than half the chord {:.6f} mm",
                                   b.get('R'), d / 2));
        }
        const double h = std::sqrt(std::max(0.0, r * r - d * d / 4));
        // Left of the chord for CCW short arcs.
        double s = (mo == 3) == (r > 0) ? 1.0 : -1.0;
        c = Vec3(p0[0], p0[1], p0[2]);
        c[u] = p0[static_cast<std::size_t>(u)] + du / 2 - s * h * dv / d;
        c[v] = p0[static_cast<std::size_t>(v)] + dv / 2 + s * h * du / d;
      } else {
        const bool abs_c = arc_abs_;
        c = Vec3(p0[0], p0[1], p0[2]);
        bool any = false;
        for (int a : {u, v}) {
          const char L = k_off[a];
          if (b.has(L)) {
            any = true;
            c[a] = (abs_c ? 0.0 : p0[static_cast<std::size_t>(a)]) + b.get(L) * unit;
          }
        }
        if (!any) {
          return error(
              ln, motion_col,
              fmt::format("arc G{} needs the centre ({}, {}) or R", mo, k_off[u], k_off[v]));
        }
      }
      centre = c;
    }
    // End point on the circle.
    const double r0 = std::hypot(p0[static_cast<std::size_t>(u)] - (*centre)[u],
                                 p0[static_cast<std::size_t>(v)] - (*centre)[v]);
    const double r1 = std::hypot(p1[static_cast<std::size_t>(u)] - (*centre)[u],
                                 p1[static_cast<std::size_t>(v)] - (*centre)[v]);
    if (std::abs(r0 - r1) > std::max(0.002, 1e-4 * r0)) {
      return error(ln, motion_col,
                   fmt::format("arc end point is not on the circle: start radius {:.6f} mm, end "
                               "radius {:.6f} mm",
                               r0, r1));
    }
    if (r0 < 1e-9) return error(ln, motion_col, "arc radius is zero");
    const bool full =
        std::abs(p1[static_cast<std::size_t>(u)] - p0[static_cast<std::size_t>(u)]) < 1e-9 &&
        std::abs(p1[static_cast<std::size_t>(v)] - p0[static_cast<std::size_t>(v)]) < 1e-9;
    turns = full ? 1.0 : 0.0;
    // Plane indices stored in the centre's unused component are recomputed in emit.
  }
  return emit(b, p1, mo, centre, mo, turns, motion_col);
}

Result<void> Reader::emit(const Block& b, const std::array<double, 5>& p1, int mo,
                          const std::optional<Vec3>& centre, int /*arc_dir*/, double turns,
                          int col) {
  const int ln = b.line;
  const std::array<double, 5> p0 = programmed();
  {
    // The block's end point must lie within the machine's travel (a control refuses it).
    Axes5 end_axes;
    const Vec3 lin = tcp_ ? kinematics::linear_for(m_, Vec3(p1[0], p1[1], p1[2]), p1[3], p1[4])
                          : Vec3(p1[0], p1[1], p1[2]);
    end_axes.v = {lin.x(), lin.y(), lin.z(), p1[3], p1[4]};
    const std::string v = kinematics::travel_violation(m_, end_axes);
    if (!v.empty()) {
      const char axis = v[0];
      const int where = axis >= 'A' && axis <= 'Z' && b.has(axis) ? b.column(axis) : col;
      return fail(ErrorCode::LimitExceeded,
                  fmt::format("the end point of this block puts axis {} on machine '{}'", v, m_.name),
                  SourcePos{file_, ln, where});
    }
  }
  ++prog_.motion_blocks;
  // First motion: its end point is where the simulation starts.
  if (!started_) {
    // A feed move needs a feed even when it is the first one (whose start is unknown).
    if (mo != 0 && !inverse_time_ && !(feed_mm_min_ > 0.0)) {
      return error(ln, col, "feed move without a feed: program F before or in this block");
    }
    if (mo != 0 && inverse_time_ && !b.has('F')) {
      return error(ln, col, "G93 (inverse time): every feed block needs its own F (1/min)");
    }
    if (mo != 0) {
      warn(ln, col,
           "the first motion block is not a rapid move: the simulation starts at its "
           "end point (the position before it is unknown)");
    }
    started_ = true;
    if (tcp_) {
      tip_ = Vec3(p1[0], p1[1], p1[2]);
      rot_ = {p1[3], p1[4]};
      lin_ = kinematics::linear_for(m_, tip_, rot_[0], rot_[1]);
    } else {
      lin_ = Vec3(p1[0], p1[1], p1[2]);
      rot_ = {p1[3], p1[4]};
      tip_ = kinematics::forward_tip(m_, Axes5{{p1[0], p1[1], p1[2], p1[3], p1[4]}});
    }
    push_point(tip_, rot_, 0.0, Motion::Feed, ln);
    pts_.back().dwell_s = pending_dwell_;
    if (pending_dwell_ > 0) pts_.back().exact_stop = true;
    return {};
  }
  // Sub-points in programmed coordinates, with their programmed XYZ length.
  const int u = plane_ == 17 ? 0 : plane_ == 18 ? 2 : 1;
  const int v = plane_ == 17 ? 1 : plane_ == 18 ? 0 : 2;
  const int w = 3 - u - v;
  int n = 1;
  double sweep = 0.0, radius = 0.0, lxyz = 0.0;
  if (centre) {
    const double a0 = std::atan2(p0[static_cast<std::size_t>(v)] - (*centre)[v],
                                 p0[static_cast<std::size_t>(u)] - (*centre)[u]);
    const double a1 = std::atan2(p1[static_cast<std::size_t>(v)] - (*centre)[v],
                                 p1[static_cast<std::size_t>(u)] - (*centre)[u]);
    radius = std::hypot(p0[static_cast<std::size_t>(u)] - (*centre)[u],
                        p0[static_cast<std::size_t>(v)] - (*centre)[v]);
    sweep = a1 - a0;
    if (mo == 3) {  // CCW: positive sweep
      while (sweep <= 1e-12) sweep += 2 * k_pi;
      if (turns == 0.0 && sweep > 2 * k_pi - 1e-12) sweep -= 2 * k_pi;
    } else {
      while (sweep >= -1e-12) sweep -= 2 * k_pi;
      if (turns == 0.0 && sweep < -2 * k_pi + 1e-12) sweep += 2 * k_pi;
    }
    const double tol = std::min(opt_.chord_tol_mm, 0.5 * radius);
    const double step = 2.0 * std::acos(1.0 - tol / radius);
    const double want = std::ceil(std::abs(sweep) / step);
    n = !(want <= 100000.0) ? 100000 : std::max(1, static_cast<int>(want));
    if (!(want <= 100000.0)) {
      warn(ln, col,
           fmt::format("arc of radius {:.3f} mm: linearised with 100000 chords, "
                       "coarser than the chord tolerance",
                       radius));
    }
    const double dw = p1[static_cast<std::size_t>(w)] - p0[static_cast<std::size_t>(w)];
    lxyz = std::hypot(std::abs(sweep) * radius, dw);
  } else {
    lxyz = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                     (p1[2] - p0[2]) * (p1[2] - p0[2]));
    if (!tcp_ && (p1[3] != p0[3] || p1[4] != p0[4])) {
      // Machine-axis interpolation: the tip path is curved; sample it within the tolerance.
      const double reach = std::max(tip_.norm(), Vec3(p1[0], p1[1], p1[2]).norm()) + lxyz +
                           std::abs(m_.tool_length_mm) + m_.rotary[0].centre.norm() +
                           m_.rotary[1].centre.norm() + 1.0;
      const double step = std::sqrt(8.0 * opt_.chord_tol_mm / reach);
      const double dr = std::max(std::abs(p1[3] - p0[3]), std::abs(p1[4] - p0[4]));
      const double want = std::ceil(dr / step);
      n = !(want <= 100000.0) ? 100000 : std::max(1, static_cast<int>(want));
    }
  }
  if (p1 == p0 && !centre) {
    --prog_.motion_blocks;  // no motion
    return {};
  }
  // Block duration, min.
  const bool rapid = mo == 0;
  double t_min = 0.0;
  const double lrot_deg =
      rad_to_deg(std::sqrt((p1[3] - p0[3]) * (p1[3] - p0[3]) + (p1[4] - p0[4]) * (p1[4] - p0[4])));
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  if (rapid) {
    t_min = (lxyz > 1e-12 ? lxyz : lrot_deg) / opt_.rapid_rate_mm_min;
  } else if (inverse_time_) {
    if (!b.has('F')) {
      return error(ln, col, "G93 (inverse time): every feed block needs its own F (1/min)");
    }
    t_min = 1.0 / b.get('F');
  } else {
    if (!(feed_mm_min_ > 0.0)) {
      return error(ln, col, "feed move without a feed: program F before or in this block");
    }
    t_min = (lxyz > 1e-12 ? lxyz : lrot_deg / unit) / (feed_mm_min_ * unit);
  }
  const double t_sub_s = 60.0 * t_min / n;
  // One rule for sizes: the points this block adds, counted before they are made.
  if (static_cast<double>(pts_.size()) + n > k_max_path_points) {
    return error(ln, col,
                 fmt::format("the program needs more than {:.3g} path points (this block adds "
                             "{}, linearised at a chord tolerance of {:g} mm): raise the chord "
                             "tolerance or split the program",
                             k_max_path_points, n, opt_.chord_tol_mm));
  }
  // Exact stop before a rapid (the control decelerates to a stop).
  if (rapid) pts_.back().exact_stop = true;
  const Motion motion = rapid ? Motion::Rapid : Motion::Feed;
  // The constant tip feed of a TCP block (exact, no division round-off).
  // (Arc chords are shorter than the arc: their feed follows from the arc's duration.)
  const bool constant_tip_feed =
      !inverse_time_ && lxyz > 1e-12 && !centre && (tcp_ || (p1[3] == p0[3] && p1[4] == p0[4]));
  const double tip_feed =
      mm_per_min_to_mm_per_s(rapid ? opt_.rapid_rate_mm_min : feed_mm_min_ * unit);
  for (int k = 1; k <= n; ++k) {
    std::array<double, 5> q;
    const double f = static_cast<double>(k) / n;
    if (k == n) {
      q = p1;
    } else {
      for (std::size_t i = 0; i < 5; ++i) q[i] = p0[i] + f * (p1[i] - p0[i]);
      if (centre) {
        const double a0 = std::atan2(p0[static_cast<std::size_t>(v)] - (*centre)[v],
                                     p0[static_cast<std::size_t>(u)] - (*centre)[u]);
        q[static_cast<std::size_t>(u)] = (*centre)[u] + radius * std::cos(a0 + f * sweep);
        q[static_cast<std::size_t>(v)] = (*centre)[v] + radius * std::sin(a0 + f * sweep);
      }
    }
    Vec3 tip;
    if (tcp_) {
      tip = Vec3(q[0], q[1], q[2]);
    } else {
      tip = kinematics::forward_tip(m_, Axes5{{q[0], q[1], q[2], q[3], q[4]}});
    }
    const double len = (tip - pts_.back().tip).norm();
    double feed = constant_tip_feed ? tip_feed : len / t_sub_s;
    if (!(feed > 0.0) || !std::isfinite(feed)) {
      feed = tip_feed > 0.0 ? tip_feed : 1.0;  // a zero-length segment: takes no time
      if (!zero_time_warned_ && t_sub_s > 0.0) {
        zero_time_warned_ = true;
        warn(ln, col,
             "the tool tip does not move in this block: the simulation, timed by the "
             "tool-tip path length, runs it (and any like it) in no time");
      }
    }
    push_point(tip, {q[3], q[4]}, feed, motion, ln);
  }
  if (rapid) pts_.back().exact_stop = true;
  // New state.
  rot_ = {p1[3], p1[4]};
  if (tcp_) {
    tip_ = Vec3(p1[0], p1[1], p1[2]);
  } else {
    lin_ = Vec3(p1[0], p1[1], p1[2]);
    tip_ = pts_.back().tip;
  }
  return {};
}

Result<Program> Reader::run() {
  if (!(opt_.rapid_rate_mm_min >= 1.0 && opt_.rapid_rate_mm_min <= 1e6)) {
    return fail_field(ErrorCode::InvalidArgument, "rapid_rate_mm_min",
                      fmt::format("rapid_rate_mm_min must be in [1, 1e6] mm/min (got {})",
                                  opt_.rapid_rate_mm_min));
  }
  if (!(opt_.chord_tol_mm >= 1e-6 && opt_.chord_tol_mm <= 1.0)) {
    return fail_field(ErrorCode::InvalidArgument, "chord_tol_mm",
                      fmt::format("chord_tol_mm must be in [1e-06, 1] mm (got {})",
                                  opt_.chord_tol_mm));
  }
  ROTSYNC_TRY(kinematics::validate(m_));
  d_ = opt_.dialect == Dialect::Auto ? detect_dialect(text_, file_) : opt_.dialect;
  prog_.dialect = d_;
  for (int i = 0; i < 2; ++i) sign_[static_cast<std::size_t>(i)] = rotary_word_sign(d_, m_, i);
  tcp_ = d_ == Dialect::Linuxcnc;  // xyzbc-trt-kins: world coordinates always
  pts_.reserve(text_.size() / 48 + 16);
#ifdef __linux__
  // Large programs: ask for transparent huge pages for the points (fewer page faults, a
  // quarter of the reading time at 10^6 blocks). Only a hint.
  {
    const std::size_t bytes = pts_.capacity() * sizeof(PathPoint);
    constexpr std::size_t k_huge = std::size_t{2} << 20;
    if (bytes >= 4 * k_huge) {
      const auto begin = reinterpret_cast<std::uintptr_t>(pts_.data());
      const std::uintptr_t lo = (begin + k_huge - 1) & ~(k_huge - 1);
      const std::uintptr_t hi = (begin + bytes) & ~(k_huge - 1);
      if (hi > lo) ::madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
    }
  }
#endif
  Block b;
  const char* p = text_.data();
  const char* const end = p + text_.size();
  int ln = 0;
  while (p < end && !stopped_) {
    const char* nl =
        static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char* le = nl ? nl : end;
    ++ln;
    std::string_view line(p, static_cast<std::size_t>(le - p));
    p = nl ? nl + 1 : end;
    b.clear(ln);
    Result<bool> got =
        d_ == Dialect::Heidenhain ? parse_heidenhain(line, ln, b) : parse_iso(line, ln, b);
    if (!got) return Unexpected{got.error()};
    if (!*got) continue;
    ROTSYNC_TRY(execute(b));
  }
  // Count the remaining lines (after M2/M30).
  while (p < end) {
    const char* nl =
        static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    ++ln;
    p = nl ? nl + 1 : end;
  }
  prog_.lines = static_cast<std::size_t>(ln);
  if (pts_.size() < 2) {
    return fail(ErrorCode::Parse,
                fmt::format("the program has {}: a simulation needs at least two positions",
                            text_.empty() ? "no text (empty file)"
                            : pts_.empty() ? "no motion" : "only one position"),
                SourcePos{file_, std::max(ln, 1), 0});
  }
  auto path = make_path(std::move(pts_));
  if (!path) return Unexpected{path.error()};
  prog_.path = std::move(*path);
  return std::move(prog_);
}

}  // namespace

Result<Program> read_program(std::string_view text, const std::string& file_name,
                             const ReadOptions& opt) {
  Reader r(text, file_name, opt);
  return r.run();
}

Result<Program> read_program_file(const std::filesystem::path& file, const ReadOptions& opt) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return fail(ErrorCode::Io, fmt::format("cannot read '{}'", file.string()));
  std::string text;
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) return fail(ErrorCode::Io, fmt::format("cannot read '{}'", file.string()));
  text.resize(static_cast<std::size_t>(size));
  in.seekg(0);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  if (!in) return fail(ErrorCode::Io, fmt::format("cannot read '{}'", file.string()));
  return read_program(text, file.string(), opt);
}

}  // namespace rotsync::nc
