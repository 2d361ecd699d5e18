#pragma once
/// \file reader_impl.hpp
/// Internal to the NC reader (not installed). The reader is three parts over one state:
/// - lexers, one per syntax family: ISO words (Fanuc, Siemens, LinuxCNC; lex_iso.cpp) and
///   Heidenhain conversational blocks (lex_heidenhain.cpp), turning a line into a Block;
/// - the interpreter (interpreter.cpp): the tables of G and M codes (modal group, dialects,
///   meaning) and the modal state they change;
/// - the motion builder (motion.cpp): end points, arcs, tool vectors, path points.
/// reader.cpp runs them line by line and collects the errors of a program.

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "expr.hpp"
#include "rotsync/kinematics/prepared.hpp"
#include "rotsync/nc/reader.hpp"

namespace rotsync::nc::detail {

/// The motion modes of group 1 (G0, G1, G2, G3, Siemens CIP), in that order.
enum class MotionMode : std::uint8_t { Rapid, Linear, ArcCw, ArcCcw, Cip };
/// The plane of arcs (G17, G18, G19): normal Z, Y, X.
enum class Plane : std::uint8_t { XY, ZX, YZ };

/// "G2" for ArcCw and so on.
[[nodiscard]] inline const char* g_word(MotionMode m) {
  constexpr const char* k_names[] = {"G0", "G1", "G2", "G3", "CIP"};
  return k_names[static_cast<int>(m)];
}
[[nodiscard]] inline bool is_arc(MotionMode m) {
  return m == MotionMode::ArcCw || m == MotionMode::ArcCcw;
}

constexpr double k_mm_per_inch = 25.4;
constexpr double k_nan = std::numeric_limits<double>::quiet_NaN();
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
  bool rapid_once = false;            ///< Heidenhain FMAX
  bool arc_block = false;             ///< Heidenhain C block (arc about CC)
  std::optional<MotionMode> arc_dir;  ///< Heidenhain DR- (clockwise), DR+ (counter-clockwise)
  bool radius_arc = false;            ///< Heidenhain CR block
  bool set_centre = false;            ///< Heidenhain CC block
  std::optional<double> dwell_s;      ///< Heidenhain cycle 9
  bool end = false;                   ///< END PGM
  int tcp_col = 0;
  int first_col = 1;  ///< column of the block's first word
  /// Tool vector words: Siemens A3= B3= C3=, Heidenhain TX TY TZ (bit i = component i).
  std::array<double, 3> vec{};
  unsigned vec_mask = 0;
  int vec_col = 0;        ///< column of the first vector word
  bool ln_block = false;  ///< Heidenhain LN block
  /// Path-changing geometry words (read by machine_moves.cpp, arcs.cpp, frames.cpp).
  struct Geometry {
    int supa_col = 0;          ///< Siemens SUPA (machine coordinates), its column
    std::optional<double> cr;  ///< Siemens CR= (arc radius, < 0 the larger arc)
    int cr_col = 0;
    int cip_col = 0;             ///< Siemens CIP (circle through an intermediate point)
    std::array<double, 3> ip{};  ///< Siemens I1= J1= K1= (bit i of ip_mask = component i)
    unsigned ip_mask = 0;
    int ip_col = 0;
    int plane_col = 0;  ///< Heidenhain PLANE SPATIAL / RESET
    bool plane_reset = false;
    std::array<double, 3> plane_deg{};  ///< SPA SPB SPC
    char plane_how = 0;                 ///< 'M' MOVE, 'T' TURN, 'S' STAY
    char plane_seq = 0;                 ///< '+' SEQ+, '-' SEQ-, 0 none
    std::optional<double> plane_feed;   ///< F of the positioning (none: FMAX)
    double plane_mb = 0.0;              ///< MB: retraction along the tool axis first (mm)
    double plane_dist = 0.0;            ///< MOVE DIST: centre of rotation above the tip (mm)
    int cycle800_col = 0;               ///< Siemens CYCLE800 (its arguments: Reader::c800_)
    std::optional<double> m140_mb;      ///< Heidenhain M140 MB n (mm; +inf: MB MAX)
    std::optional<double> m140_feed;    ///< its F (none: FMAX)
  } geo;

  void clear(int ln) {
    line = ln;
    n_number = -1;
    first_col = 1;
    mask = incr = 0;
    ng = nm = 0;
    tcp_on = tcp_off = tcp_vector = rapid_once = arc_block = radius_arc = set_centre = end = false;
    arc_dir.reset();
    dwell_s.reset();
    tcp_col = 0;
    vec = {};
    vec_mask = 0;
    vec_col = 0;
    ln_block = false;
    geo = {};
  }
  [[nodiscard]] bool has(char c) const { return (mask >> (c - 'A')) & 1u; }
  [[nodiscard]] double get(char c) const { return val[static_cast<std::size_t>(c - 'A')]; }
  [[nodiscard]] int column(char c) const { return col[static_cast<std::size_t>(c - 'A')]; }
};

/// Fast decimal number: [+-] digits [. digits]; exact (correctly rounded) for up to 15
/// significant digits, else std::from_chars. Returns the end, or nullptr if no number.
/// `Terminated`: the byte at `end` is readable and neither a digit, a sign nor a point (a line
/// end after the line), so the loops need not test for the end.
template <bool Terminated = false>
[[gnu::always_inline]] inline const char* parse_num(const char* p, const char* end, double& out) {
  const char* s = p;
  bool neg = false;
  const auto more = [&](const char* q) { return Terminated || q < end; };
  if (more(p) && (*p == '+' || *p == '-')) neg = *p++ == '-';
  const auto digit = [](char c) { return static_cast<unsigned>(c - '0') < 10u; };
  std::uint64_t mant = 0;  // wraps beyond 19 digits: then from_chars (more than 15 count)
  const char* const int_begin = p;
  while (more(p) && digit(*p)) mant = mant * 10 + static_cast<unsigned>(*p++ - '0');
  const char* const int_end = p;
  const char* frac_begin = p;
  if (more(p) && *p == '.') {
    frac_begin = ++p;
    while (more(p) && digit(*p)) mant = mant * 10 + static_cast<unsigned>(*p++ - '0');
  }
  const auto frac = static_cast<std::size_t>(p - frac_begin);
  const auto n_digits = static_cast<std::size_t>(int_end - int_begin) + frac;
  if (n_digits == 0) return nullptr;
  // Significant digits: from the first nonzero one (counted only when there may be more
  // than 15).
  std::size_t significant = n_digits;
  if (n_digits > 15) {
    significant = 0;
    bool seen = false;
    for (const char* q = int_begin; q < p; ++q) {
      if (*q == '.') continue;
      seen = seen || *q != '0';
      significant += seen;
    }
  }
  if (significant <= 15 && frac <= 22) {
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
/// Largest block number (N word, Heidenhain block number): an int.
constexpr double k_max_block_number = 2147483647.0;

/// A character for a message: printable as is, else as \xNN (binary data).
inline std::string printable(char c) {
  const auto u = static_cast<unsigned char>(c);
  if (u >= 0x20 && u < 0x7f) return std::string(1, c);
  return fmt::format("\\x{:02X}", static_cast<unsigned>(u));
}

inline bool is_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
inline char up(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 32) : c; }

/// An arc (or helix) in programmed coordinates: centre C (at the start's height), unit e1
/// from C towards the start, e2 = n × e1 in the circle's plane, n its normal; the point at
/// fraction f is C + r (cos(f·sweep) e1 + sin(f·sweep) e2) + f·rise·n (sweep > 0 turns
/// counter-clockwise about n). Plane arcs have n = the plane's normal axis.
struct ArcGeom {
  Vec3 centre = Vec3::Zero();
  Vec3 e1 = Vec3::UnitX(), e2 = Vec3::UnitY(), n = Vec3::UnitZ();
  double radius = 0.0;
  double sweep = 0.0;  ///< rad, signed
  double rise = 0.0;   ///< mm along n (helix)
  [[nodiscard]] Vec3 at(double f) const {
    const double a = f * sweep;
    return centre + radius * (std::cos(a) * e1 + std::sin(a) * e2) + f * rise * n;
  }
};

/// The arc of a G2/G3 block from `p0` to `p1` (programmed XYZ) about `centre` in the plane
/// of `axes` (u, v, normal w): `full` when the end equals the start in the plane (a full
/// circle), plus `extra_turns` full turns (LinuxCNC P).
[[nodiscard]] ArcGeom plane_arc(const Vec3& p0, const Vec3& p1, const Vec3& centre,
                                const std::array<int, 3>& axes, MotionMode mo, bool full,
                                int extra_turns);

/// A tilted working plane: programmed X Y Z are q in it, the WCS point origin + rot·q.
struct Frame {
  Mat3 rot = Mat3::Identity();
  Vec3 origin = Vec3::Zero();
};

/// The arguments of a Siemens CYCLE800 call (cycle800.cpp), in the cycle's order: _FR _TC
/// _ST _MODE _X0 _Y0 _Z0 _A _B _C _X1 _Y1 _Z1 _DIR _FR_I _DMODE _AMODE.
struct Cycle800Args {
  static constexpr std::size_t k_max = 17;
  std::size_t count = 0;            ///< arguments written (0: the reset form)
  std::array<double, k_max> v{};    ///< numeric values (not for _TC)
  std::array<bool, k_max> given{};  ///< written and not empty
  std::array<int, k_max> col{};     ///< column of each argument
  std::string tc;                   ///< _TC, the swivel data record's name
};

/// The end of a bracketed argument list at `p` ('('), nested brackets and "strings"
/// skipped; nullptr if it is not closed before `e` (modes.cpp).
[[nodiscard]] const char* skip_arguments(const char* p, const char* e);

/// "G43.4" for code10 434.
[[nodiscard]] std::string g_name(int code10);

/// What a block does to the flow of the program (flow.cpp), beyond the next line.
enum class FlowKind : std::uint8_t {
  None,
  Call,       ///< Fanuc M98, Siemens L100 / a PROC name, LinuxCNC `o100 call`, CALL LBL
  Return,     ///< Fanuc M99, Siemens M17 / RET, LinuxCNC endsub / return, Heidenhain LBL 0
  SubDef,     ///< LinuxCNC `o100 sub` or Siemens PROC reached in the program's sequence
  Repeat,     ///< LinuxCNC `o100 repeat [n]`
  EndRepeat,  ///< LinuxCNC `o100 endrepeat`
};

/// The flow request of one block, set by the lexers and the interpreter.
struct Flow {
  FlowKind kind = FlowKind::None;
  std::string label;   ///< the label's key in the label index
  std::string shown;   ///< the label as a message shows it ("O1000", "LBL 1", "o100")
  double count = 1.0;  ///< runs of the body (Fanuc L, Siemens P, LinuxCNC repeat); REP repeats
  bool rep = false;    ///< Heidenhain REP given
  int col = 0;
  std::vector<double> args;  ///< LinuxCNC call arguments: #1, #2, ...
};

/// A subprogram call or a LinuxCNC repeat being executed.
struct CallFrame {
  FlowKind kind = FlowKind::Call;  ///< Call or Repeat
  std::string label;
  std::string shown;
  std::size_t start = 0;   ///< index of the body's first line
  std::size_t ret = 0;     ///< index of the line to go on with when done
  double remaining = 0.0;  ///< further runs of the body
  int call_line = 0;
  bool locals = false;  ///< LinuxCNC: #1..#30 and local names saved below
  std::vector<std::pair<int, std::optional<double>>> saved;
  std::unordered_map<std::string, double> saved_names;
};

/// A label defined in the program: its line index (0-based), and a second definition.
struct LabelDef {
  std::size_t line = 0;
  int duplicate_line = 0;  ///< 1-based line of a second definition, 0 if none
  bool has_args = false;   ///< Siemens PROC with formal parameters
};

/// Nesting of subprogram calls and repeats: deeper is an error (recursion).
constexpr std::size_t k_max_call_depth = 64;

/// A Heidenhain block being lexed: position `i` in `line`, its words before `end` (the
/// block without its comment).
struct HhCursor {
  std::string_view line;
  std::size_t i = 0;
  std::size_t end = 0;
  void skip();                   ///< past blanks
  std::string_view word_view();  ///< the next word, up to a blank or ';'
  std::string word();            ///< the same, as a string
};

/// The reader: lexes lines into Blocks and executes them on a modal machine state.
class Reader {
 public:
  Reader(std::string_view text, std::string file, const ReadOptions& opt)
      : text_(text), file_(std::move(file)), opt_(opt), m_(opt.machine) {
    for (std::size_t i = 0; i < 3; ++i) {
      travel_lo_[i] = m_.linear[i].min_mm;
      travel_hi_[i] = m_.linear[i].max_mm;
    }
    // The least distance from the origin to a linear axis' travel limit (mm; <= 0 where the
    // travel leaves out 0), and how far the linear axes may lie from the tool tip beyond its
    // own distance from the origin (twice each rotary axis' centre, the tool length): a tip
    // within the difference has its linear axes within the travel at any rotary angles.
    double lin_reach = 0.0;
    for (std::size_t i = 0; i < 2; ++i) {
      travel_lo_[3 + i] = m_.rotary[i].min_rad;
      travel_hi_[3 + i] = m_.rotary[i].max_rad;
      lin_reach += 2.0 * m_.rotary[i].centre.norm();
    }
    lin_reach += std::abs(m_.tool_length_mm);
    double travel_radius = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < 3; ++i) {
      travel_radius = std::min({travel_radius, -travel_lo_[i], travel_hi_[i]});
    }
    // |tip| + reach below the radius, with a margin for the rounding, as |tip|^2 below a
    // square (no square root per block); none where no tip is within it.
    const double inner = (travel_radius - 1e-9) / (1.0 + 1e-9) - lin_reach;
    inner_tip_r2_ = inner > 0.0 ? inner * inner : -1.0;
    for (char L : {'A', 'B', 'C'}) {
      rotary_of_[static_cast<std::size_t>(L - 'A')] = m_.rotary_index(L);
    }
  }

  Result<Program> run();

 private:
  // --- the driver (reader.cpp)
  /// The options within their ranges and the machine valid.
  [[nodiscard]] Result<void> check_options() const;
  /// The program's lines into `lines_`.
  void split_lines();
  /// Storage for the path points, from the number of lines.
  void reserve_points();
  /// Every line in the program's order (calls, repeats): the located errors, in order.
  std::vector<Error> read_lines();
  /// Lex and execute the line at `pc` into `b`.
  Result<void> read_line(std::size_t pc, Block& b);
  /// `err` of the line before `pc` into `errors` (once per place, with the call it is in);
  /// false when reading stops there.
  bool record_error(std::vector<Error>& errors, const Error& err, std::size_t pc);

  // --- diagnostics
  Unexpected error(int line, int col, std::string msg) const {
    return fail(ErrorCode::Parse, std::move(msg), SourcePos{file_, line, col});
  }
  /// An unknown code: an error, or with `lenient` a warning (returns true = go on).
  Result<void> unknown(int line, int col, std::string msg) {
    if (!opt_.lenient) return error(line, col, std::move(msg) + " (lenient reading ignores it)");
    warn(line, col, std::move(msg) + ": ignored");
    return {};
  }
  /// A code that would change the path but is not read: an error even under `lenient`
  /// (ignoring it would simulate another path than the program's).
  Result<void> refuse(int line, int col, const std::string& what) const {
    return refusal(line, col, what);
  }
  [[nodiscard]] Unexpected refusal(int line, int col, const std::string& what) const {
    return error(
        line, col,
        what + " is not read; it changes the path, so it is an error even with lenient reading");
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

  // --- lexers (lex_iso.cpp, lex_heidenhain.cpp)
  Result<bool> parse_iso(std::string_view line, int ln, Block& b);
  /// What an ISO word was: a word of the block, the block number N (not a word: a block of
  /// it alone does nothing), or Siemens PROC (the rest of the line is not read).
  enum class WordKind : std::uint8_t { Word, Number, Stop };
  /// A word read and the text after it (nullptr: not this kind of word).
  struct IsoWord {
    WordKind kind;
    const char* end;
  };
  /// The ISO word of letter `L` whose text goes on at `p` (lex_iso.cpp): keywords, Siemens
  /// forms, expressions (X=R1+2, X#1, X[...]) and numbers.
  Result<IsoWord> iso_word(std::string_view line, const char* p, char L, int col, int ln, Block& b,
                           bool first_word);
  /// The common case of `word_value` without building a Result: N, or a word of a letter and
  /// a number within range, not yet in the block, into it (true, `kind` what it was); else
  /// false, nothing done.
  bool plain_word(Block& b, char L, double v, int col, WordKind& kind);
  /// Word `L` with the value `v` (text [num_begin, num_end)) into the block: O (a program
  /// number), N, or a word.
  Result<WordKind> word_value(Block& b, char L, double v, int col, bool first_word,
                              const char* num_begin, const char* num_end);
  /// Siemens R1=, L100, CR=, I1= J1= K1=, A3= B3= C3= (end nullptr: none of them).
  Result<IsoWord> siemens_word(std::string_view line, const char* p, char L, int col, int ln,
                               Block& b);
  /// A keyword (a letter followed by letters), its first letter before `p`.
  Result<IsoWord> iso_keyword(std::string_view line, const char* p, int col, int ln, Block& b);
  Result<bool> parse_heidenhain(std::string_view line, int ln, Block& b);
  /// A Heidenhain block other than L, LN, C, CC, CR: `kw` its first word (`up_kw` in upper
  /// case), the cursor after it (lex_heidenhain.cpp).
  Result<bool> hh_keyword_block(HhCursor& c, const std::string& kw, const std::string& up_kw,
                                int ln, Block& b);
  Result<bool> hh_function(const std::string& rest, int ln, Block& b);  ///< FUNCTION TCPM ...
  Result<bool> hh_cycle(const std::string& rest, int ln, Block& b);     ///< CYCL DEF ...
  /// `Q1 = expression` at `pos` of `block`, alone in the block.
  Result<bool> hh_assignment(std::string_view block, std::size_t pos, int ln);
  /// The words of an L, LN, C, CC or CR block.
  Result<void> hh_path_words(HhCursor& c, int ln, Block& b);
  /// One axis, feed, radius or M word `w` (upper case) of such a block.
  Result<void> hh_axis_word(const std::string& w, int col, int ln, Block& b);
  /// A block of M words, the first `kw` (M140 MB n|MAX [F]).
  Result<void> hh_m_words(HhCursor& c, const std::string& kw, int ln, Block& b);
  Result<void> add_word(Block& b, char letter, double v, int col, bool incremental = false);
  /// A Siemens keyword without '=' (`args` the text inside its brackets, if any; modes.cpp).
  Result<void> siemens_keyword(Block& b, std::string_view kw, std::string_view args, int col);
  /// A Siemens setting `kw=v` (ADIS, ADISPOS, CTOL, OTOL, SPOS; modes.cpp).
  Result<void> siemens_setting(Block& b, std::string_view kw, double v, int col);
  /// Siemens CYCLE832 with its arguments at `open` ('('): the end of the call (modes.cpp).
  Result<const char*> cycle832(std::string_view line, const char* open, int ln, int col);
  /// Heidenhain M140 MB n / MB MAX: retraction along the tool axis (modes.cpp).
  Result<void> heidenhain_m140(const Block& b, int col);
  /// Heidenhain TOOL CALL (`rest` after "TOOL", upper case): its F is the feed (modes.cpp).
  Result<void> heidenhain_tool_call(std::string_view rest, int ln, int kcol);

  // --- path control and modes (modes.cpp)
  /// An exact-stop (`exact_stop`) or continuous-path G code `g` (code10) of the block.
  void path_control(const Block& b, int g, int col, bool exact_stop);
  /// Siemens G601 (`which` 1), G602, G603: the exact stop's criterion.
  void exact_stop_window(int line, int col, int which);
  /// Fanuc G5 / G5.1 / G8 with their P Q R words.
  void look_ahead_mode(const Block& b, int g, int col);
  /// Heidenhain CYCL DEF 32.x (`r` after "CYCL", upper case).
  void heidenhain_tolerance(const std::string& r, int ln, int kcol);
  /// The Siemens tolerance of the G64x in force (ADIS for G641, CTOL/OTOL for G642..G645).
  void update_blend();
  /// CYCLE832's continuous-path mode: the Siemens G64x `g` (code10) in force, exact stop
  /// off, recorded in the modes as `note`.
  void cycle832_blend(int g, int ln, int col, std::string note);
  /// A tool selected (`shown` as written): named in the modes.
  void tool_note(int line, int col, const std::string& shown) {
    mode(line, col, shown + ": tool change (rotsync uses the machine file's tool)");
  }
  /// A feed move ends at `line`: the tolerance in force is the program's for it.
  void note_feed_move(int line);
  /// Program::tolerance_mm and rotary_tolerance_rad from the feed moves' tolerances.
  void finish_modes();
  /// A tool-vector component word (Siemens A3=, Heidenhain TX, ...); `component` 0..2.
  Result<void> add_vector_word(Block& b, int component, double v, int col, const std::string& name);

  // --- parameters and flow (params.cpp, flow.cpp)
  [[nodiscard]] ExprStyle expr_style() const {
    return d_ == Dialect::Siemens      ? ExprStyle::Siemens
           : d_ == Dialect::Heidenhain ? ExprStyle::Heidenhain
                                       : ExprStyle::Iso;
  }
  /// The expression (or, with `operand_only`, the one operand) at `pos` of `line`; a located
  /// error (column from `pos`) when it is not defined or not finite.
  Result<double> value(std::string_view line, std::size_t& pos, int ln, bool operand_only);
  /// `ref = expression` at `pos` (after the reference): set at once, or (LinuxCNC) queued
  /// and set after the line is read.
  Result<void> assignment(std::string_view line, std::size_t& pos, int ln, int col,
                          const ParamRef& ref);
  /// The parameters the line set, in order (LinuxCNC: the values read on a line are those
  /// before it).
  void apply_assignments();
  Result<bool> parse_oword(std::string_view line, std::size_t pos, int ln, Block& b);
  Result<bool> heidenhain_flow(std::string_view line, std::size_t pos, const std::string& kw,
                               int ln, int kcol);
  /// The label index of the program, built at the first call.
  const std::unordered_map<std::string, LabelDef>& labels();
  Result<void> control(std::size_t& pc, const Block& b);
  Result<void> call(std::size_t& pc, const Block& b);
  Result<void> ret(std::size_t& pc);
  /// LinuxCNC: index of the line `o<label> <kw>` after `from`, if any.
  std::optional<std::size_t> find_oword(const std::string& label, std::string_view kw,
                                        std::size_t from);

  // --- interpreter (interpreter.cpp)
  Result<void> execute(const Block& b);
  /// What a block's G and M codes ask for beyond the modal state they set.
  struct BlockCodes {
    std::optional<MotionMode> motion;  ///< a motion code of the block
    int motion_col = 1, motion_code = -1;
    bool dwell = false, one_shot_stop = false;        ///< G4, G9
    int machine_col = 0, ref_col = 0, ref_which = 0;  ///< G53/SUPA, G28/G30
    int plane_col = 0, tool_axis_col = 0;             ///< G68.2, G53.1
    bool stop_after = false;                          ///< M2, M30
    int datum_col = 0, datum_which = 0;               ///< Heidenhain M91 / M92
    int retract_col = 0;                              ///< Heidenhain M140
  };
  Result<void> g_codes(const Block& b, BlockCodes& c);
  Result<void> m_codes(const Block& b, BlockCodes& c);
  /// G4 (Heidenhain cycle 9): the dwell on the last point.
  Result<void> dwell(const Block& b, const BlockCodes& c);
  /// The block's motion mode (Heidenhain: from its block type; CIP).
  Result<void> block_motion(const Block& b, BlockCodes& c);
  /// A move of its own (tilted planes, M140, M91/M92, G53, G28/G30) or a Heidenhain CC:
  /// true when the block was one.
  Result<bool> special_move(const Block& b, const BlockCodes& c);
  /// Tool center point control on (G43.4, TRAORI, M128, M428) and off.
  void tcp_on();
  void tcp_off();

  // --- path-changing geometry codes (machine_moves.cpp: G53/SUPA, G28/G30; arcs.cpp: CR=,
  // CIP, P turns)
  /// Machine axes now (mm, rad), whatever the tool-centre-point mode.
  [[nodiscard]] std::array<double, 5> machine_axes() const;
  /// A move to `target` in machine axes (mm, rad), tool centre point control suspended for it.
  Result<void> machine_axes_move(const Block& b, const std::array<double, 5>& target,
                                 MotionMode motion, int col);
  /// G53 (Fanuc, LinuxCNC, Siemens) or SUPA: the block's axis words in machine coordinates.
  Result<void> machine_coordinate_move(const Block& b, MotionMode motion, int col);
  /// G28 (`which` 0) or G30 (1): via the block's intermediate point to the reference point.
  Result<void> reference_return(const Block& b, int which, int col);
  /// Siemens CIP: the circle from `p0` through the block's intermediate point I1= J1= K1=
  /// to `p1` (programmed XYZ).
  Result<ArcGeom> cip_arc(const Block& b, const Vec3& p0, const Vec3& p1, int col) const;
  /// Siemens CR=, I1= J1= K1= at `at` (a letter): the word read into `b.geo` and the end of
  /// it, or nullptr when `at` starts no such word.
  Result<const char*> siemens_geometry_word(Block& b, const char* at, const char* end, int col);

  // --- tilted working planes (frames.cpp)
  [[nodiscard]] Vec3 to_wcs(const Vec3& q) const;    ///< programmed XYZ -> WCS
  [[nodiscard]] Vec3 from_wcs(const Vec3& p) const;  ///< WCS -> programmed XYZ
  /// The words of a Heidenhain PLANE block after "PLANE" (upper case) into `b.geo`.
  Result<void> parse_plane(std::string_view rest, int kcol, Block& b);
  /// Activate (f) or cancel (nullopt) a tilted plane.
  Result<void> set_frame(const Block& b, const std::optional<Frame>& f, int col);
  /// Rotary axes to the tool axis `axis` (WCS): `how` 'M' tip kept (MOVE), 'T' rotary axes
  /// only (TURN); `seq` '+'/'-' the sign of the tilting axis; at `feed` mm/min, else rapid.
  /// MOVE with `dist` ≠ 0: the point `dist` mm up the tool axis from the tip stays on the
  /// workpiece (Heidenhain DIST), the tip swinging about it in steps within the chord tolerance.
  Result<void> orient_rotary(const Block& b, const Vec3& axis, char how, char seq,
                             std::optional<double> feed, int col, double dist = 0.0);
  /// The rotary axes to `r` (rad) as `orient_rotary` moves them to its solution.
  Result<void> swivel_rotary(const Block& b, const std::array<double, 2>& r, char how,
                             std::optional<double> feed, int col, double dist = 0.0);
  Result<void> plane(const Block& b);                        ///< Heidenhain PLANE
  Result<void> tilted_plane_g68_2(const Block& b, int col);  ///< Fanuc G68.2
  Result<void> tool_axis_g53_1(const Block& b, int col);     ///< Fanuc G53.1
  /// Siemens CYCLE800: the arguments after "CYCLE800" at `at` ('(') into c800_; the end.
  Result<const char*> parse_cycle800(std::string_view line, const char* at, int ln, int col);
  Result<void> cycle800(const Block& b);  ///< Siemens CYCLE800
  /// CYCLE800's codes, checked (cycle800.cpp).
  struct Cycle800Codes {
    long fr = 0;                     ///< _FR: the retraction
    long st_plane = 0, st_tool = 0;  ///< _ST: additive plane; tool tip tracked (2)
    bool direct = false;             ///< _MODE 192
    std::array<int, 3> ax{};         ///< _MODE: the axes of _A, _B, _C (1 X, 2 Y, 3 Z)
    long dir = 0, dmode = 0;         ///< _DIR, _DMODE
    double fr_i = 0.0;               ///< _FR_I, mm
  };
  /// CYCLE800 argument `k` as a whole number (0 when left empty).
  Result<long> c800_code(const Block& b, std::size_t k) const;
  /// _FR (given as `fr`), _ST, _MODE, _DIR, _DMODE, _AMODE and _FR_I, checked.
  Result<Cycle800Codes> c800_modes(const Block& b, long fr) const;
  /// The direct mode's rotary axis positions _A, _B (rad), within their travel.
  Result<std::array<double, 2>> c800_direct_axes(const Block& b, const Cycle800Codes& c) const;
  /// Retraction along the tool axis by `mm` (> 0), rotary axes standing; at `feed` mm/min,
  /// else rapid.
  Result<void> retract_along_tool(const Block& b, double mm, std::optional<double> feed, int col);
  /// Heidenhain M91 (`which` 0: machine datum) and M92 (1: the machine file's second
  /// reference point as the M92 datum): the block's axis words in machine coordinates.
  Result<void> heidenhain_datum_move(const Block& b, int which, MotionMode motion, int col);

  // --- motion builder (motion.cpp)
  /// The rotary axis (0 = R1, 1 = R2) of word `L` (A, B, C), or the located error that the
  /// machine has none.
  Result<int> rotary_word(const Block& b, char L) const {
    const int idx = rotary_of_[static_cast<std::size_t>(L - 'A')];
    if (idx < 0) [[unlikely]]
      return no_rotary_axis(b, L);
    return idx;
  }
  [[nodiscard]] Unexpected no_rotary_axis(const Block& b, char L) const;
  Result<void> move(const Block& b, MotionMode motion, int motion_col);
  /// The block's end point (programmed coordinates, rad) from `p0`: its axis words, or its
  /// tool vector by inverse kinematics.
  Result<std::array<double, 5>> end_point(const Block& b, MotionMode mo,
                                          const std::array<double, 5>& p0) const;
  /// The centre of a G2/G3 (Heidenhain C, CR) block: I J K, R / CR=, or Heidenhain CC.
  Result<Vec3> arc_centre(const Block& b, MotionMode mo, int motion_col,
                          const std::array<double, 5>& p0, const std::array<double, 5>& p1) const;
  /// The arc of a circle block (G2, G3, CIP) from `p0` to `p1`.
  Result<ArcGeom> block_arc(const Block& b, MotionMode mo, int motion_col,
                            const std::array<double, 5>& p0, const std::array<double, 5>& p1) const;
  Result<void> emit(const Block& b, const std::array<double, 5>& target, MotionMode motion,
                    const ArcGeom* arc, int col);
  /// The end point `p1` within the machine's travel, else the located error.
  Result<void> check_travel(const Block& b, const std::array<double, 5>& p1, int col);
  /// The first motion block: where the simulation starts (its end point).
  Result<void> first_motion(const Block& b, const std::array<double, 5>& p1, MotionMode mo,
                            int col);
  /// The chords of an arc within the chord tolerance (at most 100000).
  Result<int> arc_chords(const ArcGeom& arc, int ln, int col);
  /// The steps of a TCP-off move with rotary motion (its tip path curved), else 1.
  [[nodiscard]] int machine_move_steps(const std::array<double, 5>& p0,
                                       const std::array<double, 5>& p1, double lxyz) const;
  /// The block's duration, min: at the rapid rate, 1/F (G93) or at the feed.
  Result<double> block_minutes(const Block& b, MotionMode mo, double lxyz, double lrot_deg,
                               int col) const;
  /// A move's path points, as `emit` prepared them.
  struct Segment {
    std::array<double, 5> p0, p1;  ///< start and end, programmed coordinates
    int n = 1;                     ///< points (chords, steps)
    double t_sub_s = 0.0;          ///< duration of each
    Motion motion = Motion::Feed;
    const ArcGeom* arc = nullptr;
    std::optional<PathArc> exact;  ///< the WCS arc the points lie on, if they do
    bool constant_tip_feed = false;
    double tip_feed = 0.0;  ///< mm/s
    int line = 0, col = 0;
  };
  void emit_points(const Segment& s);
  /// cos and sin of the rotary angles `r`, kept for the last angles asked for (a block's
  /// end point serves the travel check, the orientation and the next block).
  const kinematics::AxisTrig& trig(const std::array<double, 2>& r) {
    if (r != trig_rot_) {
      trig_ = kinematics::axis_trig(r[0], r[1]);
      trig_rot_ = r;
    }
    return trig_;
  }
  void push_point(const Vec3& tip, const std::array<double, 2>& r, double feed_mm_s, Motion mo,
                  int line);
  /// The orientations of the points push_point left without (before the path is made).
  void orient_points();
  /// The arc of this block as a Path arc in the WCS, if its tool-tip path is that arc (under
  /// TCP, or with the rotary axes standing): the points of the block then lie on it.
  [[nodiscard]] std::optional<PathArc> wcs_arc(const ArcGeom& g, const std::array<double, 5>& p0,
                                               const std::array<double, 5>& p1) const;
  [[nodiscard]] std::array<double, 5> programmed() const;
  [[nodiscard]] double rotary_to_rad(int i, double deg) const {
    return deg_to_rad(deg) * sign_[static_cast<std::size_t>(i)];
  }
  /// Plane axes (u, v) and normal w, right-handed: XY (X,Y,Z), ZX (Z,X,Y), YZ (Y,Z,X).
  [[nodiscard]] std::array<int, 3> plane_axes() const {
    return plane_ == Plane::XY   ? std::array<int, 3>{0, 1, 2}
           : plane_ == Plane::ZX ? std::array<int, 3>{2, 0, 1}
                                 : std::array<int, 3>{1, 2, 0};
  }

  std::string_view text_;
  std::string file_;
  const ReadOptions& opt_;
  const kinematics::Machine& m_;
  const kinematics::PreparedMachine pm_{m_};  ///< m_'s kinematics, prepared once per program
  Dialect d_ = Dialect::Fanuc;
  Program prog_;
  std::vector<PathPoint> pts_;
  std::vector<PathArc> arcs_;  ///< the path's arcs (PathPoint::arc)
  std::array<double, 2> sign_{1.0, 1.0};
  std::vector<std::string_view> lines_;  ///< the program's lines, for the program counter

  // Parameters and flow.
  Params params_;
  std::vector<std::pair<ParamRef, double>> assign_;  ///< set by the line being read
  Flow flow_;
  std::vector<CallFrame> stack_;
  std::optional<std::unordered_map<std::string, LabelDef>> labels_;
  std::unordered_map<std::size_t, double> hh_repeats_;  ///< Heidenhain REP left, per CALL line
  std::unordered_map<std::size_t, std::size_t> oword_match_;  ///< LinuxCNC sub/repeat -> end

  // Modal state.
  MotionMode motion_ = MotionMode::Rapid;
  bool absolute_ = true;
  bool arc_abs_ = false;  ///< LinuxCNC G90.1
  bool inch_ = false;
  bool inverse_time_ = false;
  Plane plane_ = Plane::XY;
  bool tcp_ = false;
  bool tcp_vector_ = false;
  bool exact_stop_mode_ = false;
  // Path control (modes.cpp): the tolerance of the continuous-path mode in force.
  std::optional<double> blend_tol_;           ///< tip, mm
  std::optional<double> blend_rot_tol_;       ///< orientation / rotary axes, rad
  std::optional<double> adis_, ctol_, otol_;  ///< Siemens ADIS= (mm), CTOL= (mm), OTOL= (rad)
  int siemens_blend_ = 640;                   ///< the Siemens G64x in force (code10)
  struct TolUse {
    double mm;
    int line;
  };
  std::optional<TolUse> min_tol_, max_tol_;  ///< over the feed moves
  std::optional<double> min_rot_tol_;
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
  bool fatal_ = false;             ///< the last error ends reading (a size limit)
  bool zero_time_warned_ = false;
  std::optional<Frame> frame_;  ///< the active tilted plane
  Cycle800Args c800_;           ///< the CYCLE800 call of the block being read
  bool frame_tcp_ = false;      ///< TCP control before the plane (restored at its reset)
  // Orientation and trig caches. The points' orientations are made in blocks (the
  // machine's batch orientation, the same arithmetic as one at a time, on the vectorised
  // cos/sin of the block's angles, as the simulator's of its commanded angles: within 4 ulp):
  // push_point keeps the angles of each point whose angles differ from the point before,
  // orient_points fills in pts_[oriented_, end) (each point the orientation of the last such
  // point up to it).
  std::array<double, 2> orient_rot_{1e300, 1e300};
  Vec3 orient_ = Vec3::UnitZ();
  struct PendingOrientations {
    static constexpr std::size_t k_block = 256;
    std::array<double, k_block> r1, r2;   ///< the angles (rad), their trig in orient_points
    std::array<std::size_t, k_block> at;  ///< the point's index in pts_
    std::size_t n = 0;
  } pending_;
  std::size_t oriented_ = 0;
  std::array<double, 2> trig_rot_{k_nan, k_nan};  ///< NaN: none yet
  kinematics::AxisTrig trig_{};
  /// The machine's travel limits (mm, rad; X Y Z, R1 R2): a point within them needs no
  /// further check.
  std::array<double, 5> travel_lo_{}, travel_hi_{};
  /// The square of the largest |tip| whose linear axes lie within the travel at any rotary
  /// angles (the constructor's; < 0: none; +inf: no travel limits).
  double inner_tip_r2_ = -1.0;
  /// The rotary axis (0, 1) of the words A, B, C (-1: none), at [letter - 'A'].
  std::array<int, 3> rotary_of_{-1, -1, -1};
};

}  // namespace rotsync::nc::detail
