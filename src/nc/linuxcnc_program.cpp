#include "rotsync/nc/linuxcnc_program.hpp"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <optional>

#include "rotsync/io/read_file.hpp"
#include "rotsync/types.hpp"

namespace rotsync::nc {
namespace {

struct Word {
  char letter = 0;
  double value = 0.0;
  int column = 0;
};

/// Split a line into words; comments "( )" and ";" dropped. Error on malformed numbers.
Result<std::vector<Word>> words_of(std::string_view line, const std::string& file, int line_no) {
  std::vector<Word> out;
  std::size_t i = 0;
  const auto at = [&](std::size_t k) { return SourcePos{file, line_no, static_cast<int>(k) + 1}; };
  while (i < line.size()) {
    const char ch = line[i];
    if (std::isspace(static_cast<unsigned char>(ch))) {
      ++i;
    } else if (ch == '(') {
      const auto close = line.find(')', i);
      if (close == std::string_view::npos) {
        return fail(ErrorCode::Parse, "comment without ')'", at(i));
      }
      i = close + 1;
    } else if (ch == ';') {
      break;
    } else if (std::isalpha(static_cast<unsigned char>(ch))) {
      const std::size_t start = i++;
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      std::size_t j = i;
      if (j < line.size() && (line[j] == '+' || line[j] == '-')) ++j;
      while (j < line.size() &&
             (std::isdigit(static_cast<unsigned char>(line[j])) || line[j] == '.')) {
        ++j;
      }
      std::string num(line.substr(i, j - i));
      if (!num.empty() && num[0] == '+') num.erase(0, 1);
      double v = 0.0;
      auto [p, ec] = std::from_chars(num.data(), num.data() + num.size(), v);
      if (num.empty() || ec != std::errc() || p != num.data() + num.size() || !std::isfinite(v)) {
        return fail(ErrorCode::Parse,
                    fmt::format("'{}' needs a number (expressions and parameters are not "
                                "modelled)",
                                ch),
                    at(start));
      }
      out.push_back({static_cast<char>(std::toupper(static_cast<unsigned char>(ch))), v,
                     static_cast<int>(start) + 1});
      i = j;
    } else {
      return fail(ErrorCode::Parse, fmt::format("unexpected '{}'", ch), at(i));
    }
  }
  return out;
}

/// Largest G/M code number read (LinuxCNC's are below 1000; M100-M199 are user codes).
constexpr double k_max_code = 10000.0;
/// Largest tool number or H word (LinuxCNC's tool numbers are ints; rotsync caps them).
constexpr double k_max_tool = 99999999.0;

/// What one block (line) asks for, before it is applied in LinuxCNC's order of execution.
struct Block {
  std::array<std::optional<double>, 6> axis{};
  std::array<int, 6> axis_column{};
  std::optional<int> motion;
  std::optional<double> feed, p, h, l, q, r;
  std::array<std::optional<double>, 3> ijk{};  ///< I J K
  std::array<int, 3> ijk_column{};
  int p_column = 0, l_column = 0, h_column = 0, r_column = 0, motion_column = 0;
  std::optional<int> plane;          ///< 0 (G17), 1 (G18), 2 (G19)
  std::optional<bool> arc_absolute;  ///< G90.1 / G91.1
  bool g43 = false, g49 = false, g64 = false, m6 = false, g4 = false, g10 = false;
  std::optional<int> g92;     ///< 920, 921, 922, 923
  std::optional<int> origin;  ///< 1..9: G54..G59.3
  std::optional<LinuxcncTerm> term;
  std::optional<bool> absolute;
  std::optional<int> tool;  ///< T
  int spindle = 0;          ///< motion commands of S and M3 M4 M5
  int coolant_io = 0;       ///< iocontrol commands of M7 M8 M9
  std::optional<int> stop;  ///< M0 (0) or M1 (1)
  bool end = false;
  int g4_column = 0, g10_column = 0, g92_column = 0, m6_column = 0, stop_column = 0;
  int first_buster_column = 0;
};

class Reader {
 public:
  Reader(const std::string& file, const LinuxcncConfig& cfg, const std::array<double, 6>& start)
      : file_(file), cfg_(cfg), world_(start), tool_length_(cfg.tool_length) {
    prog_.tcp = cfg.kins == LinuxcncKins::XyzbcTrt;  // the startup kinematics
    prog_.file = file;
    prog_.start = start;
  }

  Result<LinuxcncProgram> read(std::string_view text);

 private:
  Result<void> parse_block(const std::vector<Word>& ws, Block& b);
  /// A G or M word `w` of code `c` (in tenths) into `b`.
  Result<void> parse_g(int c, const Word& w, Block& b);
  Result<void> parse_m(int c, const Word& w, Block& b);
  Result<void> apply(const Block& b);
  Result<void> apply_g10(const Block& b);
  void apply_g92(const Block& b);
  Result<void> apply_move(const Block& b);
  [[nodiscard]] bool joins(const std::array<double, 6>& end) const;
  Result<void> arc_of(const Block& b, LinuxcncMove& mv);
  void bust(int column, double wait_s, const std::string& why);

  [[nodiscard]] Unexpected unsupported(const Word& w, const std::string& what) const {
    return fail(ErrorCode::Unsupported,
                fmt::format("{}{:g}: {} is not modelled by rotsync's LinuxCNC control", w.letter,
                            w.value, what),
                {file_, line_no_, w.column});
  }
  /// A G or M word's code in tenths (G61.1 = 611); beyond 10 000 it is refused at its column.
  [[nodiscard]] Result<int> code_of(const Word& w, const char* what) const {
    if (!(std::abs(w.value) < k_max_code)) return unsupported(w, what);
    return static_cast<int>(std::lround(w.value * 10.0));
  }
  [[nodiscard]] Unexpected bad(int column, const std::string& what) const {
    return fail(ErrorCode::InvalidArgument, what, {file_, line_no_, column});
  }
  /// Offset of axis i from program to world coordinates (work offsets, G92, tool length).
  [[nodiscard]] double offset(std::size_t i) const {
    return g5x_[static_cast<std::size_t>(origin_)][i] + (g92_on_ ? g92_[i] : 0.0) +
           (i == 2 ? tool_offset_ : 0.0);
  }

  std::string file_;
  const LinuxcncConfig& cfg_;
  LinuxcncProgram prog_;
  std::array<double, 6> world_;  ///< planner position (world, tool length offset in Z)
  std::map<int, double> tool_length_;
  std::array<std::array<double, 6>, 10> g5x_{};  ///< G54..G59.3 at 1..9
  int origin_ = 1;
  std::array<double, 6> g92_{};
  bool g92_on_ = false;
  double tool_offset_ = 0.0;
  bool absolute_ = true;
  bool rapid_mode_ = true;
  int motion_mode_ = 0;        ///< 0 1 2 3: G0 G1 G2 G3
  int plane_ = 0;              ///< 0 G17, 1 G18, 2 G19
  bool arc_absolute_ = false;  ///< G90.1 (LinuxCNC starts in G91.1)
  bool have_motion_mode_ = false;
  double feed_ = 0.0;  // mm/s (deg/s)
  LinuxcncTerm term_ = LinuxcncTerm::Blend;
  double tolerance_ = 0.0;
  double naivecam_ = 0.0;  ///< G64 Q (P where Q is not given)
  /// The naive CAM detector's chain: the end points of the straight feed moves joined into
  /// the last move, and where that move starts (empty: no chain open).
  std::vector<std::array<double, 3>> chain_;
  std::array<double, 3> chain_start_{};
  int prepared_tool_ = 0;
  int tool_in_spindle_ = 0;
  bool ended_ = false;
  int line_no_ = 0;
  bool pending_break_ = true;  ///< the next move is queued from an empty queue
  double pending_wait_s_ = 0.0;
  /// The busters' warnings: kept if a move follows them (before the first move, or after
  /// the last, they change no motion).
  std::vector<Diagnostic> pending_warnings_;
};

Result<void> Reader::parse_g(int c, const Word& w, Block& b) {
  switch (c) {
    case 0:
    case 10:
    case 20:
    case 30:
      b.motion = c / 10, b.motion_column = w.column;
      break;
    case 170:
    case 180:
    case 190:
      b.plane = (c - 170) / 10;
      break;
    case 901:
    case 911:
      b.arc_absolute = c == 901;
      break;
    case 210:
    case 400:
    case 800:
    case 940:
      break;  // mm, no cutter compensation, no canned cycle, feed per minute
    case 40:
      b.g4 = true, b.g4_column = w.column;
      break;
    case 100:
      b.g10 = true, b.g10_column = w.column;
      break;
    case 430:
      b.g43 = true;
      break;
    case 490:
      b.g49 = true;
      break;
    case 540:
    case 550:
    case 560:
    case 570:
    case 580:
    case 590:
      b.origin = c / 10 - 53;
      break;
    case 591:
    case 592:
    case 593:
      b.origin = 6 + (c - 590);
      break;
    case 610:
      b.term = LinuxcncTerm::Exact;
      break;  // G61: exact path
    case 611:
      b.term = LinuxcncTerm::Stop;
      break;  // G61.1: exact stop
    case 640:
      b.g64 = true;
      break;
    case 900:
      b.absolute = true;
      break;
    case 910:
      b.absolute = false;
      break;
    case 920:
    case 921:
    case 922:
    case 923:
      b.g92 = c, b.g92_column = w.column;
      break;
    case 200:
      return unsupported(w, "inch units");
    default:
      return unsupported(w, "this G code");
  }
  return {};
}

Result<void> Reader::parse_m(int c, const Word& w, Block& b) {
  // M codes ×10 (M3 -> 30); M428/M429 are the stock configuration's switchkins remaps.
  if (c == 0 || c == 10) {
    b.stop = c / 10, b.stop_column = w.column;
  } else if (c == 20 || c == 300) {
    b.end = true;
  } else if (c == 30 || c == 40 || c == 50) {
    b.spindle += 1;
  } else if (c == 70 || c == 80) {
    b.coolant_io += 1;
  } else if (c == 90) {
    b.coolant_io += 2;  // mist off and flood off
  } else if (c == 60) {
    b.m6 = true, b.m6_column = w.column;
  } else if (c == 4280 || c == 4290) {
    if (!prog_.moves.empty()) return unsupported(w, "switching kinematics after the first move");
    if (!cfg_.switchable) return unsupported(w, "switching kinematics without xyzbc-trt-kins");
    // The stock remaps: M428 sets switchkins type 1, M429 type 0 (the startup kinematics,
    // identity with sparm=identityfirst).
    prog_.tcp = (c == 4280) == (cfg_.kins == LinuxcncKins::Identity);
  } else {
    return unsupported(w, "this M code");
  }
  if (c != 20 && c != 300 && c != 4280 && c != 4290 && b.first_buster_column == 0) {
    b.first_buster_column = w.column;
  }
  return {};
}

Result<void> Reader::parse_block(const std::vector<Word>& ws, Block& b) {
  const std::string axes = "XYZABC";
  for (const Word& w : ws) {
    switch (w.letter) {
      case 'N':
        break;
      case 'G':
      case 'M': {
        const bool g = w.letter == 'G';
        const auto code = code_of(w, g ? "this G code" : "this M code");
        if (!code) return Unexpected{code.error()};
        ROTSYNC_TRY(g ? parse_g(*code, w, b) : parse_m(*code, w, b));
        break;
      }
      case 'F':
        b.feed = w.value;
        break;
      case 'S':
        b.spindle += 1;
        if (b.first_buster_column == 0) b.first_buster_column = w.column;
        break;
      case 'T':
        if (w.value < 0.0 || w.value > k_max_tool || w.value != std::floor(w.value)) {
          return bad(w.column, fmt::format("T{:g}: a tool number must be an integer in [0, {:g}]",
                                           w.value, k_max_tool));
        }
        b.tool = static_cast<int>(w.value);
        if (b.first_buster_column == 0) b.first_buster_column = w.column;
        break;
      case 'H':
        b.h = w.value, b.h_column = w.column;
        break;
      case 'P':
        b.p = w.value, b.p_column = w.column;
        break;
      case 'L':
        b.l = w.value, b.l_column = w.column;
        break;
      case 'Q':
        b.q = w.value;
        break;
      case 'R':
        b.r = w.value, b.r_column = w.column;
        break;
      case 'I':
      case 'J':
      case 'K': {
        const auto k = static_cast<std::size_t>(w.letter - 'I');
        b.ijk[k] = w.value, b.ijk_column[k] = w.column;
        break;
      }
      default: {
        const auto i = axes.find(w.letter);
        if (i == std::string::npos) return unsupported(w, "this word");
        if (!cfg_.axis[i].present) return unsupported(w, "an axis missing from [TRAJ]COORDINATES");
        b.axis[i] = w.value;
        b.axis_column[i] = w.column;
      }
    }
  }
  return {};
}

void Reader::bust(int column, double wait_s, const std::string& why) {
  pending_break_ = true;
  chain_.clear();
  pending_wait_s_ += wait_s;
  pending_warnings_.push_back({SourcePos{file_, line_no_, column}, why});
}

Result<void> Reader::apply_g10(const Block& b) {
  const int l = b.l ? static_cast<int>(*b.l) : -1;
  if (!b.l || *b.l != l || (l != 1 && l != 2 && l != 10 && l != 20)) {
    return bad(b.l_column ? b.l_column : b.g10_column,
               "G10 needs L1, L2, L10 or L20 (the ones rotsync models)");
  }
  if (!b.p || *b.p != std::floor(*b.p) || *b.p < 0.0 ||
      *b.p > (l <= 2 || l == 20 ? 9 : k_max_tool)) {
    return bad(b.p_column ? b.p_column : b.g10_column,
               fmt::format("G10 L{} needs P, an integer ({})", l,
                           l == 1 || l == 10 ? "the tool number" : "0-9: the coordinate system"));
  }
  const int p = static_cast<int>(*b.p);
  if (l == 1 || l == 10) {
    for (std::size_t i = 0; i < 6; ++i) {
      if (b.axis[i] && i != 2) {
        return bad(b.axis_column[i], "G10 L1/L10: only the tool length (Z) is modelled");
      }
    }
    if (!tool_length_.count(p)) {
      return bad(b.p_column, fmt::format("G10 L{} P{}: tool {} is not in the tool table", l, p, p));
    }
    if (b.axis[2]) {
      // L10: the length that makes the current position Z in the current coordinates.
      tool_length_[p] = l == 1 ? *b.axis[2] : world_[2] - (offset(2) - tool_offset_) - *b.axis[2];
    }
    return {};
  }
  const int sys = p == 0 ? origin_ : p;
  for (std::size_t i = 0; i < 6; ++i) {
    if (!b.axis[i]) continue;
    // L20: the origin that makes the current position the value given.
    g5x_[static_cast<std::size_t>(sys)][i] =
        l == 2 ? *b.axis[i]
               : world_[i] - (i == 2 ? tool_offset_ : 0.0) - (g92_on_ ? g92_[i] : 0.0) - *b.axis[i];
  }
  return {};
}

void Reader::apply_g92(const Block& b) {
  switch (*b.g92) {
    case 920:  // the current position gets the values given (other axes: offset 0 if off)
      if (!g92_on_) g92_ = {};
      for (std::size_t i = 0; i < 6; ++i) {
        if (!b.axis[i]) continue;
        g92_[i] = world_[i] - g5x_[static_cast<std::size_t>(origin_)][i] -
                  (i == 2 ? tool_offset_ : 0.0) - *b.axis[i];
      }
      g92_on_ = true;
      break;
    case 921:
      g92_on_ = false, g92_ = {};
      break;  // off, parameters reset
    case 922:
      g92_on_ = false;
      break;  // off, parameters kept
    default:
      g92_on_ = true;
      break;  // G92.3: back on from the parameters
  }
}

/// emccanon's naive CAM detector (see_segment, linkable): under G64 with a Q (or P)
/// tolerance a straight feed move joins the chain of those before it (no feed, mode or
/// rotary change, no stop between them) when every point of the chain lies within the
/// tolerance of the line from the chain's start to its end; LinuxCNC then sends one move.
bool Reader::joins(const std::array<double, 6>& end) const {
  if (chain_.empty() || chain_.size() > 100) return false;
  if (end[3] != world_[3] || end[4] != world_[4] || end[5] != world_[5]) return false;
  const std::array<double, 3>& b = chain_start_;
  if (end[0] == b[0] && end[1] == b[1] && end[2] == b[2]) return false;
  const std::array<double, 3> m{end[0] - b[0], end[1] - b[1], end[2] - b[2]};
  const double mm = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
  for (const auto& pt : chain_) {
    double mp = 0.0;
    for (std::size_t k = 0; k < 3; ++k) mp += m[k] * (pt[k] - b[k]);
    const double t0 = std::clamp(mp / mm, 0.0, 1.0);
    double d2 = 0.0;
    for (std::size_t k = 0; k < 3; ++k) {
      const double d = pt[k] - (b[k] + t0 * m[k]);
      d2 += d * d;
    }
    if (std::sqrt(d2) > naivecam_) return false;
  }
  return true;
}

Result<void> Reader::apply_move(const Block& b) {
  bool moves = false;
  for (const auto& t : b.axis) moves = moves || t.has_value();
  const bool arc = motion_mode_ >= 2;
  const bool centre = b.r || b.ijk[0] || b.ijk[1] || b.ijk[2];
  if (arc && centre) moves = true;  // a full circle may have no axis words
  if (!moves || b.g10 || b.g92) return {};
  if (!have_motion_mode_) return bad(1, "axis words without G0, G1, G2 or G3 before them");
  if (!rapid_mode_ && !(feed_ > 0.0)) {
    return bad(1, fmt::format("G{} without a feed (F) > 0", motion_mode_));
  }
  LinuxcncMove mv;
  mv.line = line_no_;
  mv.rapid = rapid_mode_;
  // Program coordinates = world - offsets; unprogrammed axes stay in place.
  std::array<double, 6> end = world_;
  for (std::size_t i = 0; i < 6; ++i) {
    if (!b.axis[i]) continue;
    const double prog = world_[i] - offset(i);
    end[i] = (absolute_ ? *b.axis[i] : prog + *b.axis[i]) + offset(i);
  }
  mv.end = end;
  if (arc) ROTSYNC_TRY(arc_of(b, mv));
  const bool straight_feed = !arc && !rapid_mode_;
  if (straight_feed && joins(end)) {  // the naive CAM detector extends the last move
    prog_.moves.back().end = end;
    prog_.moves.back().line = line_no_;
    chain_.push_back({end[0], end[1], end[2]});
    world_ = end;
    return {};
  }
  chain_.clear();
  const bool abc_changed = end[3] != world_[3] || end[4] != world_[4] || end[5] != world_[5];
  if (straight_feed && !abc_changed && term_ == LinuxcncTerm::Blend && naivecam_ > 0.0) {
    chain_start_ = {world_[0], world_[1], world_[2]};
    chain_.push_back({end[0], end[1], end[2]});
  }
  mv.feed = feed_;
  mv.term = term_;
  mv.tolerance_mm = tolerance_;
  mv.tool_offset_mm = tool_offset_;
  mv.queue_start = pending_break_;
  mv.wait_s = prog_.moves.empty() ? 0.0 : pending_wait_s_;
  if (!prog_.moves.empty()) {
    prog_.warnings.insert(prog_.warnings.end(), pending_warnings_.begin(), pending_warnings_.end());
  }
  pending_warnings_.clear();
  pending_break_ = false;
  pending_wait_s_ = 0.0;
  prog_.moves.push_back(mv);
  world_ = end;
  return {};
}

/// rs274ngc's arc centre (arc_data_ijk / arc_data_r) and turn, in the program coordinates
/// of the active plane, then the centre in world coordinates as emccanon's ARC_FEED passes it
/// to the planner. Tolerances: LinuxCNC's defaults in mm (RADIUS_TOLERANCE_MM,
/// [RS274NGC]CENTER_ARC_RADIUS_TOLERANCE_MM, SPIRAL_RELATIVE_TOLERANCE).
Result<void> Reader::arc_of(const Block& b, LinuxcncMove& mv) {
  constexpr double k_radius_tol = 0.00005 * 25.4;
  const double spiral_abs_tol = cfg_.center_arc_radius_tolerance_mm;
  constexpr double k_spiral_rel_tol = 0.001;
  constexpr std::array<std::array<std::size_t, 3>, 3> k_axes{{{0, 1, 2}, {2, 0, 1}, {1, 2, 0}}};
  const auto& ax = k_axes[static_cast<std::size_t>(plane_)];
  const int g = motion_mode_;
  const int col = b.motion_column ? b.motion_column : 1;
  static constexpr std::array<const char*, 3> k_plane{"G17", "G18", "G19"};
  if (b.ijk[ax[2]]) {
    return bad(b.ijk_column[ax[2]],
               fmt::format("{} in {}: the arc's centre is in the plane", "IJK"[ax[2]],
                           k_plane[static_cast<std::size_t>(plane_)]));
  }
  int turns = 1;
  if (b.p) {
    if (*b.p < 1.0 || *b.p > 1e4 || *b.p != std::floor(*b.p)) {
      return bad(b.p_column, "P of G2/G3 (turns) must be an integer in [1, 10000]");
    }
    turns = static_cast<int>(*b.p);
  }
  const double c1 = world_[ax[0]] - offset(ax[0]), c2 = world_[ax[1]] - offset(ax[1]);
  const double e1 = mv.end[ax[0]] - offset(ax[0]), e2 = mv.end[ax[1]] - offset(ax[1]);
  double m1 = 0.0, m2 = 0.0;  // the centre
  if (b.r) {
    if (b.ijk[ax[0]] || b.ijk[ax[1]]) return bad(b.r_column, "G2/G3 with both R and I J K");
    if (e1 == c1 && e2 == c2) {
      return bad(b.r_column, "an R arc needs an end point other than its start");
    }
    const double ar = std::abs(*b.r);
    const double h1 = (e1 + c1) / 2.0, h2 = (e2 + c2) / 2.0;
    double half = std::hypot(h1 - e1, h2 - e2);
    if (half - ar > k_radius_tol) return bad(b.r_column, "R is too small to reach the end point");
    if (half / ar > 1.0 - 1e-12) half = ar;  // rs274ngc's TINY: a semicircle
    const bool right = (g == 2) == (*b.r > 0.0);
    const double theta = std::atan2(e2 - c2, e1 - c1) + (right ? -1.0 : 1.0) * (k_pi / 2.0);
    const double off = ar * std::cos(std::asin(half / ar));
    m1 = h1 + off * std::cos(theta);
    m2 = h2 + off * std::sin(theta);
  } else {
    if (!b.ijk[ax[0]] || !b.ijk[ax[1]]) {
      if (arc_absolute_) {
        return bad(col, fmt::format("G{} under G90.1 needs both {} and {}", g, "IJK"[ax[0]],
                                    "IJK"[ax[1]]));
      }
      if (!b.ijk[ax[0]] && !b.ijk[ax[1]]) {
        return bad(col, fmt::format("G{} needs {} or {}, or R", g, "IJK"[ax[0]], "IJK"[ax[1]]));
      }
    }
    const double i1 = b.ijk[ax[0]].value_or(0.0), i2 = b.ijk[ax[1]].value_or(0.0);
    m1 = arc_absolute_ ? i1 : c1 + i1;
    m2 = arc_absolute_ ? i2 : c2 + i2;
    const double r1 = std::hypot(m1 - c1, m2 - c2), r2 = std::hypot(m1 - e1, m2 - e2);
    if (r1 < k_radius_tol || r2 < k_radius_tol) return bad(col, "a zero-radius arc");
    const double err = std::abs(r1 - r2);
    if (err > 100.0 * spiral_abs_tol ||
        (err / std::max(r1, r2) > k_spiral_rel_tol && err > spiral_abs_tol)) {
      return bad(col, fmt::format("the radius to the arc's end ({:.4f}) differs from the radius "
                                  "to its start ({:.4f}) by more than LinuxCNC allows",
                                  r2, r1));
    }
  }
  if (plane_ == 0 && term_ == LinuxcncTerm::Blend && naivecam_ > 0.0) {
    // emccanon's chord_deviation: an XY arc within G64 Q of its chord becomes two lines.
    double th1 = std::atan2(c2 - m2, c1 - m1), th2 = std::atan2(e2 - m2, e1 - m1);
    for (int k = 0; k < 2; ++k) {
      const double dth = th2 - th1;
      if (g == 2 && dth >= -1e-5) th2 -= 2.0 * k_pi;
      if (g == 3 && dth <= 1e-5) th2 += 2.0 * k_pi;
    }
    const double dev = std::hypot(c1 - m1, c2 - m2) * (1.0 - std::cos(std::abs(th2 - th1) / 2.0));
    if (dev < naivecam_) {
      prog_.warnings.push_back(
          {SourcePos{file_, line_no_, col},
           fmt::format("G{} within G64 Q{:g} of its chord: LinuxCNC's naive CAM detector makes "
                       "it two lines, and may join them with their neighbours, which rotsync "
                       "does not model; it runs the arc",
                       g, naivecam_)});
    }
  }
  mv.arc = true;
  mv.rotation = g == 3 ? turns : -turns;
  mv.center[ax[0]] = m1 + offset(ax[0]);
  mv.center[ax[1]] = m2 + offset(ax[1]);
  mv.center[ax[2]] = mv.end[ax[2]];
  mv.normal = {};
  mv.normal[ax[2]] = 1.0;
  return {};
}

/// One block in LinuxCNC's order of execution: F, S, T, M6, M3-M5, M7-M9, G4, G43/G49,
/// G54.., G61/G64, G90/G91, G10/G92, motion, M0/M1, M2/M30.
Result<void> Reader::apply(const Block& b) {
  const double io_ms = cfg_.io_cycle_s * 1e3;
  if (b.feed) {
    if (*b.feed / 60.0 != feed_) chain_.clear();  // SET_FEED_RATE flushes a changed feed
    feed_ = *b.feed / 60.0;
  }
  const double cycle = cfg_.servo_period_s;  // one motion command is read per servo cycle
  // The task sees motion stop at its next cycle: with a task cycle longer than the servo
  // period the rest is longer by up to 1.3 task cycles (measured at 10 ms: 0-10 cycles more;
  // at 100 ms: 17-129 cycles more).
  const std::string task_note =
      cfg_.task_cycle_s > 1.5 * cycle
          ? fmt::format(" (with [TASK]CYCLE_TIME {:g} ms, up to 1.3 task cycles more)",
                        cfg_.task_cycle_s * 1e3)
          : std::string();
  if (b.spindle > 0) {
    bust(b.first_buster_column, b.spindle * cycle,
         fmt::format("a spindle command: LinuxCNC's task stops motion and sends it ({} motion "
                     "command(s)); it takes a cycle or two more or less from run to run, and "
                     "longer with spindle-at-speed in the HAL; rotsync assumes {} cycles of rest{}",
                     b.spindle, linuxcnc_task_reaction_cycles(cfg_) + b.spindle, task_note));
  }
  if (b.tool) {
    prepared_tool_ = *b.tool;
    bust(b.first_buster_column, cfg_.io_cycle_s,
         fmt::format("T{}: LinuxCNC's task waits for iocontrol to prepare the tool (0 to {:g} "
                     "ms, [EMCIO]CYCLE_TIME, and whatever the HAL's tool-prepared takes); "
                     "rotsync stops and assumes {:g} ms",
                     *b.tool, io_ms, io_ms));
  }
  if (b.m6) {
    tool_in_spindle_ = prepared_tool_;
    bust(b.m6_column, 2.0 * cfg_.io_cycle_s,
         fmt::format("M6: LinuxCNC's task stops motion and waits for iocontrol's tool change "
                     "(two of its cycles of up to {:g} ms, and the HAL's tool-changed); rotsync "
                     "assumes {:g} ms",
                     io_ms, 2.0 * io_ms));
  }
  if (b.coolant_io > 0) {
    bust(b.first_buster_column, b.coolant_io * cfg_.io_cycle_s,
         fmt::format("a coolant command: LinuxCNC's task stops motion and waits for iocontrol "
                     "({} command(s) of 0 to {:g} ms, [EMCIO]CYCLE_TIME); rotsync assumes {:g} ms",
                     b.coolant_io, io_ms, b.coolant_io * io_ms));
  }
  if (b.g4) {
    if (!b.p || *b.p < 0.0 || *b.p > 1e5)
      return bad(b.g4_column, "G4 needs P, seconds in [0, 1e5]");
    bust(b.g4_column, *b.p + cycle,
         fmt::format("G4 P{:g}: LinuxCNC's task stops motion and waits {:g} s plus its reaction "
                     "time (a cycle more or less from run to run); rotsync assumes {:g} s{}",
                     *b.p, *b.p,
                     *b.p + static_cast<double>(linuxcnc_task_reaction_cycles(cfg_) + 1) * cycle,
                     task_note));
  }
  if (b.g49) tool_offset_ = 0.0;
  if (b.g43) {
    if (b.h && (*b.h < 0.0 || *b.h > k_max_tool || *b.h != std::floor(*b.h))) {
      return bad(b.h_column, fmt::format("H{:g}: a tool number must be an integer in [0, {:g}]",
                                         *b.h, k_max_tool));
    }
    const int t = b.h ? static_cast<int>(*b.h) : tool_in_spindle_;
    auto it = tool_length_.find(t);
    if (it == tool_length_.end()) {
      return bad(1,
                 fmt::format("G43 with tool {}: it is not in the tool table of {}", t, cfg_.file));
    }
    tool_offset_ = it->second;
  }
  if (b.g43 || b.g49) {  // EMC_TRAJ_SET_OFFSET waits for motion, then goes to it
    bust(1, cycle,
         fmt::format("{}: LinuxCNC's task stops motion and sends the tool length offset; the "
                     "rest takes a cycle more or less from run to run; rotsync assumes {} cycles{}",
                     b.g43 ? "G43" : "G49", linuxcnc_task_reaction_cycles(cfg_) + 1, task_note));
  }
  const auto offsets = [&](int column, const char* what) {  // EMC_TRAJ_SET_G5X / G92
    bust(column, 0.0,
         fmt::format("{}: LinuxCNC's task stops motion to apply the offsets; the rest takes a "
                     "cycle more or less from run to run; rotsync assumes {} cycles{}",
                     what, linuxcnc_task_reaction_cycles(cfg_), task_note));
  };
  if (b.origin && *b.origin != origin_) {  // selecting the active system sends nothing
    origin_ = *b.origin;
    offsets(1, "a coordinate system (G54-G59.3)");
  }
  if (b.term || b.g64) chain_.clear();  // SET_MOTION_CONTROL_MODE flushes
  if (b.term) term_ = *b.term;
  if (b.g64) {
    term_ = LinuxcncTerm::Blend;
    tolerance_ = b.p.value_or(0.0);
    naivecam_ = b.q.value_or(tolerance_);
  }
  if (b.absolute) absolute_ = *b.absolute;
  if (b.g10) {
    ROTSYNC_TRY(apply_g10(b));
    // L1/L10 change the tool table (iocontrol); L2/L20 send the offsets only for the active
    // coordinate system.
    const int l = static_cast<int>(*b.l), p = static_cast<int>(*b.p);
    if (l == 1 || l == 10 || p == 0 || p == origin_) offsets(b.g10_column, "G10");
  }
  if (b.g92) {
    apply_g92(b);
    offsets(b.g92_column, "G92");
  }
  if (b.plane) plane_ = *b.plane;
  if (b.arc_absolute) arc_absolute_ = *b.arc_absolute;
  if (b.motion) {
    rapid_mode_ = *b.motion == 0;
    motion_mode_ = *b.motion;
    have_motion_mode_ = true;
  }
  if (!(motion_mode_ >= 2) && (b.r || b.ijk[0] || b.ijk[1] || b.ijk[2])) {
    const int col =
        b.r ? b.r_column : std::max({b.ijk_column[0], b.ijk_column[1], b.ijk_column[2]});
    return bad(col, "I, J, K and R are read with G2 or G3 only");
  }
  ROTSYNC_TRY(apply_move(b));
  if (b.stop) {
    bust(b.stop_column, 0.0,
         *b.stop == 0 ? "M0: LinuxCNC pauses until the operator resumes; rotsync assumes an "
                        "immediate resume"
                      : "M1: LinuxCNC pauses here if optional stop is on, until the operator "
                        "resumes; rotsync assumes an immediate resume");
  }
  if (b.end) ended_ = true;
  return {};
}

Result<LinuxcncProgram> Reader::read(std::string_view text) {
  std::size_t pos = 0;
  while (pos < text.size() && !ended_) {
    const std::size_t nl = text.find('\n', pos);
    std::string_view line =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no_;
    std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    if (line[first] == '%') continue;
    if (line[first] == '/') continue;  // block delete on, as LinuxCNC starts
    auto ws = words_of(line, file_, line_no_);
    if (!ws) return Unexpected{ws.error()};
    Block b;
    ROTSYNC_TRY(parse_block(*ws, b));
    ROTSYNC_TRY(apply(b));
  }
  prog_.lines = static_cast<std::size_t>(line_no_);
  if (!ended_) {
    prog_.warnings.push_back(
        {SourcePos{file_, line_no_, 0}, "the program does not end with M2 or M30"});
  }
  return std::move(prog_);
}

}  // namespace

std::size_t linuxcnc_task_reaction_cycles(const LinuxcncConfig& cfg) {
  return 1 + static_cast<std::size_t>(
                 std::max(std::llround(cfg.task_cycle_s / cfg.servo_period_s), 0LL));
}

Result<LinuxcncProgram> read_linuxcnc_program(std::string_view text, const std::string& file,
                                              const LinuxcncConfig& cfg,
                                              const std::array<double, 6>& start) {
  Reader r(file, cfg, start);
  return r.read(text);
}

Result<LinuxcncProgram> read_linuxcnc_program_file(const std::filesystem::path& file,
                                                   const LinuxcncConfig& cfg,
                                                   const std::array<double, 6>& start) {
  auto text = read_linuxcnc_file(file, "the program");
  if (!text) return Unexpected{text.error()};
  return read_linuxcnc_program(*text, file.string(), cfg, start);
}

}  // namespace rotsync::nc
