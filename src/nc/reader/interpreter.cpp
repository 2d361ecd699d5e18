// The interpreter of the NC reader: what each G and M code means (one table each), and the
// modal state a block changes. See reader_impl.hpp for the reader's parts.

#include <algorithm>
#include <cmath>
#include <iterator>

#include "reader_impl.hpp"

namespace rotsync::nc::detail {

std::string g_name(int code10) {
  return code10 % 10 ? fmt::format("G{}.{}", code10 / 10, code10 % 10)
                     : fmt::format("G{}", code10 / 10);
}

namespace {

/// Dialects as bits, for the dialects in which a code is known.
constexpr unsigned bit(Dialect d) { return 1u << static_cast<unsigned>(d); }
constexpr unsigned k_fanuc = bit(Dialect::Fanuc), k_siemens = bit(Dialect::Siemens),
                   k_heidenhain = bit(Dialect::Heidenhain), k_linuxcnc = bit(Dialect::Linuxcnc);
constexpr unsigned k_all = k_fanuc | k_siemens | k_heidenhain | k_linuxcnc;

/// Modal groups other than motion, for the one-code-per-group rule of RS274 / ISO 6983.
enum class Group : std::uint8_t {
  None,
  Plane,
  Distance,
  ArcDistance,
  FeedMode,
  Units,
  CutterComp,
  ToolLength,
  WorkOffset,
  PathControl,
};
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

/// What a G code does.
enum class GKind : std::uint8_t {
  Motion,           ///< arg: MotionMode
  Dwell,            ///< G4
  ExactStopOnce,    ///< G9
  Plane,            ///< arg: Plane
  Units,            ///< arg: 1 inch, 0 mm
  Distance,         ///< arg: 1 absolute
  ArcDistance,      ///< arg: 1 absolute (G90.1)
  FeedMode,         ///< arg: 1 inverse time
  Ignore,           ///< no effect on the path (the controlled point is the tip anyway)
  Refuse,           ///< changes the path in a way the reader does not follow: `what` says how
  Unsupported,      ///< unknown with a specific reason (`what`)
  SmoothingMode,    ///< Fanuc look-ahead / smoothing: program state, recorded in Program::modes
  Tcp,              ///< arg: 1 tool vector (G43.5), 0 angles (G43.4)
  TcpCancel,        ///< G49
  ExactStopMode,    ///< exact stop mode on in the dialects of `arg` (a dialect mask), else off
  Blending,         ///< G64, G641..G645: exact stop mode off, recorded as a mode (modes.cpp)
  ExactStopWindow,  ///< Siemens G601 (arg 1), G602, G603: the exact stop's criterion
  MachineCoords,    ///< G53: the block's axis words are machine positions (machine_moves.cpp)
  RefReturn,        ///< G28 (arg 0), G30 (arg 1): reference point return (machine_moves.cpp)
  TiltedPlane,      ///< G68.2 (frames.cpp)
  ToolAxis,         ///< G53.1: rotary axes to the tilted plane's Z (frames.cpp)
  PlaneCancel,      ///< G69
};

struct GCode {
  int code10;  ///< code × 10 (G43.4 -> 434)
  Group group;
  GKind kind;
  unsigned arg = 0;
  unsigned dialects = k_all;  ///< where the code is known; elsewhere it is unknown
  const char* what = "";      ///< for Refuse and Unsupported; or a hint when unknown
};

// Sorted by code10 (checked at compile time below).
constexpr GCode k_g_codes[] = {
    {0, Group::None, GKind::Motion, static_cast<unsigned>(MotionMode::Rapid)},
    {10, Group::None, GKind::Motion, static_cast<unsigned>(MotionMode::Linear)},
    {20, Group::None, GKind::Motion, static_cast<unsigned>(MotionMode::ArcCw)},
    {30, Group::None, GKind::Motion, static_cast<unsigned>(MotionMode::ArcCcw)},
    {40, Group::None, GKind::Dwell},
    {50, Group::None, GKind::SmoothingMode, 0, k_fanuc},  // G5 high-speed machining
    {51, Group::None, GKind::SmoothingMode, 0, k_fanuc},  // G5.1 AI contour control
    {80, Group::None, GKind::SmoothingMode, 0, k_fanuc},  // G8 look-ahead
    {90, Group::None, GKind::ExactStopOnce},
    {100, Group::None, GKind::Refuse, 0, k_all, "coordinate system shift"},
    {150, Group::None, GKind::Ignore},  // polar coordinates off
    {170, Group::Plane, GKind::Plane, static_cast<unsigned>(Plane::XY)},
    {180, Group::Plane, GKind::Plane, static_cast<unsigned>(Plane::ZX)},
    {190, Group::Plane, GKind::Plane, static_cast<unsigned>(Plane::YZ)},
    {200, Group::Units, GKind::Units, 1, k_all & ~k_siemens, "Siemens units are G70/G71"},
    {210, Group::Units, GKind::Units, 0, k_all & ~k_siemens, "Siemens units are G70/G71"},
    {280, Group::None, GKind::RefReturn, 0},
    {300, Group::None, GKind::RefReturn, 1},
    {400, Group::CutterComp, GKind::Ignore},  // cutter compensation off
    {410, Group::CutterComp, GKind::Refuse, 0, k_all, "cutter radius compensation"},
    {420, Group::CutterComp, GKind::Refuse, 0, k_all, "cutter radius compensation"},
    {430, Group::ToolLength, GKind::Ignore},  // tool length offset: the tip is the controlled point
    {434, Group::ToolLength, GKind::Tcp, 0, k_fanuc},
    {435, Group::ToolLength, GKind::Tcp, 1, k_fanuc},
    {490, Group::ToolLength, GKind::TcpCancel},
    {510, Group::None, GKind::Refuse, 0, k_all, "rotation, tilted plane or scaling"},
    {511, Group::None, GKind::Refuse, 0, k_all, "rotation, tilted plane or scaling"},
    {520, Group::None, GKind::Refuse, 0, k_all, "coordinate system shift"},
    {530, Group::None, GKind::MachineCoords},
    {531, Group::None, GKind::ToolAxis},
    // Exact stop: Siemens G60; Fanuc G61 (LinuxCNC G61 is exact path, no stop); G61.1.
    {600, Group::PathControl, GKind::ExactStopMode, k_siemens},
    {610, Group::PathControl, GKind::ExactStopMode, k_fanuc | k_siemens | k_heidenhain},
    {611, Group::PathControl, GKind::ExactStopMode, k_all},
    {640, Group::PathControl, GKind::Blending},
    {650, Group::None, GKind::Refuse, 0, k_all, "macro call"},
    {660, Group::None, GKind::Refuse, 0, k_all, "macro call"},
    {661, Group::None, GKind::Refuse, 0, k_all, "macro call"},
    {680, Group::None, GKind::Refuse, 0, k_all, "rotation, tilted plane or scaling"},
    {681, Group::None, GKind::Refuse, 0, k_all, "rotation, tilted plane or scaling"},
    {682, Group::None, GKind::TiltedPlane},
    {683, Group::None, GKind::Refuse, 0, k_all, "rotation, tilted plane or scaling"},
    {690, Group::None, GKind::PlaneCancel},
    {700, Group::Units, GKind::Units, 1, k_siemens},
    {710, Group::Units, GKind::Units, 0, k_siemens},
    {800, Group::None, GKind::Ignore},  // canned cycle off
    {900, Group::Distance, GKind::Distance, 1},
    {901, Group::ArcDistance, GKind::ArcDistance, 1},
    {910, Group::Distance, GKind::Distance, 0},
    {911, Group::ArcDistance, GKind::ArcDistance, 0},
    {920, Group::None, GKind::Refuse, 0, k_all, "coordinate system shift"},
    {921, Group::None, GKind::Refuse, 0, k_all, "coordinate system shift"},
    {922, Group::None, GKind::Refuse, 0, k_all, "coordinate system shift"},
    {923, Group::None, GKind::Refuse, 0, k_all, "coordinate system shift"},
    {930, Group::FeedMode, GKind::FeedMode, 1},
    {940, Group::FeedMode, GKind::FeedMode, 0},
    {950, Group::FeedMode, GKind::Unsupported, 0, k_all,
     "G95 (feed per revolution) is not supported"},
    {5000, Group::WorkOffset, GKind::Ignore, 0, k_siemens},  // G500: settable frames off
    {6010, Group::None, GKind::ExactStopWindow, 1, k_siemens},
    {6020, Group::None, GKind::ExactStopWindow, 2, k_siemens},
    {6030, Group::None, GKind::ExactStopWindow, 3, k_siemens},
    {6410, Group::PathControl, GKind::Blending},
    {6420, Group::PathControl, GKind::Blending},
    {6430, Group::PathControl, GKind::Blending},
    {6440, Group::PathControl, GKind::Blending},
    {6450, Group::PathControl, GKind::Blending, 0, k_siemens},
    {7000, Group::Units, GKind::Units, 1, k_siemens},
    {7100, Group::Units, GKind::Units, 0, k_siemens},
};

/// Whether a code table is sorted by its member Key (find_in's binary search).
template <auto Key, class T, std::size_t N>
constexpr bool sorted_by(const T (&table)[N]) {
  return std::is_sorted(std::begin(table), std::end(table),
                        [](const T& a, const T& b) { return a.*Key < b.*Key; });
}

/// The entry of a table sorted by Key whose Key is `key`, or nullptr.
template <auto Key, class T, std::size_t N>
const T* find_in(const T (&table)[N], int key) {
  const T* it = std::lower_bound(std::begin(table), std::end(table), key,
                                 [](const T& x, int c) { return x.*Key < c; });
  return it != std::end(table) && (*it).*Key == key ? it : nullptr;
}

static_assert(sorted_by<&GCode::code10>(k_g_codes),
              "k_g_codes must be sorted by code10 (binary search)");

/// G54 to G59, G54.1 and G59.1 to G59.3, the work offsets: one entry for all, since the
/// program's coordinates are taken as the WCS whichever is selected.
constexpr int k_work_offsets[] = {540, 541, 550, 560, 570, 580, 590, 591, 592, 593};
constexpr GCode k_work_offset{0, Group::WorkOffset, GKind::Ignore};

const GCode* find_g(int code10) {
  if (std::find(std::begin(k_work_offsets), std::end(k_work_offsets), code10) !=
      std::end(k_work_offsets)) {
    return &k_work_offset;
  }
  return find_in<&GCode::code10>(k_g_codes, code10);
}

/// What an M code does.
enum class MKind : std::uint8_t {
  Ignore,        ///< spindle, coolant, tool change, optional stop: no effect on the path
  End,           ///< end of program (reading stops after the block)
  Tcp,           ///< tool center point control on (Heidenhain M128, LinuxCNC M428)
  TcpCancel,     ///< off (M129, M429: identity kinematics)
  Refuse,        ///< subprogram call or return
  MachineDatum,  ///< Heidenhain M91 (machine datum), M92 (M92 datum): machine_moves.cpp
  Retract,       ///< Heidenhain M140 MB: retraction along the tool axis (modes.cpp)
};

struct MCode {
  int code;
  MKind kind;
  unsigned dialects = k_all;
  const char* what = "subprogram call or return";  ///< for Refuse
};

// Sorted by code.
constexpr MCode k_m_codes[] = {
    {0, MKind::Ignore},
    {1, MKind::Ignore},
    {2, MKind::End},
    {3, MKind::Ignore},
    {4, MKind::Ignore},
    {5, MKind::Ignore},
    {6, MKind::Ignore},
    {7, MKind::Ignore},
    {8, MKind::Ignore},
    {9, MKind::Ignore},
    {17, MKind::End, k_siemens},
    {30, MKind::End},
    {91, MKind::MachineDatum, k_heidenhain},  // machine_moves.cpp
    {92, MKind::MachineDatum, k_heidenhain},
    {97, MKind::Refuse},
    {98, MKind::Refuse},
    {99, MKind::Refuse},
    {126, MKind::Ignore, k_heidenhain},  // rotary shortest path
    {127, MKind::Ignore, k_heidenhain},
    {128, MKind::Tcp, k_heidenhain},
    {129, MKind::TcpCancel, k_heidenhain},
    {140, MKind::Retract, k_heidenhain},
    // LinuxCNC switchable kinematics (remapped M codes of the xyz[ab]c-trt configs): M428
    // the machine's kinematics (TCP: programmed coordinates are the tool tip), M429
    // identity kinematics (programmed coordinates are the machine axes).
    {428, MKind::Tcp, k_linuxcnc},
    {429, MKind::TcpCancel, k_linuxcnc},
};

static_assert(sorted_by<&MCode::code>(k_m_codes),
              "k_m_codes must be sorted by code (binary search)");

const MCode* find_m(int code) { return find_in<&MCode::code>(k_m_codes, code); }

constexpr std::uint32_t letter_bit(char c) { return 1u << (c - 'A'); }
constexpr std::uint32_t k_axis_letters = letter_bit('X') | letter_bit('Y') | letter_bit('Z') |
                                         letter_bit('A') | letter_bit('B') | letter_bit('C');

}  // namespace

void Reader::tcp_on() {
  if (frame_) frame_tcp_ = true;  // stays on after the tilted plane's reset
  if (started_ && !tcp_) {
    tip_ = kinematics::forward_tip(pm_, Axes5{{lin_.x(), lin_.y(), lin_.z(), rot_[0], rot_[1]}});
  }
  tcp_ = true;
}

void Reader::tcp_off() {
  if (frame_) {  // in a tilted plane X Y Z stay the tool tip; off when the plane is reset
    frame_tcp_ = false;
    return;
  }
  if (tcp_) lin_ = kinematics::linear_for(pm_, tip_, rot_[0], rot_[1]);
  tcp_ = false;
}

Result<void> Reader::g_codes(const Block& b, BlockCodes& c) {
  const int ln = b.line;
  // Modal groups, in RS274 order of execution.
  std::array<int, std::size(k_group_names)> group_code{};
  group_code.fill(-1);
  for (int k = 0; k < b.ng; ++k) {
    const int g = b.g[static_cast<std::size_t>(k)].code10;
    const int col = b.g[static_cast<std::size_t>(k)].col;
    const GCode* code = find_g(g);
    if (code == nullptr) {
      ROTSYNC_TRY(unknown(ln, col, fmt::format("unknown G code '{}'", g_name(g))));
      continue;
    }
    if (code->group != Group::None) {
      const auto grp = static_cast<std::size_t>(code->group);
      int& prev = group_code[grp];
      if (prev >= 0 && prev != g) {
        // RS274/NGC (LinuxCNC) rejects this; Fanuc takes the last one: so does `lenient`.
        const std::string msg = fmt::format("{} and {} in one block: two codes of the {} group",
                                            g_name(prev), g_name(g), k_group_names[grp]);
        if (!opt_.lenient) return error(ln, col, msg + " (lenient reading takes the last one)");
        warn(ln, col, msg + ": the last one is taken");
      }
      prev = g;
    }
    if (!(code->dialects & bit(d_))) {
      ROTSYNC_TRY(unknown(ln, col,
                          fmt::format("unknown G code '{}' in {}{}", g_name(g), to_string(d_),
                                      *code->what ? fmt::format(" ({})", code->what) : "")));
      continue;
    }
    switch (code->kind) {
      case GKind::Motion: {
        const auto mo = static_cast<MotionMode>(code->arg);
        if (c.motion && *c.motion != mo) {
          return error(ln, col,
                       fmt::format("{} and {} in one block: two motion codes", g_name(g),
                                   g_name(c.motion_code)));
        }
        c.motion = mo;
        c.motion_col = col;
        c.motion_code = g;
        break;
      }
      case GKind::Dwell:
      case GKind::ExactStopOnce: {  // the block's one-shot flags, in GKind order
        static constexpr bool BlockCodes::*k_once[] = {&BlockCodes::dwell,
                                                       &BlockCodes::one_shot_stop};
        c.*k_once[static_cast<int>(code->kind) - static_cast<int>(GKind::Dwell)] = true;
        break;
      }
      case GKind::Plane:
        plane_ = static_cast<Plane>(code->arg);
        break;
      case GKind::Units:
      case GKind::Distance:
      case GKind::ArcDistance:
      case GKind::FeedMode: {  // the modal switches (arg 1: on), in GKind order
        static constexpr bool Reader::*k_modal[] = {&Reader::inch_, &Reader::absolute_,
                                                    &Reader::arc_abs_, &Reader::inverse_time_};
        this->*k_modal[static_cast<int>(code->kind) - static_cast<int>(GKind::Units)] =
            code->arg != 0;
        break;
      }
      case GKind::Ignore:
        break;
      case GKind::Refuse:
        ROTSYNC_TRY(refuse(ln, col, fmt::format("{} ({})", g_name(g), code->what)));
        break;
      case GKind::Unsupported:
        ROTSYNC_TRY(unknown(ln, col, code->what));
        break;
      case GKind::SmoothingMode:
        look_ahead_mode(b, g, col);
        break;
      case GKind::Tcp:
        tcp_on();
        tcp_vector_ = code->arg != 0;
        break;
      case GKind::TcpCancel:
        if (d_ != Dialect::Linuxcnc) tcp_off();  // LinuxCNC: world coordinates always
        tcp_vector_ = false;
        break;
      case GKind::MachineCoords:
      case GKind::TiltedPlane:
      case GKind::ToolAxis:  // done by special_move: its column
        c.*(code->kind == GKind::MachineCoords ? &BlockCodes::machine_col
            : code->kind == GKind::TiltedPlane ? &BlockCodes::plane_col
                                               : &BlockCodes::tool_axis_col) = col;
        break;
      case GKind::PlaneCancel:
        ROTSYNC_TRY(set_frame(b, std::nullopt, col));
        break;
      case GKind::RefReturn:
        c.ref_col = col;
        c.ref_which = static_cast<int>(code->arg);
        break;
      case GKind::ExactStopMode:
        exact_stop_mode_ = (code->arg & bit(d_)) != 0;
        path_control(b, g, col, true);
        break;
      case GKind::Blending:
        exact_stop_mode_ = false;
        path_control(b, g, col, false);
        break;
      case GKind::ExactStopWindow:
        exact_stop_window(ln, col, static_cast<int>(code->arg));
        break;
    }
  }
  return {};
}

Result<void> Reader::m_codes(const Block& b, BlockCodes& c) {
  const int ln = b.line;
  for (int k = 0; k < b.nm; ++k) {
    const int mc = b.m[static_cast<std::size_t>(k)].code10;
    const int col = b.m[static_cast<std::size_t>(k)].col;
    const MCode* code = mc % 10 == 0 ? find_m(mc / 10) : nullptr;
    if (code == nullptr || !(code->dialects & bit(d_))) {
      ROTSYNC_TRY(unknown(ln, col,
                          mc % 10 ? fmt::format("unknown M code 'M{}'", mc / 10.0)
                                  : fmt::format("unknown M code 'M{}'", mc / 10)));
      continue;
    }
    switch (code->kind) {
      case MKind::Ignore:
        break;
      case MKind::End:
        if (d_ == Dialect::Siemens && code->code == 17) {  // end of a subprogram (flow.cpp)
          flow_.kind = FlowKind::Return;
          flow_.col = col;
        } else {
          c.stop_after = true;
        }
        break;
      case MKind::Retract:
        c.retract_col = col;
        break;
      case MKind::MachineDatum:
        c.datum_col = col;
        c.datum_which = code->code - 91;
        break;
      case MKind::Tcp:
      case MKind::TcpCancel:
        code->kind == MKind::Tcp ? tcp_on() : tcp_off();
        if (d_ == Dialect::Linuxcnc) {  // what M428/M429 select depends on the configuration
          mode(ln, col,
               fmt::format(
                   "M{}: {} kinematics, as LinuxCNC's xyzbc-trt sim configuration "
                   "remaps it (sparm=identityfirst; without it M428 selects "
                   "identity and M429 the machine's)",
                   code->code,
                   code->kind == MKind::Tcp ? "the machine's (tool centre point)" : "identity"));
        }
        break;
      case MKind::Refuse:
        if (d_ == Dialect::Fanuc && (code->code == 98 || code->code == 99)) {  // flow.cpp
          if (code->code == 99 && b.has('P')) {
            ROTSYNC_TRY(refuse(ln, b.column('P'), "M99 P (return to a block number)"));
          }
          if (flow_.kind != FlowKind::None) return error(ln, col, "M98 and M99 in one block");
          flow_.kind = code->code == 98 ? FlowKind::Call : FlowKind::Return;
          flow_.col = col;
          break;
        }
        ROTSYNC_TRY(refuse(ln, col, fmt::format("M{} ({})", code->code, code->what)));
        break;
    }
  }
  return {};
}

Result<void> Reader::dwell(const Block& b, const BlockCodes& c) {
  const int ln = b.line;
  const int motion_col = c.motion_col;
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
  if (c.motion) return error(ln, motion_col, "G4 and a motion code in one block");
  if (c.stop_after) stopped_ = true;
  return {};
}

Result<void> Reader::block_motion(const Block& b, BlockCodes& c) {
  const int ln = b.line;
  // Heidenhain blocks say their own motion (L, C, CR; FMAX); ISO motion is modal.
  if (b.rapid_once) {
    c.motion = MotionMode::Rapid;
  } else if (b.arc_block || b.radius_arc) {
    if (!b.arc_dir && !is_arc(motion_))
      return error(ln, b.first_col, "circle block needs DR- or DR+");
    c.motion = b.arc_dir ? *b.arc_dir : motion_;
  } else if (d_ == Dialect::Heidenhain && !b.set_centre &&
             (b.vec_mask || (b.mask & k_axis_letters))) {
    c.motion = MotionMode::Linear;
  }
  if (b.geo.cip_col) {  // Siemens CIP: modal, as G2/G3
    if (c.motion)
      return error(ln, b.geo.cip_col,
                   fmt::format("CIP and {} in one block: two motion codes", g_name(c.motion_code)));
    c.motion = MotionMode::Cip;
    c.motion_col = b.geo.cip_col;
  }
  if (c.motion && d_ != Dialect::Heidenhain) motion_ = *c.motion;
  return {};
}

Result<bool> Reader::special_move(const Block& b, const BlockCodes& c) {
  const int ln = b.line;
  if (c.plane_col || c.tool_axis_col || b.geo.plane_col || b.geo.cycle800_col) {  // frames.cpp
    if (b.geo.cycle800_col) {
      if ((b.mask & k_axis_letters) || b.vec_mask) {
        return error(ln, b.geo.cycle800_col,
                     "CYCLE800 must stand in a block of its own (no axis words)");
      }
      ROTSYNC_TRY(cycle800(b));
    } else if (b.geo.plane_col) {
      ROTSYNC_TRY(plane(b));
    } else {
      if (c.plane_col) ROTSYNC_TRY(tilted_plane_g68_2(b, c.plane_col));
      if (c.tool_axis_col) ROTSYNC_TRY(tool_axis_g53_1(b, c.tool_axis_col));
    }
    if (c.stop_after) stopped_ = true;
    return true;
  }
  if (c.retract_col) {  // Heidenhain M140 MB (modes.cpp)
    if ((b.mask & k_axis_letters) || c.datum_col) {
      return error(ln, c.retract_col,
                   "M140 must stand in a block of its own (no axis words, M91/M92)");
    }
    ROTSYNC_TRY(heidenhain_m140(b, c.retract_col));
    if (c.stop_after || b.end) stopped_ = true;
    return true;
  }
  if (c.datum_col) {  // Heidenhain M91/M92 (machine_moves.cpp)
    ROTSYNC_TRY(heidenhain_datum_move(b, c.datum_which, c.motion.value_or(MotionMode::Linear),
                                      c.datum_col));
    if (c.stop_after || b.end) stopped_ = true;
    return true;
  }
  if (c.machine_col || c.ref_col) {  // G53/SUPA, G28/G30: moves of their own (machine_moves.cpp)
    if (c.machine_col && c.ref_col)
      return error(ln, c.ref_col, "G53 and a reference point return in one block");
    ROTSYNC_TRY(c.ref_col ? reference_return(b, c.ref_which, c.ref_col)
                          : machine_coordinate_move(b, motion_, c.machine_col));
    if (c.stop_after) stopped_ = true;
    return true;
  }
  if (b.set_centre) {
    Vec3 centre = hh_centre_.value_or(Vec3::Zero());
    const auto p = programmed();
    for (int a = 0; a < 2; ++a) {
      const char L = a == 0 ? 'X' : 'Y';
      if (b.has(L)) {
        const double v = b.get(L) * (inch_ ? k_mm_per_inch : 1.0);
        centre[a] = (b.incr >> (L - 'A')) & 1u ? p[static_cast<std::size_t>(a)] + v : v;
      } else if (!hh_centre_) {
        centre[a] = p[static_cast<std::size_t>(a)];
      }
    }
    hh_centre_ = centre;
    return true;
  }
  return false;
}

Result<void> Reader::execute(const Block& b) {
  const int ln = b.line;
  block_n_ = b.n_number;
  BlockCodes c;
  c.motion_col = b.first_col;
  c.machine_col = b.geo.supa_col;  // G53/SUPA
  // 1. G codes, 2. M codes.
  if (b.ng) ROTSYNC_TRY(g_codes(b, c));
  if (b.tcp_on) tcp_on();
  if (b.tcp_off) tcp_off();
  if (b.nm) ROTSYNC_TRY(m_codes(b, c));
  if (b.has('T')) tool_note(ln, b.column('T'), fmt::format("T{:g}", b.get('T')));
  // 3. Dwell.
  if (c.dwell || b.dwell_s) return dwell(b, c);
  // 4. Feed (not in a Siemens G4 block: handled above).
  if (b.has('F')) {
    const double f = b.get('F');
    if (!(f > 0.0)) return error(ln, b.column('F'), fmt::format("F must be > 0 (got {})", f));
    feed_mm_min_ = f;
  }
  // 5. Motion: the moves of their own (planes, retractions, datum and machine moves, a
  // Heidenhain CC), else a path move.
  ROTSYNC_TRY(block_motion(b, c));
  auto special = special_move(b, c);
  if (!special) return Unexpected{std::move(special).error()};
  if (*special) return {};
  const bool has_axes = (b.mask & k_axis_letters) != 0 || b.vec_mask != 0;
  const bool has_ijk = b.has('I') || b.has('J') || b.has('K');
  const std::optional<MotionMode> mo = d_ == Dialect::Heidenhain ? c.motion : motion_;
  if (has_axes || (has_ijk && mo) || b.arc_block) {
    if (!mo) return error(ln, b.first_col, "axis words without a motion");
    if (is_arc(*mo) && b.has('P') && b.get('P') != 1.0 && d_ != Dialect::Linuxcnc) {
      // RS274NGC: P turns of a helix (or circle), read in LinuxCNC (motion.cpp).
      ROTSYNC_TRY(refuse(
          ln, b.column('P'),
          fmt::format("an arc of P{:g} turns (P turns are read in LinuxCNC only)", b.get('P'))));
    }
    ROTSYNC_TRY(move(b, *mo, c.motion_col));
    if (c.one_shot_stop || exact_stop_mode_) pts_.back().exact_stop = true;
    if (*mo != MotionMode::Rapid) note_feed_move(ln);
  }
  if (c.stop_after || b.end) stopped_ = true;
  return {};
}

}  // namespace rotsync::nc::detail
