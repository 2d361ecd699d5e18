// The Heidenhain conversational (Klartext) lexer of the NC reader: a block into a Block of
// words and flags (L, LN, C, CC, CR, FUNCTION TCPM, CYCL DEF ...). See reader_impl.hpp.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "reader_impl.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::nc::detail {

namespace {

std::string upper(std::string_view s) {
  std::string r(s);
  std::transform(r.begin(), r.end(), r.begin(), [](char ch) { return up(ch); });
  return r;
}

}  // namespace

void HhCursor::skip() {
  while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
}

std::string_view HhCursor::word_view() {
  skip();
  const std::size_t s = i;
  while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r' && line[i] != ';')
    ++i;
  return line.substr(s, i - s);
}

std::string HhCursor::word() { return std::string(word_view()); }

/// Heidenhain conversational (Klartext) blocks.
Result<bool> Reader::parse_heidenhain(std::string_view line, int ln, Block& b) {
  HhCursor c{line};
  const std::size_t n = line.size();
  c.skip();
  if (c.i < n && line[c.i] == '/') {
    if (opt_.block_delete) return false;
    ++c.i;
  }
  {
    const std::size_t n0 = c.i;
    double num = 0.0;
    while (c.i < n && std::isdigit(static_cast<unsigned char>(line[c.i]))) {  // block number
      if (num <= k_max_block_number) num = num * 10.0 + (line[c.i] - '0');
      ++c.i;
    }
    if (num > k_max_block_number) {  // range-checked before the conversion
      return error(
          ln, static_cast<int>(n0) + 1,
          fmt::format("block number '{}' out of range [0, {:.0f}]",
                      line.substr(n0, std::min<std::size_t>(c.i - n0, 40)), k_max_block_number));
    }
    if (c.i > n0) b.n_number = static_cast<int>(num);
  }
  c.skip();
  if (c.i >= n) return false;
  if (line[c.i] == ';' || line[c.i] == '*') {
    comment(line.substr(c.i + 1));
    return false;
  }
  const int kcol = static_cast<int>(c.i) + 1;
  b.first_col = kcol;
  // Comment at the end of any block.
  std::string_view body = line.substr(c.i);
  if (const auto sc = body.find(';'); sc != std::string_view::npos) {
    comment(body.substr(sc + 1));
    body = body.substr(0, sc);
  }
  c.end = c.i + body.size();
  // The keyword read in place; strings only for the blocks that are not path blocks (L LN C
  // CC CR, either case: nearly every block of a CAM program is an L block).
  const std::string_view kw = c.word_view();
  const bool one = kw.size() == 1, two = kw.size() == 2;
  const char k0 = up(kw[0]), k1 = two ? up(kw[1]) : ' ';
  const bool ln_kw = two && k0 == 'L' && k1 == 'N', c_kw = one && k0 == 'C';
  const bool cc_kw = two && k0 == 'C' && k1 == 'C', cr_kw = two && k0 == 'C' && k1 == 'R';
  if ((one && k0 == 'L') || ln_kw || c_kw || cc_kw || cr_kw) {
    hh_cycle_def_ = false;
    b.ln_block = ln_kw;
    b.arc_block = c_kw;
    b.radius_arc = cr_kw;
    b.set_centre = cc_kw;
    ROTSYNC_TRY(hh_path_words(c, ln, b));
    return true;
  }
  return hh_keyword_block(c, std::string(kw), upper(kw), ln, b);
}

Result<bool> Reader::hh_keyword_block(HhCursor& c, const std::string& kw, const std::string& up_kw,
                                      int ln, Block& b) {
  const int kcol = b.first_col;
  const std::string_view line = c.line;
  const std::size_t body_end = c.end;
  auto rest_upper = [&] { return upper(line.substr(c.i, body_end - c.i)); };
  if (up_kw == "BEGIN" || up_kw == "END") {
    const std::string r = rest_upper();
    if (r.find("PGM") == std::string::npos) return error(ln, kcol, "expected 'PGM' after " + up_kw);
    if (up_kw == "BEGIN")
      inch_ = r.find(" INCH") != std::string::npos;
    else
      b.end = true;
    return up_kw == "END";
  }
  if (up_kw == "TOOL") {  // TOOL CALL: its F is the feed from here on (modes.cpp); TOOL DEF
    ROTSYNC_TRY(heidenhain_tool_call(rest_upper(), ln, kcol));
    return false;
  }
  if (up_kw == "BLK" || up_kw == "STOP") return false;
  if (up_kw == "FUNCTION") return hh_function(rest_upper(), ln, b);
  if (up_kw == "CYCL") return hh_cycle(rest_upper(), ln, b);
  // Q1 = expression, FN 0: Q1 = +5 (FN 0..7: assignment, + - * DIV, SQRT, SIN, COS): the
  // whole block is the assignment, anything after it is an error.
  const std::string_view block = line.substr(0, body_end);
  if (up_kw.size() > 1 && up_kw[0] == 'Q' &&
      (std::isdigit(static_cast<unsigned char>(up_kw[1])) || is_letter(up_kw[1]))) {
    // Cycle parameter lines continue a CYCL DEF; elsewhere a Q line sets a parameter.
    if (hh_cycle_def_) return false;
    return hh_assignment(block, static_cast<std::size_t>(kcol) - 1, ln);
  }
  hh_cycle_def_ = false;
  if (up_kw.rfind("FN", 0) == 0) {
    std::size_t pos = static_cast<std::size_t>(kcol) - 1 + 2;
    while (pos < block.size() && block[pos] == ' ') ++pos;
    int fn = -1;
    const std::size_t d0 = pos;
    while (pos < block.size() && std::isdigit(static_cast<unsigned char>(block[pos])) &&
           pos - d0 < 3) {
      fn = (fn < 0 ? 0 : fn * 10) + (block[pos++] - '0');
    }
    while (pos < block.size() && block[pos] == ' ') ++pos;
    if (fn < 0 || pos >= block.size() || block[pos] != ':') {
      return error(ln, kcol, "FN needs a function number and ':', as FN 0: Q1 = +5");
    }
    if (fn > 7) {
      ROTSYNC_TRY(refuse(ln, kcol,
                         fmt::format("FN {} (read: FN 0..7, assignment and arithmetic; "
                                     "FN 9..12 are conditional jumps)",
                                     fn)));
      return false;
    }
    ++pos;
    while (pos < block.size() && block[pos] == ' ') ++pos;
    return hh_assignment(block, pos, ln);
  }
  if (up_kw == "LBL" || up_kw == "CALL") return heidenhain_flow(block, c.i, up_kw, ln, kcol);
  if (up_kw == "PLANE") {  // PLANE SPATIAL / RESET (frames.cpp)
    ROTSYNC_TRY(parse_plane(rest_upper(), kcol, b));
    return true;
  }
  if (up_kw == "APPR" || up_kw == "DEP" || up_kw == "RND" || up_kw == "CHF" || up_kw == "CT" ||
      up_kw == "CP" || up_kw == "FL" || up_kw == "FLT" || up_kw == "FC" || up_kw == "FCT" ||
      up_kw == "FPOL" || up_kw == "TRANS" || up_kw == "DECLARE") {
    ROTSYNC_TRY(refuse(ln, kcol, "Heidenhain block '" + kw + "'"));
    return false;
  }
  if (up_kw.size() > 1 && up_kw[0] == 'M') {  // "5 M30", "8 M129 M91": M words only
    ROTSYNC_TRY(hh_m_words(c, kw, ln, b));
    return true;
  }
  ROTSYNC_TRY(unknown(ln, kcol, "unknown Heidenhain block '" + kw + "'"));
  return false;
}

Result<bool> Reader::hh_function(const std::string& r, int ln, Block& b) {
  const int kcol = b.first_col;
  if (r.find("RESET TCPM") != std::string::npos) {
    b.tcp_off = true;
  } else if (r.find("TCPM") != std::string::npos) {
    if (r.find("AXIS SPAT") != std::string::npos) {
      return error(ln, kcol,
                   "FUNCTION TCPM AXIS SPAT (spatial angles) is not supported; use AXIS POS");
    }
    if (r.find("PATHCTRL VECTOR") != std::string::npos) {
      warn(ln, kcol, "PATHCTRL VECTOR: read as PATHCTRL AXIS (rotary axes linear between blocks)");
    }
    b.tcp_on = true;
  } else {
    ROTSYNC_TRY(unknown(ln, kcol, "unknown FUNCTION '" + r + "'"));
    return false;
  }
  b.tcp_col = kcol;
  return true;
}

Result<bool> Reader::hh_cycle(const std::string& r, int ln, Block& b) {
  const int kcol = b.first_col;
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
  if (r.find("DEF 32") != std::string::npos) {  // TOLERANCE (modes.cpp)
    hh_cycle_def_ = false;                      // no Q parameters follow
    heidenhain_tolerance(r, ln, kcol);
    return false;
  }
  if (r.find("CALL") != std::string::npos || r.find("DEF 7") != std::string::npos ||
      r.find("DEF 8") != std::string::npos || r.find("DEF 10") != std::string::npos ||
      r.find("DEF 11") != std::string::npos || r.find("DEF 19") != std::string::npos ||
      r.find("DEF 26") != std::string::npos) {
    ROTSYNC_TRY(refuse(ln, kcol,
                       "'CYCL" + r +
                           "' (cycle call, datum shift, mirror, rotation, "
                           "scaling or tilted plane)"));
  }
  ROTSYNC_TRY(unknown(ln, kcol, "unknown cycle 'CYCL " + r + "'"));
  return false;
}

Result<bool> Reader::hh_assignment(std::string_view block, std::size_t pos, int ln) {
  const int qcol = static_cast<int>(pos) + 1;
  if (pos >= block.size() || up(block[pos]) != 'Q') {
    return error(ln, qcol, "expected a Q parameter to set");
  }
  ExprError pe;
  const auto ref = parse_param(block, pos, ExprStyle::Heidenhain, pe);
  if (!ref) return error(ln, static_cast<int>(pe.pos) + 1, pe.message);
  ROTSYNC_TRY(assignment(block, pos, ln, qcol, *ref));
  while (pos < block.size() && (block[pos] == ' ' || block[pos] == '\t' || block[pos] == '\r'))
    ++pos;
  if (pos < block.size()) {
    std::size_t e = pos;
    while (e < block.size() && block[e] != ' ' && block[e] != '\t') ++e;
    return error(ln, static_cast<int>(pos) + 1,
                 fmt::format("unexpected '{}' after the assignment of {}",
                             quote(block.substr(pos, std::min<std::size_t>(e - pos, 40))),
                             ref->spelled(ExprStyle::Heidenhain)));
  }
  return false;
}

Result<void> Reader::hh_path_words(HhCursor& c, int ln, Block& b) {
  const char* const line_end = c.line.data() + c.line.size();
  while (true) {
    c.skip();
    if (c.i >= c.end) break;
    const int col = static_cast<int>(c.i) + 1;
    // An axis, feed or M word with a plain number (nearly every word of a CAM program):
    // read from the line, as hh_axis_word reads it. (Not R: R0, RL, RR are words of their own.)
    if (const char L = up(c.line[c.i]); L == 'X' || L == 'Y' || L == 'Z' || L == 'A' || L == 'B' ||
                                        L == 'C' || L == 'F' || L == 'M') {
      double v = 0.0;
      const char* q = parse_num(c.line.data() + c.i + 1, line_end, v);
      if (q && (q == line_end || *q == ' ' || *q == '\t' || *q == '\r' || *q == ';')) {
        ROTSYNC_TRY(add_word(b, L, v, col, false));
        c.i = static_cast<std::size_t>(q - c.line.data());
        continue;
      }
    }
    std::string w = upper(c.word());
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
      b.arc_dir = w == "DR-" ? MotionMode::ArcCw : MotionMode::ArcCcw;
      continue;
    }
    if (w.size() > 1 && (w[0] == 'T' || w[0] == 'N') && w[1] >= 'X' && w[1] <= 'Z') {
      // LN: TX TY TZ the normalised tool vector; NX NY NZ the surface normal (3-D tool
      // compensation, not simulated).
      if (w[0] == 'N') {
        ROTSYNC_TRY(unknown(ln, col,
                            fmt::format("surface normal '{}' (3-D tool compensation) is "
                                        "not supported",
                                        w.substr(0, 2))));
        continue;
      }
      if (!b.ln_block) {
        return error(ln, col,
                     fmt::format("tool vector word '{}' needs an LN block", w.substr(0, 2)));
      }
      double v = 0.0;
      const char* q = parse_num(w.c_str() + 2, w.c_str() + w.size(), v);
      if (!q || q != w.c_str() + w.size()) {
        return error(ln, col, fmt::format("word '{}' needs a number", w));
      }
      ROTSYNC_TRY(add_vector_word(b, w[1] - 'X', v, col, w.substr(0, 2)));
      continue;
    }
    ROTSYNC_TRY(hh_axis_word(w, col, ln, b));
  }
  return {};
}

Result<void> Reader::hh_axis_word(const std::string& w, int col, int ln, Block& b) {
  bool incr = false;
  std::size_t k = 0;
  if (w.size() > 1 && w[0] == 'I' && is_letter(w[1])) {
    incr = true;
    k = 1;
  }
  const char L = w[k];
  double v = 0.0;
  std::size_t at = k + 1;
  const bool neg = at < w.size() && w[at] == '-';
  if (at < w.size() && (w[at] == '+' || w[at] == '-')) ++at;
  if (at < w.size() && w[at] == 'Q') {  // X+Q1, X-Q1, FQ2: a parameter's value
    const std::size_t q0 = at;
    ExprError pe;
    const auto ref = parse_param(w, at, ExprStyle::Heidenhain, pe);
    if (!ref) return error(ln, col + static_cast<int>(pe.pos), pe.message);
    const double* pv = params_.find(*ref);
    if (!pv) {
      return error(ln, col + static_cast<int>(q0),
                   fmt::format("parameter {} is not defined", ref->spelled(ExprStyle::Heidenhain)));
    }
    if (at != w.size()) {
      return error(ln, col + static_cast<int>(at),
                   fmt::format("word '{}' needs a number or +Qn", w));
    }
    v = neg ? -*pv : *pv;
  } else {
    const char* s = w.c_str() + k + 1;
    const char* q = parse_num(s, w.c_str() + w.size(), v);
    if (!q || q != w.c_str() + w.size()) {
      return error(ln, col, fmt::format("word '{}' needs a number", w));
    }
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
      return add_word(b, L, v, col, incr);
    case 'M':
      return add_word(b, 'M', v, col);
    default:
      return unknown(ln, col, fmt::format("unknown word '{}'", w));
  }
}

Result<void> Reader::hh_m_words(HhCursor& c, const std::string& kw, int ln, Block& b) {
  std::string w = kw;
  int col = b.first_col;
  while (true) {
    std::transform(w.begin(), w.end(), w.begin(), [](char ch) { return up(ch); });
    double v = 0.0;
    const char* end = w.c_str() + w.size();
    if (b.nm > 0 && b.m[static_cast<std::size_t>(b.nm - 1)].code10 == 1400 &&
        (w == "MB" || (w[0] == 'F' && w.size() > 1))) {  // M140 MB n|MAX [F]
      if (w == "MB") {
        c.skip();
        const int vcol = static_cast<int>(c.i) + 1;
        const std::string d = upper(c.word());
        const char* de = d.c_str() + d.size();
        if (d == "MAX") {
          b.geo.m140_mb = std::numeric_limits<double>::infinity();
        } else if (parse_num(d.c_str(), de, v) == de && v >= 0.0 && v <= k_max_word_value) {
          b.geo.m140_mb = v;
        } else {
          return error(ln, vcol,
                       fmt::format("M140 MB needs a distance >= 0 mm or MAX (got '{}')", quote(d)));
        }
      } else if (parse_num(w.c_str() + 1, end, v) == end && v > 0.0 && v <= k_max_word_value) {
        b.geo.m140_feed = v;
      } else {
        return error(ln, col, fmt::format("M140: word '{}' needs a feed > 0", quote(w)));
      }
    } else {
      if (w.size() < 2 || w[0] != 'M') {
        return error(ln, col,
                     fmt::format("a block of M functions takes only M words, not '{}'", quote(w)));
      }
      if (parse_num(w.c_str() + 1, end, v) != end) {
        return error(ln, col, fmt::format("word '{}' needs a number", quote(w)));
      }
      ROTSYNC_TRY(add_word(b, 'M', v, col));
    }
    c.skip();
    if (c.i >= c.end) break;
    col = static_cast<int>(c.i) + 1;
    w = c.word();
  }
  return {};
}

}  // namespace rotsync::nc::detail
