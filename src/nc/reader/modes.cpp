// Path control and the other mode codes of the NC reader: exact stop and continuous-path
// modes with their tolerances (Siemens G60/G64x, ADIS=, CTOL=, OTOL=, CYCLE832; Heidenhain
// CYCL DEF 32; LinuxCNC G64 P Q, G61, G61.1; Fanuc G5.1/G05.1/G08), the Siemens keywords
// that set a mode (SOFT, FFWON, ORIAXES, COMPCAD, FNORM, STOPRE, ...) and the tool calls.
// Each is either applied (exact stop at block ends, the planned scheme's default
// tolerances) or named in Program::modes with what rotsync assumes; one it does not model is
// a warning naming the line. See docs/nc-dialects.md, "Modes".

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "reader_impl.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::nc::detail {

namespace {

/// How a Siemens keyword is read.
enum class SKind : std::uint8_t {
  Note,    ///< read, named in Program::modes with what rotsync assumes
  Warn,    ///< read, not modelled: a warning naming the line
  Silent,  ///< no effect on the motion and nothing to say (a message to the operator)
  Stopre,  ///< preprocessing stop: the block before ends at rest
};

struct SiemensWord {
  const char* name;
  SKind kind;
  const char* note;
};

constexpr const char* k_compressor =
    "compressor on: the path is kept as programmed; the planned scheme blends within the "
    "program's tolerance";
constexpr const char* k_dynamics =
    "dynamics set of the machine data: rotsync's limits are the machine file's";
constexpr const char* k_great_circle =
    "orientation on a great circle is not modelled: read as ORIAXES (the rotary axes linear "
    "between block ends)";

constexpr SiemensWord k_siemens_words[] = {
    {"BRISK", SKind::Note,
     "step acceleration: the acc/dec is rotsync's configured one (its filters, or the feed profile "
     "before interpolation)"},
    {"CFC", SKind::Note, "feed at the contour: without radius compensation the tip's, as rotsync"},
    {"CFTCP", SKind::Note, "feed at the tool centre point path, as rotsync"},
    {"COMPCAD", SKind::Note, k_compressor},
    {"COMPCURV", SKind::Note, k_compressor},
    {"COMPOF", SKind::Note, "compressor off"},
    {"COMPSURF", SKind::Note, k_compressor},
    {"DYNFINISH", SKind::Note, k_dynamics},
    {"DYNNORM", SKind::Note, k_dynamics},
    {"DYNPOS", SKind::Note, k_dynamics},
    {"DYNPREC", SKind::Note, k_dynamics},
    {"DYNROUGH", SKind::Note, k_dynamics},
    {"DYNSEMIFIN", SKind::Note, k_dynamics},
    {"FCUB", SKind::Warn,
     "feed along a cubic spline over the blocks is not modelled: read as FNORM (each block's F "
     "from its start)"},
    {"FFWOF", SKind::Note, "feed-forward off: the servo model is the configured one"},
    {"FFWON", SKind::Note, "feed-forward on: the servo model is the configured one"},
    {"FLIN", SKind::Warn,
     "feed changing linearly over the block is not modelled: read as FNORM (each block's F from "
     "its start)"},
    {"FNORM", SKind::Note, "feed constant over each block, as rotsync"},
    {"MSG", SKind::Silent, ""},
    {"ORIAXES", SKind::Note, "orientation: the rotary axes linear between block ends, as rotsync"},
    {"ORIMKS", SKind::Note,
     "orientation in the machine's coordinates; under ORIAXES the same rotary-axis path"},
    {"ORIPLANE", SKind::Warn, k_great_circle},
    {"ORIVECT", SKind::Warn, k_great_circle},
    {"ORIWKS", SKind::Note,
     "orientation in the workpiece's coordinates; under ORIAXES the same rotary-axis path"},
    {"SOFT", SKind::Note,
     "jerk-limited acceleration: the acc/dec is rotsync's configured one (its filters, or the feed "
     "profile before interpolation)"},
    {"STOPRE", SKind::Stopre, "preprocessing stop: the block before ends at rest (exact stop)"},
    {"WORKPIECE", SKind::Note, "the blank of the control's simulation: no motion"},
};

static_assert(std::is_sorted(std::begin(k_siemens_words), std::end(k_siemens_words),
                             [](const SiemensWord& a, const SiemensWord& b) {
                               return std::string_view(a.name) < std::string_view(b.name);
                             }),
              "k_siemens_words must be sorted by name (binary search)");

const SiemensWord* find_siemens_word(std::string_view kw) {
  const auto* it =
      std::lower_bound(std::begin(k_siemens_words), std::end(k_siemens_words), kw,
                       [](const SiemensWord& w, std::string_view k) { return w.name < k; });
  return it != std::end(k_siemens_words) && it->name == kw ? it : nullptr;
}

/// Largest contour tolerance a program may set, mm (the planned scheme's range).
constexpr double k_max_tolerance_mm = 10.0;
/// Largest orientation tolerance, deg (the planned scheme's 0.2 rad).
constexpr double k_max_rotary_tolerance_deg = 11.459;

}  // namespace

const char* skip_arguments(const char* p, const char* e) {
  int depth = 0;
  for (; p < e; ++p) {
    if (*p == '"') {
      const char* q =
          static_cast<const char*>(std::memchr(p + 1, '"', static_cast<std::size_t>(e - p - 1)));
      if (!q) return nullptr;
      p = q;
    } else if (*p == '(') {
      ++depth;
    } else if (*p == ')' && --depth == 0) {
      return p + 1;
    }
  }
  return nullptr;
}

Result<void> Reader::siemens_keyword(Block& b, std::string_view kw, std::string_view args,
                                     int col) {
  if (kw == "TRAORI" || kw == "TRAFOOF") {
    (kw == "TRAORI" ? b.tcp_on : b.tcp_off) = true;
    b.tcp_col = col;
    return {};
  }
  if (const SiemensWord* w = find_siemens_word(kw)) {
    const std::string shown =
        args.data() ? fmt::format("{}({})", kw, quote(args)) : std::string(kw);
    switch (w->kind) {
      case SKind::Note:
        mode(b.line, col, fmt::format("{}: {}", shown, w->note));
        break;
      case SKind::Warn:
        warn(b.line, col, fmt::format("{}: {}", shown, w->note));
        break;
      case SKind::Silent:
        break;
      case SKind::Stopre:
        if (!pts_.empty()) pts_.back().exact_stop = true;
        mode(b.line, col, fmt::format("{}: {}", shown, w->note));
        break;
    }
    return {};
  }
  if (kw == "SUPA" || kw == "CIP") {  // machine coordinates (machine_moves.cpp), arcs.cpp
    (kw == "SUPA" ? b.geo.supa_col : b.geo.cip_col) = col;
    return {};
  }
  if (kw == "CR" || kw == "CT" || kw == "TRANS" || kw == "ATRANS" || kw == "ROT" || kw == "AROT" ||
      kw == "SCALE" || kw == "ASCALE" || kw == "MIRROR" || kw == "AMIRROR" || kw == "TOROT" ||
      kw == "TCARR" || kw == "CALL" || kw == "PCALL" || kw == "MCALL" || kw == "REPEAT" ||
      kw == "GOTOF" || kw == "GOTOB" || kw == "IF" || kw == "WHILE" || kw == "FOR" || kw == "DEF") {
    return refuse(b.line, col, fmt::format("Siemens instruction '{}'", quote(kw)));
  }
  return unknown(b.line, col, fmt::format("unknown Siemens instruction '{}'", quote(kw)));
}

Result<void> Reader::siemens_setting(Block& b, std::string_view kw, double v, int col) {
  const int ln = b.line;
  if (kw == "SPOS") return {};  // spindle positioning: no axis of the machine model
  const bool mm = kw == "ADIS" || kw == "ADISPOS" || kw == "CTOL";
  if (!mm && kw != "OTOL") {
    return unknown(ln, col, fmt::format("unknown Siemens setting '{}='", quote(kw)));
  }
  const double limit = mm ? k_max_tolerance_mm : k_max_rotary_tolerance_deg;
  if (v < 0.0 && kw != "ADIS" && kw != "ADISPOS") {  // CTOL=-1, OTOL=-1: the machine data again
    (kw == "CTOL" ? ctol_ : otol_).reset();
    mode(ln, col,
         fmt::format("{}={:g}: back to the machine data's tolerance (unknown to rotsync)", kw, v));
    update_blend();
    return {};
  }
  if (!(v >= 0.0 && v <= limit)) {
    return error(ln, col,
                 fmt::format("{}={:g}: must be in [0, {:g}] {}", kw, v, limit, mm ? "mm" : "deg"));
  }
  if (kw == "ADISPOS") {
    mode(ln, col,
         fmt::format("ADISPOS={:g}: rounding of rapids, not modelled (rapids end at rest)", v));
    return {};
  }
  if (kw == "ADIS") adis_ = v;
  if (kw == "CTOL") ctol_ = v;
  if (kw == "OTOL") otol_ = deg_to_rad(v);
  mode(ln, col,
       fmt::format("{}={:g} {}: the tolerance of {}", kw, v, mm ? "mm" : "deg",
                   kw == "ADIS" ? "G641 (rounding within this distance of the corner)"
                                : "G642 to G645 and the compressor"));
  update_blend();
  return {};
}

Result<const char*> Reader::cycle832(std::string_view line, const char* open, int ln, int col) {
  const char* const base = line.data();
  const char* const e = base + line.size();
  const char* close = skip_arguments(open, e);
  if (!close) return error(ln, col, "CYCLE832: '(' is not closed by ')' on this line");
  const std::string shown(open, close);
  // The arguments: _TOL (mm), _TOLM (machining type: a name or a number whose units digit is
  // the type, 0 deselection, and tens digit 1 an orientation tolerance in the third), then
  // _OTOL (deg) or the version identifier.
  std::array<std::optional<double>, 3> num{};
  std::string tolm_name;
  std::array<int, 3> acol{};
  const char* p = open + 1;
  auto skip = [&] {
    while (p < close && (*p == ' ' || *p == '\t')) ++p;
  };
  const char* const end = close - 1;  // the ')'
  std::size_t k = 0;                  // arguments written
  skip();
  while (p < end) {
    skip();
    if (k < 3) acol[k] = static_cast<int>(p - base) + 1;
    if (k == 1 && *p == '_') {
      const char* q = p;
      while (q < end && (is_letter(*q) || *q == '_')) ++q;
      tolm_name.assign(p, q);
      p = q;
    } else if (p < end && *p != ',') {
      std::size_t pos = static_cast<std::size_t>(p - base);
      auto v = value(line, pos, ln, false);
      if (!v) return Unexpected{v.error()};
      if (k < 3) num[k] = *v;
      p = base + pos;
    }
    skip();
    ++k;
    if (p < end && *p == ',') {
      ++p;
      if (p >= end) ++k;  // a trailing empty argument
      continue;
    }
    if (p != end)
      return error(ln, static_cast<int>(p - base) + 1, "CYCLE832: expected ',' or ')' here");
  }
  if (k > 3) warn(ln, col, "CYCLE832: the arguments after the third are not read");
  int type = 1;
  bool ori = false;
  if (!tolm_name.empty()) {
    struct Named {
      const char* name;
      int type;
      bool ori;
    };
    constexpr Named k_named[] = {{"_OFF", 0, false},       {"_FINISH", 1, false},
                                 {"_SEMIFIN", 2, false},   {"_ROUGH", 3, false},
                                 {"_ORI_FINISH", 1, true}, {"_ORI_SEMIFIN", 2, true},
                                 {"_ORI_ROUGH", 3, true}};
    const auto* it = std::find_if(std::begin(k_named), std::end(k_named),
                                  [&](const Named& x) { return tolm_name == x.name; });
    if (it == std::end(k_named)) {
      return error(ln, acol[1],
                   fmt::format("CYCLE832 _TOLM '{}': read are _OFF, _FINISH, _SEMIFIN, _ROUGH, "
                               "_ORI_FINISH, _ORI_SEMIFIN, _ORI_ROUGH or a number",
                               quote(tolm_name)));
    }
    type = it->type;
    ori = it->ori;
  } else if (num[1]) {
    const double t = *num[1];
    if (!(t >= 0.0 && t <= 9999999.0 && t == std::floor(t))) {
      return error(ln, acol[1],
                   fmt::format("CYCLE832 _TOLM {:g}: must be a whole number in [0, 9999999]", t));
    }
    const auto ti = static_cast<long>(t);
    type = static_cast<int>(ti % 10);
    ori = (ti / 10) % 10 == 1;
    if (type > 4) {
      return error(
          ln, acol[1],
          fmt::format("CYCLE832 _TOLM {:g}: the units digit (machining type) must be 0 to 4", t));
    }
  }
  const double tol = num[0].value_or(0.0);
  if (k == 0 || type == 0 || tol == 0.0) {  // CYCLE832(), _OFF or a zero tolerance: deselection
    ctol_.reset();
    otol_.reset();
    cycle832_blend(640, ln, col,
                   fmt::format("CYCLE832{}: deselected; rotsync assumes G64 (continuous path, "
                               "the machine data's tolerance: the planned scheme's own default "
                               "tolerance)",
                               shown));
    return close;
  }
  if (!(tol > 0.0 && tol <= k_max_tolerance_mm)) {
    return error(
        ln, acol[0],
        fmt::format("CYCLE832 _TOL {:g}: must be in [0, {:g}] mm", tol, k_max_tolerance_mm));
  }
  if (ori && num[2] && !(*num[2] >= 0.0 && *num[2] <= k_max_rotary_tolerance_deg)) {
    return error(ln, acol[2],
                 fmt::format("CYCLE832 _OTOL {:g}: must be in [0, {:g}] deg", *num[2],
                             k_max_rotary_tolerance_deg));
  }
  ctol_ = tol;
  if (ori && num[2]) {
    otol_ = deg_to_rad(*num[2]);
  } else {
    otol_.reset();
  }
  cycle832_blend(
      6420, ln, col,
      fmt::format("CYCLE832{}: continuous path G642 within {:g} mm{}, compressor on: "
                  "the planned scheme's default tolerance{}",
                  shown, tol, otol_ ? fmt::format(", orientation {:g} deg", *num[2]) : "",
                  otol_ ? "s" : ""));
  return close;
}

void Reader::cycle832_blend(int g, int ln, int col, std::string note) {
  siemens_blend_ = g;
  exact_stop_mode_ = false;
  update_blend();
  mode(ln, col, std::move(note));
}

void Reader::update_blend() {
  if (d_ != Dialect::Siemens) return;
  blend_rot_tol_.reset();
  switch (siemens_blend_) {
    case 6410:
      blend_tol_ = adis_;
      break;
    case 6420:
    case 6430:
    case 6440:
    case 6450:
      blend_tol_ = ctol_;
      blend_rot_tol_ = otol_;
      break;
    default:
      blend_tol_.reset();
  }
}

void Reader::path_control(const Block& b, int g, int col, bool exact_stop) {
  const int ln = b.line;
  const std::string name = g_name(g);
  auto suffix = [&](char L) {
    return b.has(L) ? fmt::format(" {}{:g}", L, b.get(L)) : std::string();
  };
  if (exact_stop) {
    const bool lc_exact_path = d_ == Dialect::Linuxcnc && g == 610;
    if (lc_exact_path) {  // LinuxCNC G61: exact path, not exact stop
      blend_tol_ = 0.0;
      blend_rot_tol_ = 0.0;
      mode(ln, col,
           "G61: exact path (corners not blended, slowed as needed; no stop): the "
           "planned scheme's default tolerance 0");
      return;
    }
    mode(ln, col,
         fmt::format("{}: exact stop at every block end (modal): each block ends at "
                     "rest, the axes settled",
                     name));
    return;
  }
  if (g == 640) {
    if (d_ == Dialect::Linuxcnc) {
      if (b.has('P')) {
        blend_tol_ = std::max(0.0, b.get('P'));
        mode(ln, col,
             fmt::format(
                 "G64{}{}: blending within P: the planned scheme's default "
                 "tolerance{}",
                 suffix('P'), suffix('Q'),
                 b.has('Q') ? " (Q, the collinear merge of short blocks, is not modelled)" : ""));
      } else {
        blend_tol_.reset();
        mode(ln, col,
             "G64: blending without a tolerance: the planned scheme's own default tolerance");
      }
      return;
    }
    if (d_ == Dialect::Siemens) {
      siemens_blend_ = 640;
      update_blend();
    }
    mode(ln, col,
         fmt::format("{}: continuous path, corners not rounded by a program tolerance: "
                     "the planned scheme's own default tolerance",
                     name));
    return;
  }
  // Siemens G641 to G645.
  siemens_blend_ = g;
  update_blend();
  mode(ln, col,
       fmt::format(
           "{}: continuous path with rounding {}", name,
           blend_tol_
               ? fmt::format("within {:g} mm (the planned scheme's default tolerance)", *blend_tol_)
           : g == 6410 ? std::string("(ADIS not set: the planned scheme's own default tolerance)")
                       : std::string("(CTOL/CYCLE832 not set: the machine data's tolerance, the "
                                     "planned scheme's own default tolerance)")));
}

void Reader::exact_stop_window(int line, int col, int which) {
  if (which == 1) {
    mode(line, col, "G601: exact stop fine: at an exact stop the axes settle, as rotsync");
    return;
  }
  warn(line, col,
       fmt::format("G60{}: exact stop {} is not modelled: read as G601 (the axes settle at each "
                   "exact stop; the control changes block earlier)",
                   which, which == 2 ? "coarse" : "at the interpolator's end"));
}

void Reader::look_ahead_mode(const Block& b, int g, int col) {
  const int ln = b.line;
  std::string words;
  for (char L : {'P', 'Q', 'R'}) {
    if (b.has(L)) words += fmt::format(" {}{:g}", L, b.get(L));
  }
  const bool off = (b.has('Q') && b.get('Q') == 0.0) || (b.has('P') && b.get('P') == 0.0);
  const char* what = g == 50   ? "high-speed machining"
                     : g == 51 ? "AI contour control"
                               : "look-ahead";
  mode(ln, col,
       fmt::format(
           "{}{}: {} {}", g_name(g), words, what,
           off ? "off"
               : "on: the feed planned ahead under the axis limits, as the feed "
                 "profile before interpolation or the planned scheme model it (no tolerance: "
                 "the planned scheme's own default tolerance)"));
}

void Reader::heidenhain_tolerance(const std::string& r, int ln, int kcol) {
  // "CYCL DEF 32.1 T0.05", "CYCL DEF 32.2 HSC-MODE:0 TA0.5": T the path tolerance (mm), TA
  // the rotary axes' (deg).
  auto number_after = [&](const char* key) -> std::optional<double> {
    std::size_t at = 0;
    while ((at = r.find(key, at)) != std::string::npos) {
      const std::size_t s = at + std::strlen(key);
      const bool word_start = at == 0 || r[at - 1] == ' ';
      double v = 0.0;
      if (word_start && s < r.size() && parse_num(r.c_str() + s, r.c_str() + r.size(), v)) return v;
      at = s;
    }
    return std::nullopt;
  };
  std::string note = "tolerance cycle";
  if (r.find("32.1") != std::string::npos) {
    if (const auto t = number_after("T"); t && *t >= 0.0 && *t <= k_max_tolerance_mm) {
      blend_tol_ = *t;
      note = fmt::format("path tolerance {:g} mm: the planned scheme's default tolerance", *t);
    }
  } else if (r.find("32.2") != std::string::npos) {
    if (const auto ta = number_after("TA"); ta && *ta >= 0.0 && *ta <= k_max_rotary_tolerance_deg) {
      blend_rot_tol_ = deg_to_rad(*ta);
      note = fmt::format("rotary axes' tolerance {:g} deg: the planned scheme's default", *ta);
    }
    if (r.find("HSC-MODE:1") != std::string::npos)
      note += "; HSC-MODE 1 (roughing): the tolerances kept as for 0";
  }
  mode(ln, kcol, fmt::format("CYCL{}: {}", r, note));
}

Result<void> Reader::heidenhain_tool_call(std::string_view rest, int ln, int kcol) {
  std::size_t i = 0;
  auto word = [&] {
    while (i < rest.size() && (rest[i] == ' ' || rest[i] == '\t' || rest[i] == '\r')) ++i;
    const std::size_t s = i;
    if (i < rest.size() && rest[i] == '"') {  // a tool name
      const std::size_t q = rest.find('"', i + 1);
      i = q == std::string_view::npos ? rest.size() : q + 1;
      return rest.substr(s, i - s);
    }
    while (i < rest.size() && rest[i] != ' ' && rest[i] != '\t' && rest[i] != '\r') ++i;
    return rest.substr(s, i - s);
  };
  const std::string_view kind = word();
  if (kind != "CALL") return {};  // TOOL DEF: the next tool is prepared
  std::string shown = "TOOL CALL";
  for (std::string_view w = word(); !w.empty(); w = word()) {
    const int col = kcol + 4 + static_cast<int>(i - w.size());
    shown += fmt::format(" {}", quote(w));
    auto number = [&](std::size_t from) -> Result<double> {
      double v = 0.0;
      const char* const end = w.data() + w.size();
      if (parse_num(w.data() + from, end, v) != end) {
        return error(ln, col, fmt::format("TOOL CALL: word '{}' needs a number", quote(w)));
      }
      return v;
    };
    if (w[0] == 'F' && w.size() > 1) {  // the feed of the blocks after it
      auto f = number(1);
      if (!f) return Unexpected{f.error()};
      if (!(*f > 0.0 && *f <= k_max_word_value)) {
        return error(ln, col,
                     fmt::format("TOOL CALL: F must be in (0, {:g}] mm/min (got {:g})",
                                 k_max_word_value, *f));
      }
      feed_mm_min_ = *f;
    } else if ((w.rfind("DL", 0) == 0 || w.rfind("DR", 0) == 0) && w.size() > 2) {
      auto d = number(w.rfind("DR2", 0) == 0 ? 3 : 2);
      if (!d) return Unexpected{d.error()};
      if (*d != 0.0 && w[1] == 'L') {
        warn(ln, col,
             fmt::format("TOOL CALL {}: the tool length delta is not applied (rotsync "
                         "uses the machine file's tool)",
                         quote(w)));
      }
    }
  }
  tool_note(ln, kcol, shown);
  return {};
}

Result<void> Reader::heidenhain_m140(const Block& b, int col) {
  const int ln = b.line;
  if (!b.geo.m140_mb) return error(ln, col, "M140 needs MB <distance> or MB MAX");
  double mm = *b.geo.m140_mb * (inch_ ? k_mm_per_inch : 1.0);
  if (std::isinf(mm)) {  // MB MAX: along the tool axis until a linear axis reaches its travel
    const std::array<double, 5> now = machine_axes();
    const Pose pose = kinematics::forward(pm_, Axes5{{now[0], now[1], now[2], now[3], now[4]}});
    const Vec3 lin0 = kinematics::linear_for(pm_, pose.tip, now[3], now[4]);
    const Vec3 dir =
        kinematics::linear_for(pm_, pose.tip + pose.orientation, now[3], now[4]) - lin0;
    mm = std::numeric_limits<double>::infinity();
    for (int j = 0; j < 3; ++j) {
      const auto& ax = m_.linear[static_cast<std::size_t>(j)];
      if (std::abs(dir[j]) < 1e-12) continue;
      mm = std::min(mm, ((dir[j] > 0.0 ? ax.max_mm : ax.min_mm) - lin0[j]) / dir[j]);
    }
    if (!std::isfinite(mm)) {
      return error(ln, col,
                   "M140 MB MAX: the machine file sets no travel limit along the tool axis");
    }
    mm = std::max(0.0, mm - 1e-9);  // onto the limit, not past it by rounding
  }
  mode(
      ln, col,
      fmt::format(
          "M140 MB {}: retraction by {:g} mm along the tool axis, {}",
          std::isinf(*b.geo.m140_mb) ? std::string("MAX") : fmt::format("{:g}", *b.geo.m140_mb), mm,
          b.geo.m140_feed ? fmt::format("at F{:g}", *b.geo.m140_feed)
                          : std::string("at FMAX (no F)")));
  if (mm <= 0.0) return {};
  return retract_along_tool(b, mm, b.geo.m140_feed, col);
}

void Reader::note_feed_move(int line) {
  if (exact_stop_mode_ || !blend_tol_) return;
  if (!min_tol_ || *blend_tol_ < min_tol_->mm) min_tol_ = TolUse{*blend_tol_, line};
  if (!max_tol_ || *blend_tol_ > max_tol_->mm) max_tol_ = TolUse{*blend_tol_, line};
  if (blend_rot_tol_ && (!min_rot_tol_ || *blend_rot_tol_ < *min_rot_tol_))
    min_rot_tol_ = blend_rot_tol_;
}

void Reader::finish_modes() {
  if (min_tol_) prog_.tolerance_mm = min_tol_->mm;
  prog_.rotary_tolerance_rad = min_rot_tol_;
  if (min_tol_ && max_tol_ && max_tol_->mm > min_tol_->mm) {
    warn(max_tol_->line, 0,
         fmt::format("the program's feed moves run under tolerances from {:g} mm (line {}) to "
                     "{:g} mm (here); the planned scheme takes one for the whole path, the "
                     "smallest",
                     min_tol_->mm, min_tol_->line, max_tol_->mm));
  }
}

}  // namespace rotsync::nc::detail
