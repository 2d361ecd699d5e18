// Siemens CYCLE800 (swivel plane) of the NC reader, onto the tilted-plane frames of
// frames.cpp. Read: the reset CYCLE800(), the axis-by-axis swivel modes (_MODE 57, 27, 39,
// 45, 30, 54), the direct mode 192 (rotary axis positions), new and additive planes, the reference
// point X0 Y0 Z0 and the zero point X1 Y1 Z1 of the rotated plane, retraction 0/1/2/5, direction
// -1/0/+1, the plane _DMODE. Every other value is a located error naming the parameter and what is
// read. See docs/nc-dialects.md.

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>

#include "reader_impl.hpp"
#include "rotsync/kinematics/tool_frame.hpp"

namespace rotsync::nc::detail {

namespace {

constexpr const char* k_names[Cycle800Args::k_max] = {
    "_FR", "_TC", "_ST", "_MODE", "_X0",  "_Y0",   "_Z0",    "_A",    "_B",
    "_C",  "_X1", "_Y1", "_Z1",   "_DIR", "_FR_I", "_DMODE", "_AMODE"};
enum : std::size_t {
  k_fr = 0,
  k_tc,
  k_st,
  k_mode,
  k_x0,
  k_y0,
  k_z0,
  k_a,
  k_b,
  k_c,
  k_x1,
  k_y1,
  k_z1,
  k_dir,
  k_fr_i,
  k_dmode,
  k_amode
};

constexpr const char* k_axis_modes =
    "57 (X, Y, Z), 27 (Z, Y, X), 39 (Z, X, Y), 45 (X, Z, Y), 30 (Y, Z, X), 54 (Y, X, Z)";

/// The rotation about machine-fixed axis `axis` (1 X, 2 Y, 3 Z) by `deg`.
Mat3 rot(int axis, double deg) {
  const Vec3 u = axis == 1 ? Vec3::UnitX() : axis == 2 ? Vec3::UnitY() : Vec3::UnitZ();
  return Eigen::AngleAxisd(deg_to_rad(deg), u).toRotationMatrix();
}

}  // namespace

Result<const char*> Reader::parse_cycle800(std::string_view line, const char* at, int ln, int col) {
  const char* const base = line.data();
  const char* const e = base + line.size();
  auto colof = [&](const char* q) { return static_cast<int>(q - base) + 1; };
  const char* p = at;
  auto skip = [&] {
    while (p < e && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  };
  skip();
  if (p >= e || *p != '(') {
    return error(ln, col,
                 "CYCLE800 needs its arguments in brackets: CYCLE800(_FR, \"_TC\", ...) or "
                 "CYCLE800() (the reset)");
  }
  ++p;
  c800_ = Cycle800Args{};
  skip();
  if (p < e && *p == ')') return p + 1;  // CYCLE800(): the reset
  for (std::size_t k = 0;; ++k) {
    skip();
    if (k >= Cycle800Args::k_max) {
      return error(
          ln, colof(p),
          fmt::format("CYCLE800 takes at most {} arguments (_FR ... _AMODE)", Cycle800Args::k_max));
    }
    c800_.col[k] = colof(p);
    if (p < e && *p == '"') {  // a name: only _TC
      const char* q =
          static_cast<const char*>(std::memchr(p + 1, '"', static_cast<std::size_t>(e - p - 1)));
      if (!q) return error(ln, colof(p), "CYCLE800: '\"' is not closed on this line");
      if (k != k_tc) {
        return error(
            ln, colof(p),
            fmt::format("CYCLE800 {} (argument {}) needs a number, not a name", k_names[k], k + 1));
      }
      c800_.tc.assign(p + 1, q);
      c800_.given[k] = true;
      p = q + 1;
    } else if (p < e && *p != ',' && *p != ')') {
      if (k == k_tc) {
        return error(ln, colof(p),
                     "CYCLE800 _TC (argument 2) needs the swivel data record's name "
                     "in quotes, e.g. \"TC1\"");
      }
      std::size_t pos = static_cast<std::size_t>(p - base);
      auto v = value(line, pos, ln, false);
      if (!v) return Unexpected{v.error()};
      if (std::abs(*v) > k_max_word_value) {
        return error(ln, colof(p),
                     fmt::format("CYCLE800 {}: number out of range (|value| <= {:g})", k_names[k],
                                 k_max_word_value));
      }
      c800_.v[k] = *v;
      c800_.given[k] = true;
      p = base + pos;
    }
    skip();
    c800_.count = k + 1;
    if (p < e && *p == ',') {
      ++p;
      continue;
    }
    if (p < e && *p == ')') return p + 1;
    return error(
        ln, colof(p),
        fmt::format("CYCLE800: expected ',' or ')' after {} (argument {})", k_names[k], k + 1));
  }
}

Result<void> Reader::retract_along_tool(const Block& b, double mm, std::optional<double> feed,
                                        int col) {
  const std::array<double, 5> now = machine_axes();
  const Axes5 ax{{now[0], now[1], now[2], now[3], now[4]}};
  const Pose pose = kinematics::forward(pm_, ax);
  const Vec3 lin = kinematics::linear_for(pm_, pose.tip + mm * pose.orientation, now[3], now[4]);
  const double saved_feed = feed_mm_min_;
  if (feed) feed_mm_min_ = *feed;
  Result<void> r = machine_axes_move(b, {lin.x(), lin.y(), lin.z(), now[3], now[4]},
                                     feed ? MotionMode::Linear : MotionMode::Rapid, col);
  feed_mm_min_ = saved_feed;
  return r;
}

Result<long> Reader::c800_code(const Block& b, std::size_t k) const {
  const Cycle800Args& a = c800_;
  if (!a.given[k]) return 0L;
  const double v = a.v[k];
  if (v != std::round(v) || std::abs(v) > 1e6) {
    return error(b.line, a.col[k],
                 fmt::format("CYCLE800 {} must be a whole number (got {:g})", k_names[k], v));
  }
  return static_cast<long>(v);
}

Result<Reader::Cycle800Codes> Reader::c800_modes(const Block& b, long fr) const {
  const Cycle800Args& a = c800_;
  const int ln = b.line;
  const int col = b.geo.cycle800_col;
  auto at = [&](std::size_t k) { return a.given[k] ? a.col[k] : col; };
  Cycle800Codes c;
  c.fr = fr;
  // _FR: retraction before swivelling.
  if (fr == 4) {
    return refusal(ln, at(k_fr),
                   "CYCLE800 _FR 4 (maximum retraction in the tool direction, to the "
                   "travel limit; read are _FR 0 none, 1 machine Z, 2 machine Z then "
                   "X Y, 5 incremental in the tool direction by _FR_I)");
  }
  if (fr != 0 && fr != 1 && fr != 2 && fr != 5) {
    return error(ln, at(k_fr),
                 fmt::format("CYCLE800 _FR {} is not a retraction mode (allowed: 0 none, "
                             "1 machine Z, 2 machine Z then X Y, 4 maximum and 5 "
                             "incremental in the tool direction)",
                             fr));
  }
  // _ST: ones digit new (0) or additive (1) plane; hundred thousands digit the tool tip not
  // tracked (0, 1) or tracked (2) while swivelling.
  auto st = c800_code(b, k_st);
  if (!st) return Unexpected{st.error()};
  c.st_plane = *st % 10;
  c.st_tool = *st / 100000;
  if (*st < 0 || c.st_plane > 1 || c.st_tool > 2) {
    return error(ln, at(k_st),
                 fmt::format("CYCLE800 _ST {}: allowed ones digit 0 (new plane) or 1 "
                             "(additive), hundred thousands digit 0, 1 (tool tip not "
                             "tracked) or 2 (tracked)",
                             *st));
  }
  if ((*st / 10) % 10000 != 0) {
    return refusal(ln, at(k_st),
                   fmt::format("CYCLE800 _ST {} (only its ones and hundred thousands "
                               "digits are read; the others must be 0)",
                               *st));
  }
  // _MODE: bits 7-6 the swivel mode, bits 1-0, 3-2, 5-4 the axes of _A, _B, _C (1 X, 2 Y, 3 Z).
  if (!a.given[k_mode]) {
    return error(ln, col,
                 fmt::format("CYCLE800 needs _MODE (argument 4): read are the axis-by-axis "
                             "modes {}",
                             k_axis_modes));
  }
  auto mode = c800_code(b, k_mode);
  if (!mode) return Unexpected{mode.error()};
  const long kind = *mode >> 6;
  if (*mode >= 64 && *mode < 192) {
    return refusal(
        ln, at(k_mode),
        fmt::format("CYCLE800 _MODE {} (swivel mode {}; read are the "
                    "axis-by-axis modes {} and 192, direct)",
                    *mode, kind == 1 ? "solid angle" : "projection angle", k_axis_modes));
  }
  if (*mode > 192 && *mode < 256) {
    return refusal(ln, at(k_mode),
                   fmt::format("CYCLE800 _MODE {} (swivel mode direct with bits 5-0 "
                               "= {}; read is direct as 192, bits 5-0 zero)",
                               *mode, *mode & 63));
  }
  c.direct = *mode == 192;
  c.ax = {static_cast<int>(*mode & 3), static_cast<int>((*mode >> 2) & 3),
          static_cast<int>((*mode >> 4) & 3)};
  const auto& ax = c.ax;
  if (!c.direct && (*mode < 0 || *mode >= 256 || ax[0] == 0 || ax[1] == 0 || ax[2] == 0 ||
                    ax[0] == ax[1] || ax[1] == ax[2] || ax[0] == ax[2])) {
    return error(ln, at(k_mode),
                 fmt::format("CYCLE800 _MODE {} is not an axis sequence; read are the "
                             "axis-by-axis modes {} and 192 (direct)",
                             *mode, k_axis_modes));
  }
  // _DIR, _DMODE, _AMODE: each in its range, else an error (_DIR) or a refusal (a mode that
  // is not read), the message with the code for {}.
  struct RangedCode {
    std::size_t k;
    long lo, hi;
    bool refused;
    const char* what;
    long Cycle800Codes::*field;  // null: only checked
  };
  const RangedCode ranged[] = {
      {k_dir, -1, 1, false,
       "CYCLE800 _DIR {}: allowed -1 (tilting axis <= 0), 0 (no swivelling: the frame only) or "
       "+1 (tilting axis >= 0)",
       &Cycle800Codes::dir},
      {k_dmode, 0, 3, true, "CYCLE800 _DMODE {} (read: 0 the plane kept, 1 G17, 2 G18, 3 G19)",
       &Cycle800Codes::dmode},
      {k_amode, 0, 0, true, "CYCLE800 _AMODE {} (read: 0)", nullptr}};
  for (const RangedCode& r : ranged) {
    auto v = c800_code(b, r.k);
    if (!v) return Unexpected{v.error()};
    if (*v < r.lo || *v > r.hi) {
      const std::string what = fmt::format(fmt::runtime(r.what), *v);
      return r.refused ? refusal(ln, at(r.k), what) : error(ln, at(r.k), what);
    }
    if (r.field) c.*r.field = *v;
  }
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  c.fr_i = a.v[k_fr_i] * unit;
  if (fr == 5 && !(c.fr_i > 0.0)) {
    return error(ln, at(k_fr_i),
                 fmt::format("CYCLE800 _FR 5 needs _FR_I > 0 (the retraction in the "
                             "tool direction, mm; got {:g})",
                             a.v[k_fr_i]));
  }
  return c;
}

Result<std::array<double, 2>> Reader::c800_direct_axes(const Block& b,
                                                       const Cycle800Codes& c) const {
  // Direct (192): _A, _B the positions of rotary axes 1 and 2 (rotsync's reading), the
  // plane the spindle's frame at them (tool axis its Z, X and Y the machine's X and Y as
  // the workpiece sees them). _DIR does not apply.
  const Cycle800Args& a = c800_;
  const int ln = b.line;
  auto at = [&](std::size_t k) { return a.given[k] ? a.col[k] : b.geo.cycle800_col; };
  std::array<double, 2> direct_axes{};
  if (a.v[k_c] != 0.0) {
    return error(ln, at(k_c),
                 fmt::format("CYCLE800 _C {:g} in the direct mode 192 (it takes the "
                             "positions of rotary axes 1 and 2 in _A and _B; _C "
                             "must be 0 or empty)",
                             a.v[k_c]));
  }
  if (c.st_plane == 1) {
    return refusal(ln, at(k_st), "CYCLE800 _ST 1 (an additive plane) with the direct mode 192");
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const std::size_t k = i == 0 ? k_a : k_b;
    const kinematics::RotaryAxis& rx = m_.rotary[i];
    direct_axes[i] = deg_to_rad(a.v[k]);
    if (!(direct_axes[i] >= rx.min_rad && direct_axes[i] <= rx.max_rad)) {
      return error(ln, at(k),
                   fmt::format("CYCLE800 {} {:g}: the position of rotary axis {} ({}) "
                               "is outside its travel [{:g}, {:g}] deg on machine '{}'",
                               k_names[k], a.v[k], i + 1, rx.name, rad_to_deg(rx.min_rad),
                               rad_to_deg(rx.max_rad), m_.name));
    }
  }
  return direct_axes;
}

Result<void> Reader::cycle800(const Block& b) {
  const Cycle800Args& a = c800_;
  const int col = b.geo.cycle800_col;
  if (a.count == 0) return set_frame(b, std::nullopt, col);  // CYCLE800(): swivel frames off
  auto fr = c800_code(b, k_fr);
  if (!fr) return Unexpected{fr.error()};
  if (a.given[k_tc] && a.tc == "0") {  // the swivel data record deselected: frames off
    if (*fr != 0) {
      return refuse(b.line, a.given[k_fr] ? a.col[k_fr] : col,
                    fmt::format("CYCLE800 _FR {} with _TC \"0\" (retraction while the "
                                "swivel data record is deselected)",
                                *fr));
    }
    return set_frame(b, std::nullopt, col);
  }
  auto codes = c800_modes(b, *fr);
  if (!codes) return Unexpected{codes.error()};
  const Cycle800Codes& c = *codes;
  std::array<double, 2> direct_axes{};
  if (c.direct) {
    auto axes = c800_direct_axes(b, c);
    if (!axes) return Unexpected{axes.error()};
    direct_axes = *axes;
  }
  // Axis by axis: rotations about X, Y or Z in the order of _MODE, each about the axis as
  // the ones before turned it: R = R1(_A) R2(_B) R3(_C). Origin X0 Y0 Z0 + R (X1, Y1, Z1).
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  const Mat3 r =
      c.direct ? kinematics::tool_frame(m_, direct_axes[0], direct_axes[1])
               : Mat3(rot(c.ax[0], a.v[k_a]) * rot(c.ax[1], a.v[k_b]) * rot(c.ax[2], a.v[k_c]));
  const Vec3 p0 = Vec3(a.v[k_x0], a.v[k_y0], a.v[k_z0]) * unit;
  const Vec3 p1 = Vec3(a.v[k_x1], a.v[k_y1], a.v[k_z1]) * unit;
  Frame f;
  f.rot = r;
  f.origin = p0 + r * p1;
  if (c.st_plane == 1 && frame_) {  // additive: onto the active plane
    f.rot = frame_->rot * r;
    f.origin = frame_->origin + frame_->rot * (p0 + r * p1);
  }

  // 1. Retraction (rapid), with the axes as they are.
  if (c.fr == 1 || c.fr == 2) {
    const Axes5 ref = kinematics::reference_point(m_, 0);
    std::array<double, 5> target = machine_axes();
    target[2] = ref[2];
    ROTSYNC_TRY(machine_axes_move(b, target, MotionMode::Rapid, col));
    if (c.fr == 2) {
      target[0] = ref[0];
      target[1] = ref[1];
      ROTSYNC_TRY(machine_axes_move(b, target, MotionMode::Rapid, col));
    }
  } else if (c.fr == 5) {
    ROTSYNC_TRY(retract_along_tool(b, c.fr_i, std::nullopt, col));
  }
  // 2. The frame, 3. the rotary axes to its Z (unless _DIR 0), 4. the plane of arcs.
  ROTSYNC_TRY(set_frame(b, f, col));
  const char how = c.st_tool == 2 ? 'M' : 'T';
  if (c.direct) {
    ROTSYNC_TRY(swivel_rotary(b, direct_axes, how, std::nullopt, col));
  } else if (c.dir != 0) {
    ROTSYNC_TRY(orient_rotary(b, f.rot.col(2), how, c.dir > 0 ? '+' : '-', std::nullopt, col));
  }
  if (c.dmode != 0) plane_ = c.dmode == 1 ? Plane::XY : c.dmode == 2 ? Plane::ZX : Plane::YZ;
  // The swivel back to the basic position (a new plane of angles 0 and offsets 0, the form
  // posts write to leave a plane): the plane off once the axes are there, as CYCLE800().
  if (c.st_plane == 0 && a.v[k_a] == 0.0 && a.v[k_b] == 0.0 && a.v[k_c] == 0.0 && p0.isZero(0.0) &&
      p1.isZero(0.0)) {
    return set_frame(b, std::nullopt, col);
  }
  return {};
}

}  // namespace rotsync::nc::detail
