// The motion builder of the NC reader: a block's end point (linear and rotary words, tool
// vectors by inverse kinematics), arc centres, and the path points of the move (arcs as
// Path arcs with their tessellation within the chord tolerance, machine-axis moves
// linearised within it). See reader_impl.hpp.

#include <algorithm>
#include <cmath>

#include "reader_impl.hpp"
#include "rotsync/limits.hpp"

namespace rotsync::nc::detail {

std::array<double, 5> Reader::programmed() const {
  if (tcp_) {
    const Vec3 q = from_wcs(tip_);  // in the tilted plane, if one is active
    return {q.x(), q.y(), q.z(), rot_[0], rot_[1]};
  }
  return {lin_.x(), lin_.y(), lin_.z(), rot_[0], rot_[1]};
}

void Reader::push_point(const Vec3& tip, const std::array<double, 2>& r, double feed_mm_s,
                        Motion mo, int line) {
  PendingOrientations& q = pending_;
  if (r != orient_rot_) {
    q.r1[q.n] = r[0], q.r2[q.n] = r[1];
    q.at[q.n++] = pts_.size();
    orient_rot_ = r;
  }
  PathPoint& p = pts_.emplace_back();
  p.tip = tip;
  p.rotary = r;
  p.feed_mm_s = feed_mm_s;
  p.motion = mo;
  p.source_line = line;
  p.block_number = block_n_;
  // (Filled while the points are still in the cache.)
  if (q.n == q.k_block || pts_.size() - oriented_ >= 4 * q.k_block) orient_points();
}

void Reader::orient_points() {
  PendingOrientations& q = pending_;
  std::array<double, PendingOrientations::k_block> x, y, z, c1, s1, c2, s2;
  // The trig of a block at once (vectorised, as the simulator's of its commanded angles).
  kinematics::axis_trig(q.r1.data(), q.r2.data(), q.n, c1.data(), s1.data(), c2.data(), s2.data());
  pm_.orientation(kinematics::PointBlock{x.data(), y.data(), z.data()},
                  kinematics::TrigBlock{{c1.data(), c2.data()}, {s1.data(), s2.data()}}, q.n);
  std::size_t j = 0;
  for (std::size_t i = oriented_; i < pts_.size(); ++i) {
    if (j < q.n && q.at[j] == i) {
      orient_ = Vec3(x[j], y[j], z[j]);
      ++j;
    }
    pts_[i].orientation = orient_;
  }
  oriented_ = pts_.size();
  q.n = 0;
}

Unexpected Reader::no_rotary_axis(const Block& b, char L) const {
  return error(b.line, b.column(L),
               fmt::format("word '{}': machine '{}' has no {} axis (its rotary axes are {} and "
                           "{}; the reader's machine must be the program's)",
                           L, m_.name, L, m_.rotary[0].name, m_.rotary[1].name));
}

Result<std::array<double, 5>> Reader::end_point(const Block& b, MotionMode mo,
                                                const std::array<double, 5>& p0) const {
  const int ln = b.line;
  const double unit = inch_ ? k_mm_per_inch : 1.0;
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
    auto r = rotary_word(b, L);
    if (!r) return Unexpected{r.error()};
    const int idx = *r;
    const double v = rotary_to_rad(idx, b.get(L));
    const bool inc = !absolute_ || ((b.incr >> (L - 'A')) & 1u);
    p1[static_cast<std::size_t>(3 + idx)] = inc ? p0[static_cast<std::size_t>(3 + idx)] + v : v;
  }
  // Tool vector (Fanuc G43.5 I J K, Siemens A3= B3= C3=, Heidenhain LN TX TY TZ): the
  // orientation at the block's end; the rotary angles follow by IK. Components left out
  // are 0 (Fanuc, Siemens; Heidenhain writes all three).
  const bool fanuc_vec =
      tcp_ && tcp_vector_ && !is_arc(mo) && (b.has('I') || b.has('J') || b.has('K'));
  if (b.vec_mask) {
    const char* what = d_ == Dialect::Siemens ? "A3= B3= C3=" : "TX TY TZ";
    if (!tcp_) {
      return error(ln, b.vec_col,
                   fmt::format("tool vector {} needs tool center point control ({})", what,
                               d_ == Dialect::Siemens ? "TRAORI" : "FUNCTION TCPM or M128"));
    }
    if (is_arc(mo))
      return error(ln, b.vec_col,
                   fmt::format("tool vector {} in a circle block is not supported", what));
  }
  if (fanuc_vec || b.vec_mask) {
    const Vec3 vp = b.vec_mask ? Vec3(b.vec[0], b.vec[1], b.vec[2])
                               : Vec3(b.has('I') ? b.get('I') : 0.0, b.has('J') ? b.get('J') : 0.0,
                                      b.has('K') ? b.get('K') : 0.0);
    const Vec3 v = frame_ ? Vec3(frame_->rot * vp) : vp;  // in the tilted plane
    const int col = b.vec_mask   ? b.vec_col
                    : b.has('I') ? b.column('I')
                    : b.has('J') ? b.column('J')
                                 : b.column('K');
    const char* what = b.vec_mask ? (d_ == Dialect::Siemens ? "A3= B3= C3=" : "TX TY TZ") : "I J K";
    if (v.norm() < 1e-9)
      return error(ln, col, fmt::format("tool vector {} must not be zero", what));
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
  return p1;
}

Result<Vec3> Reader::arc_centre(const Block& b, MotionMode mo, int motion_col,
                                const std::array<double, 5>& p0,
                                const std::array<double, 5>& p1) const {
  const int ln = b.line;
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  const std::array<int, 3> axes = plane_axes();
  const int u = axes[0], v = axes[1];
  static constexpr char k_off[3] = {'I', 'J', 'K'};
  Vec3 c = Vec3(p0[0], p0[1], p0[2]);
  if (d_ == Dialect::Heidenhain) {
    if (b.radius_arc) {
      if (!b.has('R')) return error(ln, b.first_col, "CR block needs R");
    } else if (!hh_centre_) {
      return error(ln, b.first_col, "circle block C without a centre: program CC first");
    }
    if (!b.radius_arc) {
      c[0] = (*hh_centre_)[0];
      c[1] = (*hh_centre_)[1];
      return c;
    }
  }
  // Siemens CR= is the radius word (as R of the other dialects).
  if (b.has('R') || b.geo.cr.has_value()) {
    // Radius format: centre on the perpendicular bisector; R < 0 takes the long way.
    const double rword = b.geo.cr ? *b.geo.cr : b.get('R');
    const int rcol = b.geo.cr ? b.geo.cr_col : b.column('R');
    const char* rname = b.geo.cr ? "CR=" : "R";
    const double r = rword * unit;
    const double du = p1[static_cast<std::size_t>(u)] - p0[static_cast<std::size_t>(u)];
    const double dv = p1[static_cast<std::size_t>(v)] - p0[static_cast<std::size_t>(v)];
    const double d = std::hypot(du, dv);
    if (d < 1e-12)
      return error(ln, rcol, fmt::format("{} arc with the end point equal to the start", rname));
    if (std::abs(r) < d / 2 - 1e-6) {
      return error(ln, rcol,
                   fmt::format("arc radius {}{} is shorter than half the chord {:.6f} mm", rname,
                               rword, d / 2));
    }
    const double h = std::sqrt(std::max(0.0, r * r - d * d / 4));
    // Left of the chord for CCW short arcs.
    double s = (mo == MotionMode::ArcCcw) == (r > 0) ? 1.0 : -1.0;
    c[u] = p0[static_cast<std::size_t>(u)] + du / 2 - s * h * dv / d;
    c[v] = p0[static_cast<std::size_t>(v)] + dv / 2 + s * h * du / d;
    return c;
  }
  bool any = false;
  for (int a : {u, v}) {
    const char L = k_off[a];
    if (b.has(L)) {
      any = true;
      c[a] = (arc_abs_ ? 0.0 : p0[static_cast<std::size_t>(a)]) + b.get(L) * unit;
    }
  }
  if (!any) {
    return error(ln, motion_col,
                 fmt::format("arc {} needs the centre ({}, {}) or {}", g_word(mo), k_off[u],
                             k_off[v], d_ == Dialect::Siemens ? "CR=" : "R"));
  }
  return c;
}

Result<ArcGeom> Reader::block_arc(const Block& b, MotionMode mo, int motion_col,
                                  const std::array<double, 5>& p0,
                                  const std::array<double, 5>& p1) const {
  const int ln = b.line;
  if (mo == MotionMode::Cip) {
    return cip_arc(b, Vec3(p0[0], p0[1], p0[2]), Vec3(p1[0], p1[1], p1[2]), motion_col);
  }
  auto centre = arc_centre(b, mo, motion_col, p0, p1);
  if (!centre) return Unexpected{centre.error()};
  const std::array<int, 3> axes = plane_axes();
  const auto u = static_cast<std::size_t>(axes[0]), v = static_cast<std::size_t>(axes[1]);
  // End point on the circle.
  const double r0 = std::hypot(p0[u] - (*centre)[axes[0]], p0[v] - (*centre)[axes[1]]);
  const double r1 = std::hypot(p1[u] - (*centre)[axes[0]], p1[v] - (*centre)[axes[1]]);
  if (std::abs(r0 - r1) > std::max(0.002, 1e-4 * r0)) {
    return error(ln, motion_col,
                 fmt::format("arc end point is not on the circle: start radius {:.6f} mm, end "
                             "radius {:.6f} mm",
                             r0, r1));
  }
  if (r0 < 1e-9) return error(ln, motion_col, "arc radius is zero");
  const bool full = std::abs(p1[u] - p0[u]) < 1e-9 && std::abs(p1[v] - p0[v]) < 1e-9;
  // LinuxCNC P: the number of turns, P1 the plain arc, each more one full turn more.
  int extra_turns = 0;
  if (d_ == Dialect::Linuxcnc && b.has('P')) {
    const double pw = b.get('P');
    if (!(pw >= 1.0 && pw <= 1e6) || pw != std::floor(pw)) {
      return error(ln, b.column('P'),
                   fmt::format("arc turns P{:g}: must be a whole number in [1, 1000000]", pw));
    }
    extra_turns = static_cast<int>(pw) - 1;
  }
  return plane_arc(Vec3(p0[0], p0[1], p0[2]), Vec3(p1[0], p1[1], p1[2]), *centre, axes, mo, full,
                   extra_turns);
}

Result<void> Reader::move(const Block& b, MotionMode mo, int motion_col) {
  const std::array<double, 5> p0 = programmed();
  auto p1 = end_point(b, mo, p0);
  if (!p1) return Unexpected{p1.error()};
  if (mo != MotionMode::Cip && !is_arc(mo)) return emit(b, *p1, mo, nullptr, motion_col);
  auto arc = block_arc(b, mo, motion_col, p0, *p1);
  if (!arc) return Unexpected{arc.error()};
  return emit(b, *p1, mo, &*arc, motion_col);
}

std::optional<PathArc> Reader::wcs_arc(const ArcGeom& g, const std::array<double, 5>& p0,
                                       const std::array<double, 5>& p1) const {
  if (!tcp_ && (p1[3] != p0[3] || p1[4] != p0[4])) return std::nullopt;  // a curve, not an arc
  // Programmed XYZ -> WCS tip: the frame under TCP, else the forward kinematics at the
  // standing rotary axes; both rigid, so the arc maps to an arc.
  const auto map = [&](const Vec3& q) {
    return tcp_ ? to_wcs(q)
                : kinematics::forward_tip(pm_, Axes5{{q.x(), q.y(), q.z(), p0[3], p0[4]}});
  };
  PathArc a;
  a.centre = map(g.centre);
  a.e1 = map(g.centre + g.e1) - a.centre;
  a.e2 = map(g.centre + g.e2) - a.centre;
  const Vec3 n = map(g.centre + g.n) - a.centre;
  a.radius = g.radius;
  a.sweep = g.sweep;
  a.rise = g.rise;
  const double tol = 1e-12 * (1.0 + a.centre.cwiseAbs().maxCoeff());
  if (!(std::abs(a.e1.norm() - 1.0) <= tol && std::abs(a.e2.norm() - 1.0) <= tol &&
        std::abs(a.e1.dot(a.e2)) <= tol && (a.normal() - n).norm() <= 1e3 * tol && g.radius > 0.0 &&
        g.radius <= 1e7 && std::abs(g.sweep) > 0.0)) {
    return std::nullopt;
  }
  a.e1.normalize();
  a.e2 = (a.e2 - a.e2.dot(a.e1) * a.e1).normalized();
  return a;
}

Result<void> Reader::check_travel(const Block& b, const std::array<double, 5>& p1, int col) {
  // The block's end point must lie within the machine's travel (a control refuses it).
  const bool rotary_inside = p1[3] >= travel_lo_[3] && p1[3] <= travel_hi_[3] &&
                             p1[4] >= travel_lo_[4] && p1[4] <= travel_hi_[4];
  Vec3 tip;
  if (tcp_) {
    // Rotations keep lengths: |linear axes| <= |tip| + reach, within the travel's inner
    // radius needs no inverse kinematics (nearly every block of a part program).
    tip = to_wcs(Vec3(p1[0], p1[1], p1[2]));
    if (rotary_inside && tip.squaredNorm() < inner_tip_r2_) {
      return {};
    }
  }
  const kinematics::AxisTrig& t = trig({p1[3], p1[4]});
  const Vec3 lin = tcp_ ? pm_.linear_for(tip, t) : Vec3(p1[0], p1[1], p1[2]);
  const Axes5 end_axes{{lin.x(), lin.y(), lin.z(), p1[3], p1[4]}};
  // Within the limits themselves: no violation (the check allows a little more).
  bool inside = rotary_inside;
  for (std::size_t i = 0; i < 3; ++i) {
    inside = inside && end_axes[i] >= travel_lo_[i] && end_axes[i] <= travel_hi_[i];
  }
  if (inside) return {};
  const std::string v = kinematics::travel_violation(m_, end_axes);
  if (v.empty()) return {};
  const char axis = v[0];
  const int where = axis >= 'A' && axis <= 'Z' && b.has(axis) ? b.column(axis) : col;
  return fail(ErrorCode::LimitExceeded,
              fmt::format("the end point of this block puts axis {} on machine '{}'", v, m_.name),
              SourcePos{file_, b.line, where});
}

Result<void> Reader::first_motion(const Block& b, const std::array<double, 5>& p1, MotionMode mo,
                                  int col) {
  const int ln = b.line;
  // A feed move needs a feed even when it is the first one (whose start is unknown).
  if (mo != MotionMode::Rapid && !inverse_time_ && !(feed_mm_min_ > 0.0)) {
    return error(ln, col, "feed move without a feed: program F before or in this block");
  }
  if (mo != MotionMode::Rapid && inverse_time_ && !b.has('F')) {
    return error(ln, col, "G93 (inverse time): every feed block needs its own F (1/min)");
  }
  if (mo != MotionMode::Rapid) {
    warn(ln, col,
         "the first motion block is not a rapid move: the simulation starts at its "
         "end point (the position before it is unknown)");
  }
  started_ = true;
  rot_ = {p1[3], p1[4]};
  if (tcp_) {
    tip_ = to_wcs(Vec3(p1[0], p1[1], p1[2]));
    lin_ = pm_.linear_for(tip_, trig(rot_));
  } else {
    lin_ = Vec3(p1[0], p1[1], p1[2]);
    tip_ = pm_.forward_tip(lin_, trig(rot_));
  }
  push_point(tip_, rot_, 0.0, Motion::Feed, ln);
  pts_.back().dwell_s = pending_dwell_;
  if (pending_dwell_ > 0) pts_.back().exact_stop = true;
  return {};
}

Result<int> Reader::arc_chords(const ArcGeom& arc, int ln, int col) {
  const double radius = arc.radius;
  const double tol = std::min(opt_.chord_tol_mm, 0.5 * radius);
  const double step = 2.0 * std::acos(1.0 - tol / radius);
  const double want = std::ceil(std::abs(arc.sweep) / step);
  if (!(want <= 100000.0) && std::abs(arc.sweep) > 2 * k_pi + 1e-9) {
    return error(ln, col,
                 fmt::format("helix of {:.0f} turns at radius {:.3f} mm needs {:.3g} chords "
                             "within the chord tolerance (at most 100000 per block)",
                             std::abs(arc.sweep) / (2 * k_pi), radius, want));
  }
  if (!(want <= 100000.0)) {
    warn(ln, col,
         fmt::format("arc of radius {:.3f} mm: linearised with 100000 chords, "
                     "coarser than the chord tolerance",
                     radius));
    return 100000;
  }
  return std::max(1, static_cast<int>(want));
}

int Reader::machine_move_steps(const std::array<double, 5>& p0, const std::array<double, 5>& p1,
                               double lxyz) const {
  if (tcp_ || (p1[3] == p0[3] && p1[4] == p0[4])) return 1;
  // Machine-axis interpolation: the tip path is curved; sample it within the tolerance.
  const double reach = std::max(tip_.norm(), Vec3(p1[0], p1[1], p1[2]).norm()) + lxyz +
                       std::abs(m_.tool_length_mm) + m_.rotary[0].centre.norm() +
                       m_.rotary[1].centre.norm() + 1.0;
  const double step = std::sqrt(8.0 * opt_.chord_tol_mm / reach);
  const double dr = std::max(std::abs(p1[3] - p0[3]), std::abs(p1[4] - p0[4]));
  const double want = std::ceil(dr / step);
  return !(want <= 100000.0) ? 100000 : std::max(1, static_cast<int>(want));
}

Result<double> Reader::block_minutes(const Block& b, MotionMode mo, double lxyz, double lrot_deg,
                                     int col) const {
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  if (mo == MotionMode::Rapid) return (lxyz > 1e-12 ? lxyz : lrot_deg) / opt_.rapid_rate_mm_min;
  if (inverse_time_) {
    if (!b.has('F')) {
      return error(b.line, col, "G93 (inverse time): every feed block needs its own F (1/min)");
    }
    return 1.0 / b.get('F');
  }
  if (!(feed_mm_min_ > 0.0)) {
    return error(b.line, col, "feed move without a feed: program F before or in this block");
  }
  return (lxyz > 1e-12 ? lxyz : lrot_deg / unit) / (feed_mm_min_ * unit);
}

void Reader::emit_points(const Segment& s) {
  const std::array<double, 5>& p0 = s.p0;
  const std::array<double, 5>& p1 = s.p1;
  const int n = s.n;
  const std::size_t first_point = pts_.size();
  const auto arc_index = static_cast<std::int32_t>(arcs_.size());
  std::optional<PathArc> exact = s.exact;
  bool constant_tip_feed = s.constant_tip_feed && (!s.arc || exact);
  for (int k = 1; k <= n; ++k) {
    std::array<double, 5> q;
    const double f = static_cast<double>(k) / n;
    if (k == n) {
      q = p1;
    } else {
      for (std::size_t i = 0; i < 5; ++i) q[i] = p0[i] + f * (p1[i] - p0[i]);
      if (s.arc) {
        const Vec3 x = s.arc->at(f);
        q[0] = x.x();
        q[1] = x.y();
        q[2] = x.z();
      }
    }
    const Vec3 tip = tcp_ ? to_wcs(Vec3(q[0], q[1], q[2]))
                          : pm_.forward_tip(Vec3(q[0], q[1], q[2]), trig({q[3], q[4]}));
    const double len = (tip - pts_.back().tip).norm();
    double feed = constant_tip_feed ? s.tip_feed : len / s.t_sub_s;
    if (!(feed > 0.0) || !std::isfinite(feed)) {
      feed = s.tip_feed > 0.0 ? s.tip_feed : 1.0;  // a zero-length segment: takes no time
      if (!zero_time_warned_ && s.t_sub_s > 0.0) {
        zero_time_warned_ = true;
        warn(s.line, s.col,
             "the tool tip does not move in this block: the simulation, timed by the "
             "tool-tip path length, runs it (and any like it) in no time");
      }
    }
    push_point(tip, {q[3], q[4]}, feed, s.motion, s.line);
    if (exact) {
      PathPoint& pt = pts_.back();
      pt.arc = arc_index;
      pt.arc_f = k == n ? 1.0 : f;
      // A point off the arc beyond rounding (the end beyond the control's tolerance): the
      // block stays chords.
      const double off = (tip - exact->at(pt.arc_f)).norm();
      const double scale = 1.0 + exact->centre.cwiseAbs().maxCoeff() + exact->radius;
      if (!(off <= (k == n ? std::max(0.01, 1e-3 * exact->radius) : 1e-10 * scale))) {
        for (std::size_t i = first_point; i < pts_.size(); ++i) {
          pts_[i].arc = -1;
          const double chord = (pts_[i].tip - pts_[i - 1].tip).norm() / s.t_sub_s;
          if (chord > 0.0 && std::isfinite(chord)) pts_[i].feed_mm_s = chord;
        }
        exact.reset();
        constant_tip_feed = false;
      }
    }
  }
  if (exact) arcs_.push_back(*exact);
}

Result<void> Reader::emit(const Block& b, const std::array<double, 5>& p1, MotionMode mo,
                          const ArcGeom* arc, int col) {
  const int ln = b.line;
  const std::array<double, 5> p0 = programmed();
  ROTSYNC_TRY(check_travel(b, p1, col));
  ++prog_.motion_blocks;
  // First motion: its end point is where the simulation starts.
  if (!started_) return first_motion(b, p1, mo, col);
  // Sub-points in programmed coordinates, with their programmed XYZ length.
  Segment s;
  s.p0 = p0;
  s.p1 = p1;
  double lxyz = 0.0;
  if (arc) {
    auto chords = arc_chords(*arc, ln, col);
    if (!chords) return Unexpected{chords.error()};
    s.n = *chords;
    lxyz = std::hypot(std::abs(arc->sweep) * arc->radius, arc->rise);
  } else {
    lxyz = std::sqrt((p1[0] - p0[0]) * (p1[0] - p0[0]) + (p1[1] - p0[1]) * (p1[1] - p0[1]) +
                     (p1[2] - p0[2]) * (p1[2] - p0[2]));
    s.n = machine_move_steps(p0, p1, lxyz);
  }
  if (p1 == p0 && !arc) {
    --prog_.motion_blocks;  // no motion
    return {};
  }
  // Block duration, min.
  const bool rapid = mo == MotionMode::Rapid;
  const double lrot_deg =
      rad_to_deg(std::sqrt((p1[3] - p0[3]) * (p1[3] - p0[3]) + (p1[4] - p0[4]) * (p1[4] - p0[4])));
  auto t_min = block_minutes(b, mo, lxyz, lrot_deg, col);
  if (!t_min) return Unexpected{t_min.error()};
  s.t_sub_s = 60.0 * *t_min / s.n;
  // One rule for sizes: the points this block adds, counted before they are made.
  if (static_cast<double>(pts_.size()) + s.n > k_max_path_points) {
    fatal_ = true;  // reading on could only fail again at every move
    return error(ln, col,
                 fmt::format("the program needs more than {:.3g} path points (this block adds "
                             "{}, linearised at a chord tolerance of {:g} mm): raise the chord "
                             "tolerance or split the program",
                             k_max_path_points, s.n, opt_.chord_tol_mm));
  }
  // Exact stop before a rapid (the control decelerates to a stop).
  if (rapid) pts_.back().exact_stop = true;
  s.motion = rapid ? Motion::Rapid : Motion::Feed;
  // The constant tip feed of a TCP block (exact, no division round-off).
  // (Arc chords are shorter than the arc: their feed follows from the arc's duration.)
  // An arc whose tool-tip path is the arc becomes a Path arc (its points on it, timed by its
  // length): the feed is the programmed one on every part.
  s.arc = arc;
  if (arc && !rapid) s.exact = wcs_arc(*arc, p0, p1);
  s.constant_tip_feed =
      !inverse_time_ && lxyz > 1e-12 && (tcp_ || (p1[3] == p0[3] && p1[4] == p0[4]));
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  s.tip_feed = mm_per_min_to_mm_per_s(rapid ? opt_.rapid_rate_mm_min : feed_mm_min_ * unit);
  s.line = ln;
  s.col = col;
  emit_points(s);
  if (rapid) pts_.back().exact_stop = true;
  // New state.
  rot_ = {p1[3], p1[4]};
  if (tcp_) {
    tip_ = to_wcs(Vec3(p1[0], p1[1], p1[2]));
  } else {
    lin_ = Vec3(p1[0], p1[1], p1[2]);
    tip_ = pts_.back().tip;
  }
  return {};
}

}  // namespace rotsync::nc::detail
