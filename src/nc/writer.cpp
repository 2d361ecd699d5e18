#include "rotsync/nc/writer.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <string>
#include <vector>

#include "rotsync/named.hpp"
#include "rotsync/parse.hpp"
#include "rotsync/version.hpp"

namespace rotsync::nc {
namespace {

/// A value with `decimals` decimals, trailing zeros removed, never "-0"; `plus` writes '+'
/// (Heidenhain).
std::string number(double v, int decimals, bool plus = false) {
  std::string s = fmt::format("{:.{}f}", v, decimals);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  if (plus && s[0] != '-') s.insert(s.begin(), '+');
  return s;
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

/// Comment text safe inside "( )": no parentheses.
std::string paren_safe(std::string s) {
  std::replace(s.begin(), s.end(), '(', '[');
  std::replace(s.begin(), s.end(), ')', ']');
  return s;
}

/// Values of one block: X Y Z (mm), then R1 R2 (deg, as written) or the tool vector's three
/// components.
struct Words {
  std::array<double, 6> v{};
};

class Emitter {
 public:
  Emitter(Dialect d, const WriteOptions& o) : d_(d), o_(o) {}

  void comment(const std::string& text) {
    switch (d_) {
      case Dialect::Fanuc:
        raw("(" + paren_safe(upper(text)) + ")");
        break;
      case Dialect::Linuxcnc:
        raw("(" + paren_safe(text) + ")");
        break;
      case Dialect::Siemens:
        raw("; " + text);
        break;
      case Dialect::Heidenhain:
        block("; " + text);
        break;
      case Dialect::Auto:
        break;
    }
  }
  /// A line without a block number.
  void raw(const std::string& line) {
    out_ += line;
    out_ += '\n';
  }
  /// A numbered block.
  void block(const std::string& text) {
    if (d_ == Dialect::Heidenhain) {
      fmt::format_to(std::back_inserter(out_), "{} {}\n", hh_n_++, text);
    } else if (o_.line_numbers) {
      n_ += 10;
      fmt::format_to(std::back_inserter(out_), "N{} {}\n", n_, text);
    } else {
      raw(text);
    }
  }
  std::string take() { return std::move(out_); }

 private:
  Dialect d_;
  const WriteOptions& o_;
  std::string out_;
  int n_ = 0;
  int hh_n_ = 0;
};

/// The work offset codes a dialect has, for messages.
std::string work_offset_words(Dialect d) {
  constexpr Named<Dialect> k_words[] = {{Dialect::Fanuc, "G54 .. G59, or G54.1 P1 .. G54.1 P300"},
                                        {Dialect::Siemens, "G54 .. G57, G505 .. G599, or G500"},
                                        {Dialect::Linuxcnc, "G54 .. G59, G59.1, G59.2, G59.3"}};
  return std::string(name_of(k_words, d, "G54 .. G59"));
}

/// True if `w` is one of the work offset codes of `d` (its words, as the reader reads them).
bool is_work_offset_word(Dialect d, std::string_view w) {
  auto digits = [](std::string_view t) {
    return !t.empty() && t.size() <= 3 &&
           t.find_first_not_of("0123456789") == std::string_view::npos;
  };
  if (w.size() == 3 && w[0] == 'G' && w[1] == '5' && w[2] >= '4' && w[2] <= '9') {
    return !(d == Dialect::Siemens && w[2] > '7');
  }
  if (d == Dialect::Linuxcnc) return w == "G59.1" || w == "G59.2" || w == "G59.3";
  if (d == Dialect::Fanuc && w.rfind("G54.1 P", 0) == 0 && digits(w.substr(7))) {
    const int p = std::stoi(std::string(w.substr(7)));
    return p >= 1 && p <= 300;
  }
  if (d == Dialect::Siemens && w.size() == 4 && w[0] == 'G' && w[1] == '5' && digits(w.substr(1))) {
    const int g = std::stoi(std::string(w.substr(1)));
    return g == 500 || (g >= 505 && g <= 599);
  }
  return false;
}

/// The options checked for `d` and the path (every error names its field).
Result<void> check_write(const Path& path, Dialect d, const WriteOptions& o) {
  if (d == Dialect::Auto) {
    return fail_field(ErrorCode::InvalidArgument, "dialect",
                      "dialect must be fanuc, siemens, heidenhain or linuxcnc to write a program "
                      "(got auto)");
  }
  if (o.decimals < 3 || o.decimals > 9) {
    return fail_field(ErrorCode::InvalidArgument, "decimals",
                      fmt::format("decimals must be an integer in [3, 9] (got {})", o.decimals));
  }
  const bool vec = o.tool_vector;
  if (vec && d == Dialect::Linuxcnc) {
    return fail_field(ErrorCode::Unsupported, "tool_vector",
                      "tool_vector: LinuxCNC G-code has no tool-vector words (its kinematics take "
                      "rotary angles); use tool_vector = false");
  }
  if (o.vector_decimals < 3 || o.vector_decimals > 9) {
    return fail_field(
        ErrorCode::InvalidArgument, "vector_decimals",
        fmt::format("vector_decimals must be an integer in [3, 9] (got {})", o.vector_decimals));
  }
  if (path.points.empty() || (!vec && !path.points.front().rotary)) {
    return fail(ErrorCode::InvalidArgument,
                "write_program needs a path with programmed rotary angles on every point");
  }
  const kinematics::Machine& m = o.machine;
  for (const auto& ax : m.rotary) {
    if (ax.name != 'A' && ax.name != 'B' && ax.name != 'C') {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("machine '{}': rotary axis '{}' is not A, B or C", m.name, ax.name));
    }
  }
  if (d == Dialect::Linuxcnc && !(m.rotary[0].name == 'B' && m.rotary[1].name == 'C')) {
    return fail_field(ErrorCode::Unsupported, "dialect",
                      fmt::format("dialect linuxcnc writes for xyzbc-trt-kins: machine '{}' has "
                                  "rotary axes {} and {}, not B and C",
                                  m.name, m.rotary[0].name, m.rotary[1].name));
  }
  const bool hh = d == Dialect::Heidenhain;
  if (hh && o.work_offset &&
      (o.work_offset->empty() ||
       o.work_offset->find_first_not_of("0123456789") != std::string::npos)) {
    return fail_field(
        ErrorCode::InvalidArgument, "work_offset",
        fmt::format("work_offset for heidenhain is a preset number, e.g. 1 (got '{}')",
                    *o.work_offset));
  }
  if (!hh && o.work_offset && !is_work_offset_word(d, *o.work_offset)) {
    return fail_field(ErrorCode::InvalidArgument, "work_offset",
                      fmt::format("work_offset must be a work offset code of {}: {} (got '{}')",
                                  to_string(d), work_offset_words(d), quote(*o.work_offset)));
  }
  if (o.tool && (*o.tool < 0 || *o.tool > 9999)) {
    return fail_field(ErrorCode::InvalidArgument, "tool",
                      fmt::format("tool must be a tool number in [0, 9999] (got {})", *o.tool));
  }
  return {};
}

/// The position words of a dialect: X Y Z, then the rotary axes or the tool vector (written
/// as a group: a component left out would be read as 0 by Fanuc and Siemens; Heidenhain: in
/// every LN block), with their values and text.
struct WordSet {
  WordSet(Dialect d, const WriteOptions& o)
      : opt(o),
        vec(o.tool_vector),
        hh(d == Dialect::Heidenhain),
        sign{rotary_word_sign(d, o.machine, 0), rotary_word_sign(d, o.machine, 1)},
        line_word(hh && vec ? "LN" : "L") {
    const kinematics::Machine& m = o.machine;
    names = {"X", "Y", "Z"};
    if (!vec) {
      names.insert(names.end(),
                   {std::string(1, m.rotary[0].name), std::string(1, m.rotary[1].name)});
    } else if (d == Dialect::Fanuc) {
      names.insert(names.end(), {"I", "J", "K"});
    } else if (d == Dialect::Siemens) {
      names.insert(names.end(), {"A3=", "B3=", "C3="});
    } else {
      names.insert(names.end(), {"TX", "TY", "TZ"});
    }
    count = static_cast<int>(names.size());
  }
  [[nodiscard]] Words values(const PathPoint& p) const {
    Words w;
    if (vec) {
      const Vec3 v = p.orientation.normalized();
      w.v = {p.tip.x(), p.tip.y(), p.tip.z(), v.x(), v.y(), v.z()};
    } else {
      w.v = {p.tip.x(),
             p.tip.y(),
             p.tip.z(),
             sign[0] * rad_to_deg((*p.rotary)[0]),
             sign[1] * rad_to_deg((*p.rotary)[1]),
             0.0};
    }
    return w;
  }
  [[nodiscard]] std::string text(int i, double v) const {
    return number(v, vec && i >= 3 ? opt.vector_decimals : opt.decimals, hh);
  }
  [[nodiscard]] const std::string& name(int i) const { return names[static_cast<std::size_t>(i)]; }
  /// Every word of a point, e.g. "X0.000 Y-25.000 Z50.000 B-15.000 C30.000".
  [[nodiscard]] std::string all(const Words& w) const {
    std::string out;
    for (int i = 0; i < count; ++i) {
      out += (i ? " " : "") + name(i) + text(i, w.v[static_cast<std::size_t>(i)]);
    }
    return out;
  }

  const WriteOptions& opt;
  const bool vec, hh;
  const std::array<double, 2> sign;
  const std::string line_word;
  std::vector<std::string> names;
  int count = 0;
};

/// Stage 1: program start and header comments.
void write_header(Emitter& e, Dialect d, const WriteOptions& o, const std::string& tool) {
  const kinematics::Machine& m = o.machine;
  switch (d) {
    case Dialect::Fanuc:
      e.raw("%");
      e.raw(fmt::format("O{:04d} ({})", o.program_number, paren_safe(upper(o.program_name))));
      break;
    case Dialect::Linuxcnc:
      e.raw("%");
      break;
    case Dialect::Heidenhain:
      e.block(fmt::format("BEGIN PGM {} MM", upper(o.program_name)));
      break;
    default:
      break;
  }
  e.comment(fmt::format("ROTSYNC DIALECT={} (generated by rotsync {})", to_string(d), k_version));
  for (const std::string& c : o.comments) e.comment(c);
  e.comment(fmt::format("MACHINE: {} ({}, {}), TOOL LENGTH {} MM", m.name, m.rotary[0].name,
                        m.rotary[1].name, number(m.tool_length_mm, 3)));
  e.comment(tool.empty() ? std::string("TOOL: NONE NAMED (ADD THE TOOL CALL FOR YOUR MACHINE)")
                         : "TOOL: T" + tool);
  switch (o.tool_vector ? Dialect::Auto : d) {
    case Dialect::Auto:  // tool-vector form
      e.comment(d == Dialect::Fanuc
                    ? "COORDINATES: TOOL TIP AND TOOL AXIS DIRECTION I J K IN THE WORKPIECE "
                      "(TABLE) SYSTEM, F = TOOL-TIP FEED MM/MIN (TCP TYPE 2)"
                : d == Dialect::Siemens
                    ? "coordinates: tool tip and tool direction vector A3 B3 C3 in the "
                      "workpiece system (TRAORI, ORIWKS), F = tool-tip feed mm/min"
                    : "coordinates: tool tip, tool vector TX TY TZ (normalised) in the "
                      "workpiece system (LN blocks), F = tool-tip feed mm/min (F TCP)");
      break;
    case Dialect::Fanuc:
      e.comment(
          "COORDINATES: TOOL TIP IN THE WORKPIECE (TABLE) SYSTEM, ROTARY AXES IN DEG, "
          "F = TOOL-TIP FEED MM/MIN (TCP TYPE 1)");
      break;
    case Dialect::Siemens:
      e.comment(
          "coordinates: tool tip in the workpiece system (TRAORI), rotary axis positions "
          "in deg (ORIAXES), F = tool-tip feed mm/min");
      break;
    case Dialect::Heidenhain:
      e.comment(
          "coordinates: tool tip, rotary axis positions in deg (TCPM AXIS POS), "
          "F = tool-tip feed mm/min (F TCP)");
      break;
    case Dialect::Linuxcnc:
      e.comment(
          "coordinates: tool tip in the table frame (xyzbc-trt-kins), B C in LinuxCNC's "
          "sense (+C turns the workpiece counter-clockwise seen from +Z), F = XYZ path "
          "speed mm/min");
      break;
    default:
      break;
  }
}

/// Stage 2: start-up (modes, work offset, tool, spindle, TCP on) and the move to the first point.
void write_startup(Emitter& e, Dialect d, const WriteOptions& o, const std::string& tool,
                   const std::string& first, const std::string& line_word) {
  const bool vec = o.tool_vector;
  switch (d) {
    case Dialect::Fanuc:
      e.block("G21 G90 G17 G94 G40 G49 G80 G64");
      if (o.work_offset) e.block(*o.work_offset);
      if (o.tool) e.block(fmt::format("T{} M6", tool));
      if (o.spindle_rpm) e.block(fmt::format("S{} M3", number(*o.spindle_rpm, 0)));
      // G43.5 (type 2): I J K only in the motion blocks (not allowed in the G43.5 block on
      // table-rotating machines).
      e.block(fmt::format("{} H{}", vec ? "G43.5" : "G43.4", tool.empty() ? "0" : tool));
      e.block("G0 " + first);
      break;
    case Dialect::Siemens:
      e.block("G71 G90 G17 G94 G40 G64");
      if (o.work_offset) e.block(*o.work_offset);
      if (o.tool) e.block(fmt::format("T{} D1 M6", tool));
      if (o.spindle_rpm) e.block(fmt::format("S{} M3", number(*o.spindle_rpm, 0)));
      e.block("TRAORI");
      if (vec) {
        e.block("ORIWKS");   // the vector is given in the workpiece system
        e.block("ORIVECT");  // large-circle interpolation of the orientation
      } else {
        e.block("ORIAXES");
      }
      e.block("G0 " + first);
      break;
    case Dialect::Heidenhain:
      if (o.work_offset)
        e.block(
            fmt::format("CYCL DEF 247 DATUM SETTING ~\n  Q339=+{} ;DATUM NUMBER", *o.work_offset));
      if (o.tool) {
        e.block(fmt::format("TOOL CALL {} Z{}", tool,
                            o.spindle_rpm ? " S" + number(*o.spindle_rpm, 0) : std::string()));
      }
      e.block("FUNCTION TCPM F TCP AXIS POS PATHCTRL AXIS");
      e.block(line_word + " " + first + " R0 FMAX" + (o.spindle_rpm ? " M3" : ""));
      break;
    case Dialect::Linuxcnc:
      e.block("G21 G90 G17 G94 G40 G49 G64 P0.001");
      if (o.work_offset) e.block(*o.work_offset);
      if (o.tool) e.block(fmt::format("T{} M6 G43 H{}", tool, tool));
      if (o.spindle_rpm) e.block(fmt::format("S{} M3", number(*o.spindle_rpm, 0)));
      e.block("G0 " + first);
      break;
    default:
      break;
  }
}

/// A dwell after a motion block, in the dialect's words.
void write_dwell(Emitter& e, Dialect d, double dwell_s) {
  const std::string s = number(dwell_s, 3);
  switch (d) {
    case Dialect::Fanuc:
      e.block("G4 X" + s);
      break;
    case Dialect::Siemens:
      e.block("G4 F" + s);
      break;
    case Dialect::Linuxcnc:
      e.block("G4 P" + s);
      break;
    case Dialect::Heidenhain:
      e.block("CYCL DEF 9.0 DWELL TIME");
      e.block("CYCL DEF 9.1 DWELL" + number(dwell_s, 3, true));
      break;
    default:
      break;
  }
}

/// Stage 3: the motion blocks, modal words left out (changed words only, the feed when it
/// changes).
void write_motion(Emitter& e, Dialect d, const Path& path, const WordSet& ws) {
  const int nw = ws.count;
  const bool hh = ws.hh, vec = ws.vec;
  const Words w0 = ws.values(path.points.front());
  std::string last_text[6];
  for (int i = 0; i < nw; ++i) last_text[i] = ws.text(i, w0.v[static_cast<std::size_t>(i)]);
  std::string last_f;
  Motion last_motion = Motion::Rapid;
  for (std::size_t k = 1; k < path.points.size(); ++k) {
    const PathPoint& p = path.points[k];
    const Words w = ws.values(p);
    std::string text;
    const bool rapid = p.motion == Motion::Rapid;
    if (!hh) {
      if (rapid != (last_motion == Motion::Rapid) || k == 1) text = rapid ? "G0" : "G1";
    } else {
      text = ws.line_word;
    }
    bool any = false;
    std::string t[6];
    bool vec_changed = false;
    for (int i = 0; i < nw; ++i) {
      t[i] = ws.text(i, w.v[static_cast<std::size_t>(i)]);
      // Heidenhain: every LN block carries its tool vector (as CAM output does).
      if (vec && i >= 3 && (hh || t[i] != last_text[i])) vec_changed = true;
    }
    for (int i = 0; i < nw; ++i) {
      if (t[i] != last_text[i] || (vec_changed && i >= 3)) {
        text += (text.empty() ? "" : " ") + ws.name(i) + t[i];
        last_text[i] = std::move(t[i]);
        any = true;
      }
    }
    if (!any) {  // a repeated point: keep the block (it carries a dwell or a feed change)
      text += (text.empty() ? "" : " ") + ws.name(0) + last_text[0];
    }
    if (hh && rapid) {
      text += " FMAX";
    } else if (!rapid) {
      std::string f = number(mm_per_s_to_mm_per_min(p.feed_mm_s), 3);
      if (f != last_f || (hh && last_motion == Motion::Rapid)) {
        text += " F" + f;
        last_f = f;
      }
    }
    e.block(text);
    if (p.dwell_s > 0.0) write_dwell(e, d, p.dwell_s);
    last_motion = p.motion;
  }
}

/// Stage 4: TCP off and the program end.
void write_end(Emitter& e, Dialect d, const WriteOptions& o) {
  switch (d) {
    case Dialect::Fanuc:
      e.block("G49");
      e.block("M30");
      e.raw("%");
      break;
    case Dialect::Siemens:
      e.block("TRAFOOF");
      e.block("M30");
      break;
    case Dialect::Heidenhain:
      e.block("FUNCTION RESET TCPM");
      e.block("M30");
      e.block(fmt::format("END PGM {} MM", upper(o.program_name)));
      break;
    case Dialect::Linuxcnc:
      e.block("M2");
      e.raw("%");
      break;
    default:
      break;
  }
}

}  // namespace

Result<std::string> write_program(const Path& path, Dialect d, const WriteOptions& o) {
  ROTSYNC_TRY(check_write(path, d, o));
  const WordSet ws(d, o);
  const std::string tool = o.tool ? fmt::format("{}", *o.tool) : std::string();
  Emitter e(d, o);
  write_header(e, d, o, tool);
  write_startup(e, d, o, tool, ws.all(ws.values(path.points.front())), ws.line_word);
  // A dwell at the first point (after the move there: the reader puts it on that point).
  if (path.points.front().dwell_s > 0.0) write_dwell(e, d, path.points.front().dwell_s);
  write_motion(e, d, path, ws);
  write_end(e, d, o);
  return e.take();
}

}  // namespace rotsync::nc
