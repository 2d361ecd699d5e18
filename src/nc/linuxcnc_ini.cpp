#include "rotsync/nc/linuxcnc_ini.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "rotsync/io/read_file.hpp"
#include "rotsync/limits.hpp"

namespace rotsync::nc {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

/// The lines of `text` as std::getline gives them (split at '\n'; no empty line after a final
/// '\n'), each with its number from 1.
template <class F>
Result<void> for_each_line(std::string_view text, F&& f) {
  int n = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t nl = std::min(text.find('\n', pos), text.size());
    ROTSYNC_TRY(f(text.substr(pos, nl - pos), ++n));
    pos = nl + 1;
  }
  return {};
}

struct Entry {
  std::string value;
  int line = 0;
  std::string file;  ///< the INI, or the file an #INCLUDE put the line from
};

/// The INI as [section][key] -> value (the first occurrence wins, as LinuxCNC's reader).
class Ini {
 public:
  /// `dir`: where #INCLUDE files are looked for (the INI's folder, as LinuxCNC's launcher
  /// looks from there); one level, as LinuxCNC's launcher expands them.
  Result<void> parse(std::string_view text, const std::string& file,
                     const std::filesystem::path& dir) {
    file_ = file;
    return parse_lines(text, file, &dir);
  }

  /// #INCLUDE lines whose file LinuxCNC's launcher cannot read (it goes on without them).
  std::vector<Diagnostic> warnings;

 private:
  std::string section_;

  Result<void> include(std::string_view name, const std::string& file, int line_no,
                       const std::filesystem::path& dir) {
    std::filesystem::path p{std::string(name)};
    if (name.starts_with("~/")) {
      const char* home = std::getenv("HOME");
      p = std::filesystem::path(home ? home : "") / std::string(name.substr(2));
    }
    if (p.is_relative()) p = dir / p;
    auto text = read_linuxcnc_file(p, "an #INCLUDE file");
    if (!text) {
      warnings.push_back({SourcePos{file, line_no, 1},
                          fmt::format("#INCLUDE {}: {}; LinuxCNC's launcher goes on without it "
                                      "(CANNOT READ), and so does rotsync",
                                      name, text.error().message)});
      return {};
    }
    return parse_lines(*text, p.string(), nullptr);
  }

  Result<void> parse_lines(std::string_view text, const std::string& file,
                           const std::filesystem::path* dir) {
    std::string& section = section_;
    return for_each_line(text, [&](std::string_view line, int line_no) -> Result<void> {
      line = trim(line);
      if (dir && line.starts_with("#INCLUDE") &&
          (line.size() == 8 || std::isspace(static_cast<unsigned char>(line[8])))) {
        const std::string_view name = trim(line.substr(8));
        if (name.empty())
          return fail(ErrorCode::Parse, "#INCLUDE without a file name", {file, line_no, 1});
        return include(name, file, line_no, *dir);
      }  // in an included file (one level only) it is a comment, as in LinuxCNC
      if (line.empty() || line.front() == '#' || line.front() == ';') return {};
      if (line.front() == '[') {
        const auto close = line.find(']');
        if (close == std::string_view::npos) {
          return fail(ErrorCode::Parse, fmt::format("section header without ']': '{}'", line),
                      {file, line_no, 1});
        }
        section = std::string(trim(line.substr(1, close - 1)));
        return {};
      }
      const auto eq = line.find('=');
      if (eq == std::string_view::npos) {
        return fail(ErrorCode::Parse, fmt::format("expected KEY = VALUE, got '{}'", line),
                    {file, line_no, 1});
      }
      if (section.empty()) {
        return fail(ErrorCode::Parse, "KEY = VALUE before the first [SECTION]", {file, line_no, 1});
      }
      const std::string key(trim(line.substr(0, eq)));
      const Entry e{std::string(trim(line.substr(eq + 1))), line_no, file};
      entries_.try_emplace(section + "\n" + key, e);
      all_[section + "\n" + key].push_back(e);
      return {};
    });
  }

 public:
  /// Every value of a key that may repeat ([HAL]HALFILE, HALCMD), in order.
  [[nodiscard]] std::vector<Entry> all(const std::string& sec, const std::string& key) const {
    auto it = all_.find(sec + "\n" + key);
    return it == all_.end() ? std::vector<Entry>{} : it->second;
  }

  [[nodiscard]] const std::string& file() const noexcept { return file_; }

  [[nodiscard]] const Entry* find(const std::string& sec, const std::string& key) const {
    auto it = entries_.find(sec + "\n" + key);
    return it == entries_.end() ? nullptr : &it->second;
  }

  /// A number in [lo, hi] (`unit` in messages); `fallback` if absent (std::nullopt:
  /// required).
  Result<double> number(const std::string& sec, const std::string& key,
                        std::optional<double> fallback, double lo, double hi,
                        std::string_view unit) const {
    const Entry* e = find(sec, key);
    if (!e) {
      if (fallback) return *fallback;
      return fail(
          ErrorCode::InvalidArgument,
          fmt::format("{}: [{}]{} is missing (LinuxCNC configuration needs it)", file_, sec, key));
    }
    double v = 0.0;
    const char* b = e->value.data();
    const char* end = b + e->value.size();
    auto [p, ec] = std::from_chars(b, end, v);
    if (ec != std::errc() || p != end || !std::isfinite(v)) {
      return fail(ErrorCode::Parse,
                  fmt::format("[{}]{} must be a number (got '{}')", sec, key, e->value),
                  {e->file, e->line, 1});
    }
    if (!(v >= lo && v <= hi)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("[{}]{} must be in [{:g}, {:g}]{}{} (got {})", sec, key, lo, hi,
                              unit.empty() ? "" : " ", unit, e->value),
                  {e->file, e->line, 1});
    }
    return v;
  }

  [[nodiscard]] std::string text(const std::string& sec, const std::string& key) const {
    const Entry* e = find(sec, key);
    return e ? e->value : std::string();
  }

  /// Where a key is: its file and line (the INI at line 0 if absent).
  [[nodiscard]] SourcePos pos(const std::string& sec, const std::string& key) const {
    const Entry* e = find(sec, key);
    return e ? SourcePos{e->file, e->line, 1} : SourcePos{file_, 0, 1};
  }

 private:
  std::string file_;
  std::map<std::string, Entry> entries_;
  std::map<std::string, std::vector<Entry>> all_;
};

/// The whitespace-separated words of a line (as `istream >> std::string` reads them).
std::vector<std::string_view> words_of(std::string_view line) {
  std::vector<std::string_view> w;
  const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  for (std::size_t i = 0; i < line.size();) {
    while (i < line.size() && space(line[i])) ++i;
    const std::size_t b = i;
    while (i < line.size() && !space(line[i])) ++i;
    if (i > b) w.push_back(line.substr(b, i - b));
  }
  return w;
}

/// LinuxCNC tool table lines: "T1 P1 Z50 D6 ;comment" (only T and Z are used).
Result<std::map<int, double>> parse_tool_table(std::string_view text, const std::string& file) {
  std::map<int, double> out;
  ROTSYNC_TRY(for_each_line(text, [&](std::string_view line, int line_no) -> Result<void> {
    line = line.substr(0, line.find(';'));
    std::optional<int> tool;
    double z = 0.0;
    for (const std::string_view w : words_of(line)) {
      const char letter = static_cast<char>(std::toupper(static_cast<unsigned char>(w[0])));
      double v = 0.0;
      auto [p, ec] = std::from_chars(w.data() + 1, w.data() + w.size(), v);
      if (ec != std::errc() || p != w.data() + w.size() || !std::isfinite(v)) {
        return fail(ErrorCode::Parse, fmt::format("bad tool table word '{}'", w),
                    {file, line_no, 1});
      }
      if (letter == 'T') {
        if (!(v >= 0.0 && v <= 99999999.0 && v == std::floor(v))) {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("tool number '{}' must be an integer in [0, 99999999]", w),
                      {file, line_no, 1});
        }
        tool = static_cast<int>(v);
      }
      if (letter == 'Z') {
        if (!(std::abs(v) <= k_max_machine_length_mm)) {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("tool length '{}' must be in [-{:g}, {:g}] mm", w,
                                  k_max_machine_length_mm, k_max_machine_length_mm),
                      {file, line_no, 1});
        }
        z = v;
      }
    }
    if (tool) out[*tool] = z;
    return {};
  }));
  return out;
}

/// The xyzbc-trt-kins pins rotsync reads from the HAL, and the config field of each.
constexpr std::array<std::pair<const char*, const char*>, 5> k_kins_pins{{
    {"xyzbc-trt-kins.x-rot-point", "X_ROT_POINT"},
    {"xyzbc-trt-kins.y-rot-point", "Y_ROT_POINT"},
    {"xyzbc-trt-kins.z-rot-point", "Z_ROT_POINT"},
    {"xyzbc-trt-kins.x-offset", "X_OFFSET"},
    {"xyzbc-trt-kins.z-offset", "Z_OFFSET"},
}};

/// What the HAL files and [HAL]HALCMD lines set: pin values (setp, or sets of a signal the
/// pin is on), and whether motion.tooloffset.z reaches the kinematics' tool-offset pin.
struct HalState {
  bool read = false;                           ///< some HAL file or HALCMD was read
  std::map<std::string, std::string> setp;     ///< pin -> value text
  std::map<std::string, std::string> sets;     ///< signal -> value text
  std::map<std::string, std::string> pin_net;  ///< pin -> signal
  std::map<std::string, int> where;            ///< pin or signal -> line (for messages)
  std::map<std::string, std::string> where_file;
};

/// One HAL command (halcmd syntax: setp PIN VALUE, sets SIGNAL VALUE, net SIGNAL PINS...).
void hal_command(std::string_view cmd, const std::string& file, int line, HalState& h) {
  std::vector<std::string_view> w;
  for (const std::string_view t : words_of(cmd)) {
    if (t[0] == '#') break;
    if (t != "<=" && t != "=>" && t != "<=>") w.push_back(t);
  }
  if (w.size() >= 3 && (w[0] == "setp" || w[0] == "sets")) {
    const std::string name(w[1]);
    (w[0] == "setp" ? h.setp : h.sets)[name] = std::string(w[2]);
    h.where[name] = line;
    h.where_file[name] = file;
  } else if (w.size() >= 2 && w[0] == "net") {
    for (std::size_t k = 2; k < w.size(); ++k) h.pin_net[std::string(w[k])] = std::string(w[1]);
  }
}

/// Read the HAL files of [HAL]HALFILE (relative to `dir`; LIB: and .tcl files skipped: they
/// are LinuxCNC's own) and the [HAL]HALCMD lines, in LinuxCNC's order.
Result<HalState> read_hal(const Ini& ini, const std::filesystem::path& dir) {
  HalState h;
  for (const Entry& e : ini.all("HAL", "HALFILE")) {
    const std::string& f = e.value;
    if (f.rfind("LIB:", 0) == 0 || (f.size() > 4 && f.substr(f.size() - 4) == ".tcl")) continue;
    const std::filesystem::path p = dir / f;
    auto text = read_linuxcnc_file(p, fmt::format("[HAL]HALFILE of {}", ini.file()));
    if (!text) {
      Error err = text.error();
      err.where = {e.file, e.line, 1};
      return Unexpected{err};
    }
    h.read = true;
    const std::string name = p.string();
    (void)for_each_line(*text, [&](std::string_view line, int n) -> Result<void> {
      hal_command(line, name, n, h);
      return {};
    });
  }
  for (const Entry& e : ini.all("HAL", "HALCMD")) {
    h.read = true;
    hal_command(e.value, e.file, e.line, h);
  }
  return h;
}

/// A HAL value: a number or an INI reference [SECTION]KEY.
Result<double> hal_value(const Ini& ini, const HalState& h, const std::string& name,
                         const std::string& text) {
  std::string v = text;
  if (v.size() > 2 && v[0] == '[') {
    const auto close = v.find(']');
    if (close != std::string::npos) v = ini.text(v.substr(1, close - 1), v.substr(close + 1));
  }
  double x = 0.0;
  auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  const auto f = h.where_file.find(name);
  const SourcePos at{f == h.where_file.end() ? ini.file() : f->second, h.where.at(name), 1};
  if (v.empty() || ec != std::errc() || p != v.data() + v.size() || !std::isfinite(x)) {
    return fail(ErrorCode::Parse, fmt::format("{} needs a number (got '{}')", name, text), at);
  }
  if (!(std::abs(x) <= k_max_machine_length_mm)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("{} must be in [-{:g}, {:g}] mm (got {})", name,
                            k_max_machine_length_mm, k_max_machine_length_mm, text),
                at);
  }
  return x;
}

/// The xyzbc-trt-kins parameters: from the HAL where it sets them (as LinuxCNC reads them),
/// else from rotsync's [KINS] keys (mm, default 0 as in LinuxCNC).
Result<void> read_kins_parameters(const Ini& ini, const std::filesystem::path& dir,
                                  LinuxcncConfig& c) {
  const double lmax = k_max_machine_length_mm;
  std::array<double, 5> v{};
  for (std::size_t i = 0; i < k_kins_pins.size(); ++i) {
    auto x = ini.number("KINS", k_kins_pins[i].second, 0.0, -lmax, lmax, "mm");
    if (!x) return Unexpected{x.error()};
    v[i] = *x;
  }
  auto hal = read_hal(ini, dir);
  if (!hal) return Unexpected{hal.error()};
  for (std::size_t i = 0; i < k_kins_pins.size() && c.switchable; ++i) {
    const std::string pin = k_kins_pins[i].first;
    std::optional<std::pair<std::string, std::string>> src;  // (pin or signal, value)
    if (auto s = hal->setp.find(pin); s != hal->setp.end()) src = {pin, s->second};
    if (auto n = hal->pin_net.find(pin); n != hal->pin_net.end()) {
      if (auto s = hal->sets.find(n->second); s != hal->sets.end()) src = {n->second, s->second};
    }
    if (!src) {
      if (hal->read && v[i] != 0.0) {
        c.warnings.push_back(
            {ini.pos("KINS", k_kins_pins[i].second),
             fmt::format("[KINS]{} = {:g}: the HAL does not set {}, so LinuxCNC uses 0; rotsync "
                         "uses {:g}",
                         k_kins_pins[i].second, v[i], pin, v[i])});
      }
      continue;
    }
    auto x = hal_value(ini, *hal, src->first, src->second);
    if (!x) return Unexpected{x.error()};
    v[i] = *x;
  }
  c.rot_point = {v[0], v[1], v[2]};
  c.x_offset = v[3];
  c.z_offset = v[4];
  if (hal->read && c.switchable) {
    const auto a = hal->pin_net.find("motion.tooloffset.z");
    const auto b = hal->pin_net.find("xyzbc-trt-kins.tool-offset");
    c.kins_tool_offset =
        a != hal->pin_net.end() && b != hal->pin_net.end() && a->second == b->second;
  }
  return {};
}

/// [AXIS_x] limits of the coordinate letters, [JOINT_n] homes and travel.
Result<void> read_axes_and_joints(const Ini& ini, const std::string& letters, LinuxcncConfig& c) {
  const std::string all = "XYZABC";
  for (char ch : letters) {
    const auto i = all.find(ch);
    const std::string sec = fmt::format("AXIS_{}", ch);
    const char* unit = i < 3 ? "mm/s" : "deg/s";
    auto v = ini.number(sec, "MAX_VELOCITY", std::nullopt, 1e-3, 1e6, unit);
    if (!v) return Unexpected{v.error()};
    auto acc =
        ini.number(sec, "MAX_ACCELERATION", std::nullopt, 1e-3, 1e9, i < 3 ? "mm/s²" : "deg/s²");
    if (!acc) return Unexpected{acc.error()};
    c.axis[i] = LinuxcncAxis{true, *v, *acc};
  }
  // Joints 0..4 are X Y Z B C in that order (xyzbc-trt-kins, trivkins of XYZBC).
  constexpr double jmax = 1e7;
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < 5; ++j) {
    const std::string sec = fmt::format("JOINT_{}", j);
    auto h = ini.number(sec, "HOME", 0.0, -jmax, jmax, "");
    if (!h) return Unexpected{h.error()};
    auto lo = ini.number(sec, "MIN_LIMIT", -inf, -jmax, jmax, "");
    if (!lo) return Unexpected{lo.error()};
    auto hi = ini.number(sec, "MAX_LIMIT", inf, -jmax, jmax, "");
    if (!hi) return Unexpected{hi.error()};
    c.joint_home[j] = *h;
    c.joint_min[j] = *lo;
    c.joint_max[j] = *hi;
  }
  return {};
}

/// [EMCIO]TOOL_TABLE: missing, LinuxCNC starts with an empty table (warned).
Result<void> read_tool_table(const Ini& ini, const std::filesystem::path& dir, LinuxcncConfig& c) {
  const std::string tbl = ini.text("EMCIO", "TOOL_TABLE");
  if (tbl.empty()) return {};
  const std::filesystem::path p = dir / tbl;
  std::error_code ec;
  if (!std::filesystem::exists(p, ec)) {
    c.warnings.push_back({ini.pos("EMCIO", "TOOL_TABLE"),
                          fmt::format("the tool table '{}' does not exist: LinuxCNC starts with "
                                      "no tools, and so does rotsync",
                                      p.string())});
    return {};
  }
  auto text =
      read_linuxcnc_file(p, fmt::format("the tool table ([EMCIO]TOOL_TABLE of {})", ini.file()));
  if (!text) return Unexpected{text.error()};
  auto t = parse_tool_table(*text, p.string());
  if (!t) return Unexpected{t.error()};
  c.tool_length = std::move(*t);
  return {};
}

/// [KINS]KINEMATICS: the module and whether it switches.
Result<void> read_kinematics(const Ini& ini, const std::string& letters, const std::string& coords,
                             LinuxcncConfig& c) {
  const std::string kins = ini.text("KINS", "KINEMATICS");
  if (kins.rfind("xyzbc-trt-kins", 0) == 0) {
    c.kins = kins.find("identityfirst") != std::string::npos ? LinuxcncKins::Identity
                                                             : LinuxcncKins::XyzbcTrt;
    c.switchable = true;
    if (letters != "XYZBC") {
      return fail(ErrorCode::Unsupported,
                  fmt::format("xyzbc-trt-kins with [TRAJ]COORDINATES = {}: only XYZBC is "
                              "modelled",
                              coords),
                  ini.pos("TRAJ", "COORDINATES"));
    }
    return {};
  }
  if (kins.rfind("trivkins", 0) == 0) {
    c.kins = LinuxcncKins::Identity;
    return {};
  }
  return fail(
      ErrorCode::Unsupported,
      fmt::format("[KINS]KINEMATICS = '{}': rotsync models xyzbc-trt-kins and trivkins", kins),
      ini.pos("KINS", "KINEMATICS"));
}

}  // namespace

Result<std::string> read_linuxcnc_file(const std::filesystem::path& file, std::string_view what) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::status(file, ec))) {
    return fail(ErrorCode::Io,
                fmt::format("cannot read '{}' ({}): it does not exist (No such file or directory)",
                            file.string(), what));
  }
  // The one bounded reader: a directory, FIFO or device is refused with the reason.
  auto text = io::read_regular_file(file, k_max_linuxcnc_file_bytes);
  if (!text) return fail(ErrorCode::Io, fmt::format("{} ({})", text.error().message, what));
  return text;
}

Result<LinuxcncConfig> parse_linuxcnc_ini(std::string_view text, const std::string& file,
                                          const std::filesystem::path& dir) {
  Ini ini;
  ROTSYNC_TRY(ini.parse(text, file, dir));
  LinuxcncConfig c;
  c.file = file;
  c.warnings = ini.warnings;
  for (auto [key, want] : {std::pair{"LINEAR_UNITS", "mm"}, std::pair{"ANGULAR_UNITS", "deg"}}) {
    const std::string v = ini.text("TRAJ", key);
    if (!v.empty() && v != want && !(want == std::string("deg") && v == "degree")) {
      return fail(ErrorCode::Unsupported,
                  fmt::format("[TRAJ]{} = {}: only {} is modelled", key, v, want),
                  ini.pos("TRAJ", key));
    }
  }
  auto servo = ini.number("EMCMOT", "SERVO_PERIOD", std::nullopt, 1e4, 1e8, "ns");
  if (!servo) return Unexpected{servo.error()};
  c.servo_period_s = *servo * 1e-9;
  auto vmax = ini.number("TRAJ", "MAX_LINEAR_VELOCITY", std::nullopt, 1e-3, 1e6, "mm/s");
  if (!vmax) return Unexpected{vmax.error()};
  c.max_linear_velocity = *vmax;
  auto arc = ini.number("TRAJ", "ARC_BLEND_ENABLE", 1.0, 0.0, 1.0, "");
  if (!arc) return Unexpected{arc.error()};
  c.arc_blend_enable = *arc != 0.0;
  auto depth = ini.number("TRAJ", "ARC_BLEND_OPTIMIZATION_DEPTH", 50.0, 0.0, 1e4, "");
  if (!depth) return Unexpected{depth.error()};
  c.arc_blend_optimization_depth = static_cast<int>(*depth);
  auto kink = ini.number("TRAJ", "ARC_BLEND_KINK_RATIO", 0.1, 0.0, 1e3, "");
  if (!kink) return Unexpected{kink.error()};
  c.arc_blend_kink_ratio = std::clamp(*kink, 0.001, 0.7071);  // as LinuxCNC's planner clamps it
  auto gap = ini.number("TRAJ", "ARC_BLEND_GAP_CYCLES", 4.0, 0.0, 1e6, "");
  if (!gap) return Unexpected{gap.error()};
  c.arc_blend_gap_cycles = static_cast<int>(*gap);
  auto ramp = ini.number("TRAJ", "ARC_BLEND_RAMP_FREQ", 100.0, 0.0, 1e9, "Hz");
  if (!ramp) return Unexpected{ramp.error()};
  c.arc_blend_ramp_freq = *ramp;
  // rs274ngc's limits: the default is also the largest value (inch units are not modelled;
  // the _INCH key is checked as LinuxCNC checks it)
  auto arc_tol_in = ini.number("RS274NGC", "CENTER_ARC_RADIUS_TOLERANCE_INCH", 0.002828, 0.00004,
                               2.0 * 0.001 * 1.4142135623730951, "inch");
  if (!arc_tol_in) return Unexpected{arc_tol_in.error()};
  auto arc_tol =
      ini.number("RS274NGC", "CENTER_ARC_RADIUS_TOLERANCE_MM", c.center_arc_radius_tolerance_mm,
                 0.001, c.center_arc_radius_tolerance_mm, "mm");
  if (!arc_tol) return Unexpected{arc_tol.error()};
  c.center_arc_radius_tolerance_mm = *arc_tol;
  auto feed_scale = ini.number("DISPLAY", "MAX_FEED_OVERRIDE", 1.0, 0.0, 1e3, "");
  if (!feed_scale) return Unexpected{feed_scale.error()};
  c.max_feed_scale = *feed_scale;
  auto io = ini.number("EMCIO", "CYCLE_TIME", 0.1, 0.0, 10.0, "s");
  if (!io) return Unexpected{io.error()};
  c.io_cycle_s = *io;
  auto task = ini.number("TASK", "CYCLE_TIME", 0.1, 1e-5, 10.0, "s");
  if (!task) return Unexpected{task.error()};
  c.task_cycle_s = *task;

  std::string coords = ini.text("TRAJ", "COORDINATES");
  if (coords.empty()) coords = "XYZBC";
  std::string letters;
  for (char ch : coords) {
    if (std::isspace(static_cast<unsigned char>(ch))) continue;
    const char up = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (std::string("XYZABC").find(up) == std::string::npos) {
      return fail(ErrorCode::Unsupported,
                  fmt::format("[TRAJ]COORDINATES = {}: only X Y Z A B C are modelled", coords),
                  ini.pos("TRAJ", "COORDINATES"));
    }
    letters += up;
  }
  ROTSYNC_TRY(read_axes_and_joints(ini, letters, c));
  ROTSYNC_TRY(read_kinematics(ini, letters, coords, c));
  ROTSYNC_TRY(read_kins_parameters(ini, dir, c));
  ROTSYNC_TRY(read_tool_table(ini, dir, c));
  return c;
}

Result<LinuxcncConfig> read_linuxcnc_ini(const std::filesystem::path& file) {
  auto text = read_linuxcnc_file(file, "the LinuxCNC INI");
  if (!text) return Unexpected{text.error()};
  return parse_linuxcnc_ini(*text, file.string(), file.parent_path());
}

kinematics::Machine linuxcnc_machine(const LinuxcncConfig& cfg, double tool_length_mm) {
  using kinematics::Mount;
  kinematics::Machine m;
  m.name = "linuxcnc-ini";
  m.description = fmt::format(
      "xyzbc-trt-kins of {}: rotation point ({}, {}, {}) mm, x-offset {} mm, z-offset {} mm",
      cfg.file, cfg.rot_point[0], cfg.rot_point[1], cfg.rot_point[2], cfg.x_offset, cfg.z_offset);
  const Vec3 r(cfg.rot_point[0], cfg.rot_point[1], cfg.rot_point[2]);
  const Vec3 d(cfg.x_offset, 0.0, cfg.z_offset);
  for (std::size_t i = 0; i < 3; ++i) {
    m.linear[i].min_mm = cfg.joint_min[i];
    m.linear[i].max_mm = cfg.joint_max[i];
    m.linear[i].max_velocity_mm_s = cfg.axis[i].max_velocity;
    m.linear[i].max_accel_mm_s2 = cfg.axis[i].max_acceleration;
  }
  const auto rotary = [&](std::size_t joint, std::size_t axis, char name, const Vec3& dir,
                          const Vec3& centre) {
    kinematics::RotaryAxis a;
    a.name = name;
    a.mount = Mount::Table;
    a.direction = dir;
    a.centre = centre;
    a.min_rad = deg_to_rad(cfg.joint_min[joint]);
    a.max_rad = deg_to_rad(cfg.joint_max[joint]);
    a.max_velocity_rad_s = deg_to_rad(cfg.axis[axis].max_velocity);
    a.max_accel_rad_s2 = deg_to_rad(cfg.axis[axis].max_acceleration);
    return a;
  };
  m.rotary[0] = rotary(3, 4, 'B', Vec3::UnitY(), r + d);
  m.rotary[1] = rotary(4, 5, 'C', Vec3::UnitZ(), r);
  m.tool_length_mm = tool_length_mm;
  return m;
}

}  // namespace rotsync::nc
