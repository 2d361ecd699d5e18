#include "rotsync/interp/linuxcnc_planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <tuple>
#include <utility>

#include "rotsync/types.hpp"

namespace rotsync::interp {
namespace {

constexpr double k_pos_eps = 1e-12;   // LinuxCNC's TP_POS_EPSILON
constexpr double k_time_eps = 1e-12;  // TP_TIME_EPSILON
constexpr double k_vel_eps = 1e-8;    // TP_VEL_EPSILON
constexpr double k_fuzz = 1e-8;       // CART_FUZZ: smaller displacements count as none
constexpr double k_min_arc_angle = 1e-3;

double saturate(double x, double max) { return x > max ? max : (x < -max ? -max : x); }

struct Line3 {
  std::array<double, 3> u{1.0, 0.0, 0.0};
  double len = 0.0;
  bool zero = true;
};

Line3 line3(const double* a, const double* b) {
  Line3 l;
  double d[3];
  double inf = 0.0;
  for (int i = 0; i < 3; ++i) {
    d[i] = b[i] - a[i];
    inf = std::max(inf, std::abs(d[i]));
  }
  l.len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (inf < k_fuzz) return l;
  l.zero = false;
  for (int i = 0; i < 3; ++i) l.u[static_cast<std::size_t>(i)] = d[i] / l.len;
  return l;
}

/// The time of the slowest moving axis at its own speed (acceleration) limit over a straight
/// move, and the move's XYZ (else ABC) length: emccanon's getStraightVelocity /
/// getStraightAcceleration (tmax, dtot).
std::pair<double, double> straight_time(const std::array<double, 6>& from,
                                        const std::array<double, 6>& to,
                                        const nc::LinuxcncConfig& cfg, bool accel) {
  std::array<double, 6> d{};
  bool cart = false, ang = false;
  for (std::size_t i = 0; i < 6; ++i) {
    d[i] = std::abs(to[i] - from[i]);
    if (!cfg.axis[i].present || d[i] < k_fuzz) d[i] = 0.0;
    if (d[i] > 0.0) (i < 3 ? cart : ang) = true;
  }
  double tmax = 0.0;
  for (std::size_t i = 0; i < 6; ++i) {
    if (d[i] == 0.0) continue;
    if (cart && !ang && i >= 3) continue;
    if (!cart && ang && i < 3) continue;
    const double lim = accel ? cfg.axis[i].max_acceleration : cfg.axis[i].max_velocity;
    tmax = std::max(tmax, d[i] / lim);
  }
  const double dtot = cart ? std::hypot(d[0], d[1], d[2]) : std::hypot(d[3], d[4], d[5]);
  return {tmax, dtot};
}

/// The canonical layer's speed or acceleration of a straight move: the XYZ (else ABC)
/// length over the time the slowest moving axis needs at its own limit. 0 for a move to
/// nowhere.
double straight_limit(const std::array<double, 6>& from, const std::array<double, 6>& to,
                      const nc::LinuxcncConfig& cfg, bool accel) {
  const auto [tmax, dtot] = straight_time(from, to, cfg, accel);
  return tmax > 0.0 ? dtot / tmax : 0.0;
}

using V3 = std::array<double, 3>;
V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 mul(const V3& a, double k) { return {a[0] * k, a[1] * k, a[2] * k}; }
double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double mag(const V3& a) { return std::sqrt(dot(a, a)); }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 unit(const V3& a) {
  const double m = mag(a);
  return m > 0.0 ? mul(a, 1.0 / m) : a;
}
V3 xyz_of(const std::array<double, 6>& p) { return {p[0], p[1], p[2]}; }

constexpr double k_double_fuzz = 2.2204460492503131e-16;
constexpr double k_angle_eps = 1e-6;     // TP_ANGLE_EPSILON
constexpr double k_acc_ratio_tan = 0.5;  // BLEND_ACC_RATIO_TANGENTIAL

/// The canonical layer's limits of an arc (emccanon's ARC_FEED): the planar speed under the
/// slower plane axis and the normal acceleration sqrt(3)/2 of the slower plane axis's, the
/// straight-move times of the helix and rotary axes; {v_max, a_max}.
std::pair<double, double> arc_limits(const std::array<double, 6>& from, const nc::LinuxcncMove& mv,
                                     const nc::LinuxcncConfig& cfg) {
  std::size_t n = 2;
  for (std::size_t k = 0; k < 3; ++k) {
    if (mv.normal[k] != 0.0) n = k;
  }
  const std::size_t a1 = (n + 1) % 3, a2 = (n + 2) % 3;
  const V3 c = mv.center, e = xyz_of(mv.end), st = xyz_of(from);
  const V3 er = sub(e, c), sr = sub(st, c);
  double th0 = std::atan2(sr[a2], sr[a1]), th1 = std::atan2(er[a2], er[a1]);
  const double r0 = std::hypot(sr[a1], sr[a2]), r1 = std::hypot(er[a1], er[a2]);
  constexpr double k_min_angle = 1e-12;
  if (mv.rotation < 0) {
    if (th1 + k_min_angle >= th0) th1 -= 2.0 * k_pi;
  } else if (th1 - k_min_angle <= th0) {
    th1 += 2.0 * k_pi;
  }
  int full_turns = 0;
  if (mv.rotation > 1) full_turns = mv.rotation - 1;
  if (mv.rotation < -1) full_turns = mv.rotation + 1;
  const double full_angle = th1 - th0 + 2.0 * k_pi * full_turns;
  const double spiral = r1 - r0;
  const double dr = spiral / std::abs(full_angle);
  const double r_min = std::min(r0, r1);
  const double r_eff = std::sqrt(dr * dr + r_min * r_min);
  const double v_axes = std::min(cfg.axis[a1].max_velocity, cfg.axis[a2].max_velocity);
  const double a_axes = std::min(cfg.axis[a1].max_acceleration, cfg.axis[a2].max_acceleration);
  const double v_planar = std::min(std::sqrt(a_axes * std::sqrt(3.0) / 2.0 * r_eff), v_axes);
  const double spiral_len = std::hypot(r_min * std::abs(full_angle), spiral);
  const double total = std::hypot(spiral_len, e[n] - st[n]);
  const double t_v = std::max(straight_time(from, mv.end, cfg, false).first, spiral_len / v_planar);
  const double t_a = std::max(straight_time(from, mv.end, cfg, true).first, spiral_len / a_axes);
  return {total / t_v, total / t_a};
}

/// pmCirclePoint: the point at `angle` of the segment's circle (spiral, helix).
V3 circle_point(const LinuxcncPlanner::Segment& s, double angle) {
  V3 p = add(mul(s.c_rtan, std::cos(angle)), mul(s.c_rperp, std::sin(angle)));
  const double scale = angle / s.c_angle;
  p = add(p, mul(unit(p), scale * s.c_spiral));
  p = add(p, mul(s.c_rhelix, scale));
  return add(s.c_center, p);
}

/// pmCircleAngleFromParam: the angle at the fraction t of the fitted planar length.
double circle_angle(const LinuxcncPlanner::Segment& s, double t) {
  if (s.fit_in) t = 1.0 - t;
  const double a = s.fit_b0, b = s.fit_b1, c = -t * s.fit_len;
  const double disc = std::max(b * b - 4.0 * a * c, 0.0);
  const double angle = (2.0 * c) / (-b - std::sqrt(disc));
  return s.fit_in ? s.c_angle - angle : angle;
}

/// pmCircleTangentVector: the unit tangent of the helix at `angle`.
V3 circle_tangent(const LinuxcncPlanner::Segment& s, double angle) {
  const V3 radius = sub(circle_point(s, angle), s.c_center);
  V3 t = cross(s.c_normal, radius);
  t = add(t, mul(s.c_rhelix, 1.0 / s.c_angle));
  t = add(t, mul(unit(radius), s.c_spiral / s.c_angle));
  return unit(t);
}

/// tcGetStartAccelUnitVector: a line's direction; a circle's tangent bent by the normal
/// acceleration at half its requested speed, against `overall` tangentially
/// (tcCircleStartAccelUnitVector, with the segment's acceleration as it stands then).
V3 start_acc(const LinuxcncPlanner::Segment& s, double overall) {
  if (!s.circle) return s.acc_start;
  return unit(add(mul(s.c_tan0, overall), mul(s.c_in0, s.c_acc_n)));
}

bool fit_spiral(LinuxcncPlanner::Segment& s);

/// pmCircleInit (turn as tpAddCircle receives it) and findSpiralArcLengthFit; false if the
/// fit fails as LinuxCNC's does (it then refuses the move).
bool init_circle(LinuxcncPlanner::Segment& s, const V3& start, const V3& end, const V3& center,
                 const V3& normal, int turn) {
  const V3 v = sub(start, center);
  s.c_center = add(center, mul(normal, dot(v, normal) / dot(normal, normal)));
  s.c_normal = unit(normal);
  if (turn < 0) {
    turn = -1 - turn;
    s.c_normal = mul(s.c_normal, -1.0);
  }
  s.c_radius = mag(sub(start, s.c_center));
  s.c_rtan = sub(start, s.c_center);
  s.c_rperp = cross(s.c_normal, s.c_rtan);
  const V3 rh = sub(end, s.c_center);
  V3 r_end = sub(rh, mul(s.c_normal, dot(rh, s.c_normal)));
  s.c_spiral = mag(r_end) - s.c_radius;
  s.c_rhelix = sub(rh, r_end);
  r_end = mul(unit(r_end), s.c_radius);
  if (mag(r_end) == 0.0) r_end = add(r_end, mul(s.c_normal, k_double_fuzz));
  const double d = dot(s.c_rtan, r_end) / (s.c_radius * s.c_radius);
  s.c_angle = d > 1.0 ? 0.0 : (d < -1.0 ? k_pi : std::acos(d));
  if (dot(cross(s.c_rtan, r_end), s.c_normal) < k_double_fuzz) s.c_angle = 2.0 * k_pi - s.c_angle;
  const V3 p1 = sub(start, mul(normal, dot(start, normal) / dot(normal, normal)));
  const V3 p2 = sub(end, mul(normal, dot(end, normal) / dot(normal, normal)));
  if (mag(sub(p1, p2)) < k_fuzz) s.c_angle = 2.0 * k_pi;
  if (turn > 0) s.c_angle += turn * 2.0 * k_pi;
  if (s.c_angle == 0.0) s.c_angle += 1e-6 / 2.0;  // CIRCLE_FUZZ / 2
  return fit_spiral(s);
}

/// findSpiralArcLengthFit of the segment's circle; false where LinuxCNC's fails.
bool fit_spiral(LinuxcncPlanner::Segment& s) {
  double coef = s.c_spiral / s.c_angle, r_min = s.c_radius;
  s.fit_in = s.c_spiral < 0.0;
  if (s.fit_in) {
    coef = -coef;
    r_min += s.c_spiral;
  }
  const double slope0 = std::sqrt(r_min * r_min + coef * coef);
  const double slope1 = std::hypot(r_min + coef * s.c_angle, coef);
  s.fit_b0 = (slope1 - slope0) / (2.0 * s.c_angle);
  s.fit_b1 = slope0;
  s.fit_len = s.fit_b0 * s.c_angle * s.c_angle + s.fit_b1 * s.c_angle;
  return std::abs(circle_angle(s, 1.0) - s.c_angle) <= k_angle_eps;
}

/// pmCircleActualMaxVel: the speed limit of the normal acceleration on the circle's
/// effective radius and the tangential share of `a_max` left; {v, ratio}.
std::pair<double, double> circle_max_vel(const LinuxcncPlanner::Segment& s, double v_max,
                                         double a_max) {
  const double dr = s.c_spiral / s.c_angle;
  const double h2 = dot(s.c_rhelix, s.c_rhelix);
  const double n_inner = dr * dr + s.c_radius * s.c_radius;
  const double r_spiral = std::sqrt(n_inner * n_inner * n_inner) / (n_inner + dr * dr);
  const double r_eff = h2 / r_spiral + r_spiral;
  const double a_n_cut = std::sqrt(1.0 - k_acc_ratio_tan * k_acc_ratio_tan) * a_max;
  const double a_n = v_max * v_max / std::max(r_eff, k_double_fuzz);
  if (a_n > a_n_cut) return {std::sqrt(a_n_cut * r_eff), k_acc_ratio_tan};
  return {v_max, std::sqrt(1.0 - (a_n / a_max) * (a_n / a_max))};
}

/// An upper bound of a segment's planner cycles: a trapezoid at half its acceleration up to
/// its speed (or a triangle), with margins for the discrete update.
double segment_cycle_bound(double len, double v, double a, double dt) {
  const double ah = 0.5 * a;
  const double t = len / v + v / ah + 2.0 * std::sqrt(len / ah);
  return t / dt + 4.0;
}

/// A parabolic blend's speeds (tpComputeBlendVelocity): the accelerations, the lengths the
/// triangle speeds are taken over, the target speeds, the dot product of the end and start
/// acceleration directions and G64 P's tolerance; {v_this, v_next, the net speed}.
struct BlendSpeeds {
  double v_this = 0.0, v_next = 0.0, v_net = 0.0;
};
BlendSpeeds blend_speeds(double acc_this, double acc_next, double len_this, double len_next,
                         double tri_this, double tri_next, double vt_this, double vt_next,
                         double dir_dot, double tolerance) {
  const double reach_this = std::min(std::sqrt(acc_this * tri_this), vt_this);
  const double reach_next = std::min(std::sqrt(acc_next * tri_next), vt_next);
  const double t_reachable = std::min(len_this / reach_this, len_next / reach_next);
  const double t_min_blend = std::max(reach_this / acc_this, reach_next / acc_next);
  const double t_blend = std::min(t_reachable, t_min_blend);
  BlendSpeeds b;
  b.v_this = std::min(reach_this, t_blend * acc_this);
  b.v_next = std::min(reach_next, t_blend * acc_next);
  const double theta = std::acos(-std::clamp(dir_dot, -1.0, 1.0)) / 2.0;
  const double cos_theta = std::cos(theta);
  if (tolerance > 0.0 && cos_theta > std::cos(k_pi / 2.0 - k_min_arc_angle)) {
    const double v_tol = 2.0 * std::sqrt(acc_this * tolerance / cos_theta);
    b.v_this = std::min(b.v_this, v_tol);
    b.v_next = std::min(b.v_next, v_tol);
  }
  b.v_net = std::sin(theta) * (b.v_this + b.v_next) / 2.0;
  return b;
}

/// calculateInscribedDiameter: the limit (acceleration or speed) of the plane with unit
/// normal `n` from the X Y Z axes' limits `b`.
double inscribed_limit(const V3& n, const V3& b) {
  double d = std::max({b[0], b[1], b[2]});
  for (std::size_t k = 0; k < 3; ++k) {
    V3 planar = mul(n, -n[k]);
    planar[k] += 1.0;
    for (double& c : planar) c = std::abs(c);
    planar[k] = std::max(planar[k], k_pos_eps);
    if (b[k] != 0.0) d = std::min(d, b[k] / mag(planar));
  }
  return d;
}

/// The blend arc LinuxCNC 2.9 makes at a junction under G64 (tp.c tpCreate*Blend, blendmath.c):
/// the shared geometry (blendGeom3Init), parameters (blendParamKinematics,
/// blendComputeParameters) and the arc's points; `consume`: it replaces the previous line.
struct LineBlend {
  V3 u_tan1{}, u_tan2{}, u1{}, u2{}, p{}, binormal{}, normal{};
  double theta_tan = 0.0, theta = 0.0, phi = 0.0, l1 = 0.0, l2 = 0.0, tolerance = 0.0;
  double a_max = 0.0, a_n_max = 0.0, v_req = 0.0, v_goal = 0.0, v_plan = 0.0;
  double r_plan = 0.0, d_plan = 0.0;
  V3 start{}, end{}, center{};
  bool consume = false;
  double line_len = 0.0;
};

/// blendGeom3Init: false where the junction is too straight or too sharp for an arc.
bool blend_geom(LineBlend& b, const V3& u_tan1, const V3& u_tan2, const V3& p) {
  b.u_tan1 = b.u1 = u_tan1;
  b.u_tan2 = b.u2 = u_tan2;
  b.p = p;
  b.theta_tan = std::acos(-std::clamp(dot(u_tan1, u_tan2), -1.0, 1.0)) / 2.0;
  if (k_pi / 2.0 - b.theta_tan < k_angle_eps || b.theta_tan < k_angle_eps) return false;
  b.binormal = unit(cross(u_tan1, u_tan2));
  b.normal = unit(sub(u_tan2, u_tan1));
  b.theta = b.theta_tan;
  return true;
}

/// blendParamKinematics (with tcFindBlendTolerance): the tolerance, the plane's acceleration
/// and speed, the blend's requested and worst-case speeds.
void blend_kinematics(LineBlend& b, const LinuxcncPlanner::Segment& prev,
                      const LinuxcncPlanner::Segment& s, const nc::LinuxcncConfig& cfg) {
  b.phi = k_pi - b.theta * 2.0;
  const double t1 = prev.tolerance == 0.0 ? prev.nominal * 0.25 : prev.tolerance;
  const double t2 = s.tolerance == 0.0 ? s.nominal * 0.25 : s.tolerance;
  b.tolerance = std::min({std::min(t1, t2), prev.nominal * 0.25, s.nominal * 0.25});
  const V3 acc_b{cfg.axis[0].max_acceleration, cfg.axis[1].max_acceleration,
                 cfg.axis[2].max_acceleration};
  const V3 vel_b{cfg.axis[0].max_velocity, cfg.axis[1].max_velocity, cfg.axis[2].max_velocity};
  b.a_max = inscribed_limit(b.binormal, acc_b);
  b.a_n_max = b.a_max * std::sqrt(1.0 - k_acc_ratio_tan * k_acc_ratio_tan);
  const auto vmax_target = [](const LinuxcncPlanner::Segment& g, double scale) {
    return std::min(g.reqvel * scale, g.maxvel);
  };
  b.v_req = std::max(vmax_target(prev, 1.0), vmax_target(s, 1.0));
  b.v_goal = std::max(vmax_target(prev, cfg.max_feed_scale), vmax_target(s, cfg.max_feed_scale));
  const double v_planar_max = inscribed_limit(b.binormal, vel_b);
  const double phi_eff = std::min(b.phi, k_pi * 0.49);
  const double v_max1 = std::min(prev.maxvel, s.maxvel / std::cos(phi_eff));
  const double v_max2 = std::min(s.maxvel, prev.maxvel / std::cos(phi_eff));
  const double v_area = v_max1 * v_max2 / 2.0 * std::sin(b.phi);
  const double base = mag(sub(mul(b.u2, v_max2), mul(b.u1, v_max1)));
  const double v_max_alt = prev.circle || s.circle ? 0.0 : 2.0 * v_area / base;
  b.v_goal = std::min(b.v_goal, std::max(v_max_alt, v_planar_max));
}

/// blendComputeParameters: the arc's radius and speed; false where it is too small.
bool blend_parameters(LineBlend& b) {
  const double h_tol = b.tolerance / (1.0 - std::sin(b.theta));
  const double d_geom = std::min(std::min(b.l1, b.l2), std::cos(b.theta) * h_tol);
  const double r_geom = std::tan(b.theta) * d_geom;
  b.v_plan = std::min(std::sqrt(b.a_n_max * r_geom), b.v_goal);
  const double a_par = b.a_max * 0.5;
  const double t_blend = std::min(std::sqrt(2.0 * a_par * d_geom), b.v_plan) / a_par;
  const double r_blend = std::min(t_blend * b.v_plan / b.phi, r_geom);
  b.r_plan = std::max(b.v_plan * b.v_plan / b.a_n_max, r_blend);
  b.d_plan = b.r_plan / std::tan(b.theta);
  return b.r_plan >= k_pos_eps && b.r_plan * b.phi >= 1e-6;  // TP_MIN_ARC_LENGTH
}

/// blendCheckConsume: a previous line whose remainder takes less than ARC_BLEND_GAP_CYCLES
/// cycles goes into the arc.
void blend_consume(LineBlend& b, const LinuxcncPlanner::Segment& prev, double trim1,
                   const nc::LinuxcncConfig& cfg, double dt) {
  b.consume = false;
  b.line_len = 0.0;
  if (prev.circle) return;
  const double l_prev = prev.target - trim1;
  b.consume = l_prev / b.v_plan < cfg.arc_blend_gap_cycles * dt && !prev.blend_prev;
  if (b.consume) b.line_len = l_prev;
}

/// The blend arc between two lines (tpCreateLineLineBlend: blendInit3FromLineLine,
/// blendFindPoints3); false where LinuxCNC makes none.
bool line_line_blend(const LinuxcncPlanner::Segment& prev, const LinuxcncPlanner::Segment& s,
                     const nc::LinuxcncConfig& cfg, double dt, LineBlend& b) {
  if (!blend_geom(b, prev.xyz_u, s.xyz_u, s.xyz0)) return false;
  b.l1 = std::min(prev.target, prev.nominal * 0.5);
  b.l2 = s.target * 0.5;
  blend_kinematics(b, prev, s, cfg);
  if (!blend_parameters(b)) return false;
  b.center = add(b.p, mul(b.normal, b.r_plan / std::sin(b.theta)));
  b.start = sub(b.p, mul(b.u1, b.d_plan));
  b.end = add(b.p, mul(b.u2, b.d_plan));
  blend_consume(b, prev, b.d_plan, cfg, dt);
  return true;
}

/// pmCircleStretch to `new_angle`: from its start, or (`from_end`) moving its start; false
/// for a helix, which LinuxCNC does not stretch.
bool stretch_circle(LinuxcncPlanner::Segment& c, double new_angle, bool from_end) {
  if (new_angle <= k_double_fuzz || dot(c.c_rhelix, c.c_rhelix) > 1e-6) return false;
  if (from_end) {
    const V3 new_start = circle_point(c, c.c_angle - new_angle);
    c.c_rtan = sub(new_start, c.c_center);
    c.c_rperp = cross(c.c_normal, c.c_rtan);
    c.c_radius = mag(c.c_rtan);
  }
  c.c_spiral *= new_angle / c.c_angle;
  c.c_angle = new_angle;
  return true;
}

/// tcSetCircleXYZ after a stretch: the arc-length fit, the length, and the ends' tangents
/// and acceleration directions rotsync keeps.
void refresh_circle(LinuxcncPlanner::Segment& c) {
  (void)fit_spiral(c);  // as LinuxCNC, which ignores the result here
  c.target = std::sqrt(c.fit_len * c.fit_len + dot(c.c_rhelix, c.c_rhelix));
  c.xyz0 = circle_point(c, 0.0);
  c.xyz1 = circle_point(c, c.c_angle);
  c.tan_start = circle_tangent(c, 0.0);
  c.tan_end = circle_tangent(c, c.c_angle);
  c.acc_end = unit(cross(c.c_normal, sub(c.xyz1, c.c_center)));
  const V3 r = sub(c.xyz0, c.c_center);
  c.c_tan0 = unit(cross(c.c_normal, r));
  c.c_in0 = unit(mul(r, -1.0));
  c.c_acc_n = 0.25 * c.reqvel * c.reqvel / c.c_radius;
}

/// pmUnitCartsColinear: parallel or anti-parallel unit vectors (TP_ANGLE_EPSILON).
bool colinear(const V3& a, const V3& b) {
  const V3 d = sub(a, b), s = add(a, b);
  return dot(d, d) < k_angle_eps * k_angle_eps || dot(s, s) < k_angle_eps * k_angle_eps;
}

/// The blend arc's centre from a line and a circle's spiral-approximated centre `c`, radius
/// `rc` (blendLineArcPostProcess / blendArcLinePostProcess: `u` the line's direction away from
/// the junction, `sign` -1 towards the circle's start): {distance along the line, ok}.
std::pair<double, bool> post_process(LineBlend& b, const V3& u, double sign, const V3& c, double rc,
                                     bool convex) {
  const double d = (convex ? -b.r_plan : b.r_plan) + rc;
  const V3 n = unit(cross(b.binormal, u));
  const V3 r_pc_c = sub(c, b.p);
  const double c_u = dot(r_pc_c, u), c_n = dot(r_pc_c, n);
  const double bq = 2.0 * c_u, cq = c_u * c_u - d * d + (b.r_plan - c_n) * (b.r_plan - c_n);
  const double disc = bq * bq - 4.0 * cq;
  if (disc < 0.0) return {0.0, false};
  const double t1 = std::sqrt(disc);
  const double d_l = std::min(std::abs((-bq + t1) / 2.0), std::abs((-bq - t1) / 2.0));
  const V3 r_pc = add(mul(u, sign * d_l), mul(n, b.r_plan));
  b.center = add(b.p, r_pc);
  return {d_l, !(mag(r_pc) - b.r_plan > b.tolerance)};
}

/// findTrimAngle: the circle's angle from the junction to the blend arc's end on it.
double trim_angle(const V3& p, const V3& arc_center, const V3& center) {
  const double d = dot(unit(sub(arc_center, center)), unit(sub(p, center)));
  return std::acos(saturate(d, 1.0));
}

/// findSpiralApproximation and arcConvexTest of a circle at the junction, and what its side
/// of the blend may take (blendInit3FromLineArc / ArcLine / ArcArc): its centre moved along its
/// tangent by the spiral, the radius from there to the junction, whether the corner with the
/// other segment is convex, the largest angle the blend may trim from it (`phi_max`) and the
/// length the blend's kinematics take on it (`len`). A convex side replaces the blend's
/// direction on that side by the secant to the circle's point at phi_max / 2 and lowers theta.
struct CircleSide {
  V3 center{};
  double radius = 0.0;
  bool convex = false;
  double phi_max = 0.0, len = 0.0;
};
/// `next`: the circle starts at the junction (the blend's second segment), else it ends there.
CircleSide circle_side(const LinuxcncPlanner::Segment& c, LineBlend& b, bool next) {
  CircleSide o;
  const V3& u_tan = next ? b.u_tan2 : b.u_tan1;
  o.center = add(c.c_center, mul(u_tan, c.c_spiral / c.c_angle));
  o.radius = mag(sub(b.p, o.center));
  o.convex = next != (dot(sub(b.p, o.center), next ? b.u_tan1 : b.u_tan2) < 0.0);
  const double share = next ? 1.0 / 3.0 : 2.0 / 3.0;
  o.phi_max = std::min(c.c_angle * share, o.convex ? b.theta_tan : k_pi / 2.0);
  o.len = o.phi_max * o.radius;
  if (o.convex) {
    if (next) {
      b.u2 = unit(sub(circle_point(c, o.phi_max / 2.0), b.p));
    } else {
      b.u1 = unit(sub(b.p, circle_point(c, c.c_angle - o.phi_max / 2.0)));
    }
    b.theta = std::min(b.theta, b.theta_tan - o.phi_max / 4.0);
    o.len = std::sin(o.phi_max / 4.0) * o.radius;  // half the chord
  }
  return o;
}

/// The blend arc between a line and a circle: from the line into the circle
/// (`circle_next`; tpCreateLineArcBlend, blendInit3FromLineArc) or from the circle into the
/// line (tpCreateArcLineBlend, blendInit3FromArcLine). The blend's geometry at the junction,
/// the circle's side, the sides' lengths, kinematics and parameters, the post-processing;
/// then `prev2`, `s2` the segments trimmed to it. False where LinuxCNC's fails.
bool line_circle_blend(const LinuxcncPlanner::Segment& prev, const LinuxcncPlanner::Segment& s,
                       bool circle_next, const nc::LinuxcncConfig& cfg, double dt, LineBlend& b,
                       LinuxcncPlanner::Segment& prev2, LinuxcncPlanner::Segment& s2) {
  const LinuxcncPlanner::Segment& c = circle_next ? s : prev;
  if (!blend_geom(b, circle_next ? prev.xyz_u : prev.tan_end, circle_next ? s.tan_start : s.xyz_u,
                  circle_next ? prev.xyz1 : s.xyz0)) {
    return false;
  }
  const CircleSide cs = circle_side(c, b, circle_next);
  b.l1 = circle_next ? std::min(prev.target, prev.nominal / 2.0) : cs.len;
  b.l2 = circle_next ? cs.len : s.nominal / 2.0;
  blend_kinematics(b, prev, s, cfg);
  if (!colinear(b.binormal, c.c_normal)) return false;
  const bool params_ok = blend_parameters(b);
  const auto [trim_line, post_ok] = post_process(
      b, circle_next ? b.u1 : b.u2, circle_next ? -1.0 : 1.0, cs.center, cs.radius, cs.convex);
  if (!params_ok || !post_ok) return false;
  const double trim_circle = trim_angle(b.p, b.center, cs.center);
  if (circle_next) {
    if (trim_circle > cs.phi_max) return false;
    blend_consume(b, prev, trim_line, cfg, dt);
    const double new_len1 = prev.xyz_len - trim_line;
    if (new_len1 <= k_double_fuzz || !stretch_circle(s2, s.c_angle - trim_circle, true)) {
      return false;
    }
    prev2.xyz1 = add(prev.xyz0, mul(prev.xyz_u, new_len1));
    prev2.xyz_len = prev2.target = new_len1;
    refresh_circle(s2);
  } else {
    blend_consume(b, prev, 0.0, cfg, dt);
    if (trim_circle > cs.phi_max || !stretch_circle(prev2, prev.c_angle - trim_circle, false)) {
      return false;
    }
    const double new_len2 = s.target - trim_line;
    if (new_len2 <= k_double_fuzz) return false;
    s2.xyz0 = sub(s.xyz1, mul(s.xyz_u, new_len2));
    s2.xyz_len = s2.target = new_len2;
    refresh_circle(prev2);
  }
  b.start = prev2.xyz1;
  b.end = s2.xyz0;
  return true;
}

/// blendArcArcPostProcess: the blend arc's centre at distances d1, d2 from the two circles'
/// spiral-approximated centres (the intersection of two circles, the solution nearer the
/// junction); the trims of both circles. False where LinuxCNC's fails.
bool arc_arc_post_process(LineBlend& b, const CircleSide& c1, const CircleSide& c2, double& trim1,
                          double& trim2) {
  const double d1 = (c1.convex ? -b.r_plan : b.r_plan) + c1.radius;
  const double d2 = (c2.convex ? -b.r_plan : b.r_plan) + c2.radius;
  const V3 r_c1c2 = sub(c2.center, c1.center);
  const double c2x = mag(r_c1c2);
  if (c2x == 0.0) return false;
  const double cx = (-d1 * d1 + d2 * d2 - c2x * c2x) / (-2.0 * c2x);
  const double cy_sq = d1 * d1 - cx * cx;
  const double cy = cy_sq > 0.0 ? std::sqrt(cy_sq) : 0.0;  // pmSqrt
  const V3 uc = mul(r_c1c2, 1.0 / c2x);
  V3 nc = cross(b.binormal, uc);
  if (dot(b.normal, nc) < 0.0) nc = mul(nc, -1.0);
  if (mag(nc) == 0.0) return false;
  nc = unit(nc);
  const V3 c_x = mul(uc, cx);
  V3 c_y = mul(nc, cy);
  const V3 r_pc1 = sub(c1.center, b.p);
  if (mag(sub(add(r_pc1, c_x), c_y)) < mag(add(add(r_pc1, c_x), c_y))) c_y = mul(c_y, -1.0);
  b.center = add(c1.center, add(c_x, c_y));
  if (mag(sub(b.center, b.p)) - b.r_plan > b.tolerance) return false;
  trim1 = trim_angle(b.p, b.center, c1.center);
  trim2 = trim_angle(b.p, b.center, c2.center);
  return true;
}

/// The blend arc between two circles in one plane (tpCreateArcArcBlend,
/// blendInit3FromArcArc); false where LinuxCNC makes none (circles in different planes, a
/// junction whose theta is under 15 degrees, a helix).
bool arc_arc_blend(const LinuxcncPlanner::Segment& prev, const LinuxcncPlanner::Segment& s,
                   const nc::LinuxcncConfig& cfg, LineBlend& b, LinuxcncPlanner::Segment& prev2,
                   LinuxcncPlanner::Segment& s2) {
  if (!colinear(prev.c_normal, s.c_normal)) return false;
  if (!blend_geom(b, prev.tan_end, s.tan_start, s.xyz0)) return false;
  const CircleSide c1 = circle_side(prev, b, false);
  const CircleSide c2 = circle_side(s, b, true);
  if (b.theta < k_pi / 12.0) return false;
  b.l1 = c1.len;
  b.l2 = c2.len;
  blend_kinematics(b, prev, s, cfg);
  if (!colinear(b.binormal, prev.c_normal) || !colinear(b.binormal, s.c_normal)) return false;
  const bool params_ok = blend_parameters(b);
  double trim1 = 0.0, trim2 = 0.0;
  if (!arc_arc_post_process(b, c1, c2, trim1, trim2) || !params_ok) return false;
  b.consume = false;  // blendCheckConsume: only a line is consumed
  b.line_len = 0.0;
  if (trim1 > c1.phi_max || trim2 > c2.phi_max) return false;
  if (!stretch_circle(prev2, prev.c_angle - trim1, false) ||
      !stretch_circle(s2, s.c_angle - trim2, true)) {
    return false;
  }
  refresh_circle(prev2);
  refresh_circle(s2);
  b.start = prev2.xyz1;
  b.end = s2.xyz0;
  return true;
}

/// arcInitFromPoints into the blend arc segment; false where LinuxCNC refuses the arc.
bool init_blend_arc(LinuxcncPlanner::Segment& a, const LineBlend& b, const V3& u_tan) {
  a.a_start = b.start;
  a.a_center = b.center;
  a.a_rstart = sub(b.start, b.center);
  a.a_rend = sub(b.end, b.center);
  const double r0 = mag(a.a_rstart), r1 = mag(a.a_rend);
  if (r0 < 1e-12 || r1 < 1e-12) return false;  // ARC_MIN_RADIUS
  a.a_radius = r0;
  a.a_angle = std::acos(dot(mul(a.a_rstart, 1.0 / r0), mul(a.a_rend, 1.0 / r1)));
  if (!(a.a_angle >= 1e-6)) return false;  // ARC_MIN_ANGLE
  a.a_sangle = std::sin(a.a_angle);
  a.a_utan = u_tan;
  a.a_line_len = b.line_len;
  a.consumes = b.consume;
  return true;
}

/// arcPoint: the blend arc's point at `progress` (its line part first).
V3 arc_point(const LinuxcncPlanner::Segment& a, double progress) {
  const double net = progress - a.a_line_len;
  if (net <= 0.0 && a.a_line_len > 0.0) return add(mul(a.a_utan, net), a.a_start);
  const double angle = net / a.a_radius;
  const V3 p = add(mul(a.a_rstart, std::sin(a.a_angle - angle) / a.a_sangle),
                   mul(a.a_rend, std::sin(angle) / a.a_sangle));
  return add(a.a_center, p);
}

/// checkTangentAngle: the blend arc's tangent where it meets the circle `c` (at the arc's end,
/// or its start) within the kink a cycle at the arc's speed allows (findMaxTangentAngle).
bool tangent_ok(const LinuxcncPlanner::Segment& c, const LinuxcncPlanner::Segment& a,
                const LineBlend& b, double dt, bool at_end) {
  const V3 r = at_end ? a.a_rend : a.a_rstart;
  const double dr = (mag(a.a_rend) - mag(a.a_rstart)) / a.a_angle;  // the arc's spiral
  const V3 t = unit(add(mul(unit(r), dr), cross(b.binormal, r)));
  const V3 uc = circle_tangent(c, at_end ? 0.0 : c.c_angle);
  const double angle = std::acos(saturate(dot(uc, t), 1.0));
  const double angle_max =
      std::sqrt(1.0 - k_acc_ratio_tan * k_acc_ratio_tan) * 0.25 * b.a_max / (b.v_plan / dt);
  return !(angle > angle_max);
}

/// The geometry a blend arc trims (a line's end or start, a circle's angle and fit), from
/// `src` into `dst`, whose limits and terminations stay.
void copy_geometry(LinuxcncPlanner::Segment& dst, const LinuxcncPlanner::Segment& src) {
  dst.xyz0 = src.xyz0;
  dst.xyz1 = src.xyz1;
  dst.xyz_len = src.xyz_len;
  dst.target = src.target;
  dst.c_rtan = src.c_rtan;
  dst.c_rperp = src.c_rperp;
  dst.c_radius = src.c_radius;
  dst.c_spiral = src.c_spiral;
  dst.c_angle = src.c_angle;
  dst.fit_b0 = src.fit_b0;
  dst.fit_b1 = src.fit_b1;
  dst.fit_len = src.fit_len;
  dst.fit_in = src.fit_in;
  dst.tan_start = src.tan_start;
  dst.tan_end = src.tan_end;
  dst.acc_end = src.acc_end;
  dst.c_tan0 = src.c_tan0;
  dst.c_in0 = src.c_in0;
  dst.c_acc_n = src.c_acc_n;
}

/// A line's geometry from `from` to `to` (pmCartLineInit), as a blend arc trims it.
void set_line(LinuxcncPlanner::Segment& s, const V3& from, const V3& to) {
  const Line3 l = line3(from.data(), to.data());
  s.xyz0 = from;
  s.xyz1 = to;
  s.xyz_u = l.u;
  s.xyz_len = l.len;
  s.target = l.len;
  for (std::size_t k = 0; k < 3; ++k) s.per_progress[k] = s.xyz_u[k];
}

}  // namespace

/// tpChooseBestBlend between `prev` (G64, or tangent after a first choice) and `s`: the
/// parabolic blend's equivalent speed, the tangent kink speed or the arc blend's (`arc_perf`),
/// the first of the highest; 0 parabolic, 1 tangent, 2 the arc blend.
int LinuxcncPlanner::choose_best_blend(Segment& prev, Segment& s, double arc_perf) {
  const double perf[3] = {parabolic_performance(prev, s) / 2.0, prev.kink_vel, arc_perf};
  int best = 0;
  for (int k = 1; k < 3; ++k) {
    if (perf[k] > perf[best]) best = k;
  }
  if (best == 1) {  // tangent: the kink's reductions stay
    prev.tangent = true;
    prev.blend = false;
    s.blend_prev = false;
    return best;
  }
  prev.kink_vel = -1.0;  // tcRemoveKinkProperties
  prev.kink_reduce = 0.0;
  s.kink_reduce_prev = 0.0;
  if (best == 0) {  // parabolic
    prev.blend = true;
    prev.tangent = false;
    s.blend_prev = true;
  }
  return best;
}

/// estimateParabolicBlendPerformance as the blend chooser calls it (neither segment
/// finalized; `s` has the termination it is queued with).
double LinuxcncPlanner::parabolic_performance(const Segment& prev, const Segment& s) const {
  const auto acc_of = [](const Segment& g, bool parabolic) {  // tcGetOverallMaxAccel
    const double a = g.maxaccel * (1.0 - std::max(g.kink_reduce, g.kink_reduce_prev));
    return (g.blend_prev || parabolic) ? 0.5 * a : a;
  };
  const auto overall = [&](const Segment& g) { return acc_of(g, g.blend_queued); };
  const auto acc = [&](const Segment& g, bool parabolic) {
    return acc_of(g, parabolic) * (g.circle ? k_acc_ratio_tan : 1.0);
  };
  const auto vmax = [&](const Segment& g) {
    double v = std::min(g.reqvel * max_feed_scale_, g.maxvel);
    if (!g.xyz_zero && vlimit_ > 0.0) v = std::min(v, vlimit_);
    return v;
  };
  return blend_speeds(acc(prev, prev.blend), acc(s, s.blend_queued), prev.target, s.target,
                      0.5 * prev.target, 0.5 * s.target, vmax(prev), vmax(s),
                      dot(prev.acc_end, start_acc(s, overall(s))), prev.tolerance)
      .v_net;
}

/// What LinuxCNC's planner makes of the junction of `prev` and `s` when `s` is queued
/// (tpAddLine: handleModeChange, then with ARC_BLEND_ENABLE tpHandleBlendArc: the tangent
/// check tpSetupTangent, the blend arc, the blend chooser). Returns the blend arc to insert
/// between them (sph false: none).
LinuxcncPlanner::Segment LinuxcncPlanner::choose_blend(Segment& prev, Segment& s,
                                                       const nc::LinuxcncConfig& cfg) {
  Segment arc;
  if (prev.rapid != s.rapid) {  // no blends between rapid and feed
    prev.blend = false;
    prev.stop_term = true;
  }
  const bool rotary = !prev.abc_zero || !s.abc_zero;
  if (!cfg.arc_blend_enable || rotary || prev.stop_term || cfg.arc_blend_optimization_depth < 2) {
    return arc;  // parabolic (G64) or a stop
  }
  double sum2 = 0.0, acc_scale = 0.0;
  const double v_max = std::min(std::min(prev.reqvel * cfg.max_feed_scale, prev.maxvel),
                                std::min(s.reqvel * cfg.max_feed_scale, s.maxvel));
  const double a_inst = std::min(v_max, vlimit_) / dt_ + s.maxaccel;
  for (std::size_t k = 0; k < 3; ++k) {
    sum2 += (prev.tan_end[k] + s.tan_start[k]) * (prev.tan_end[k] + s.tan_start[k]);
    acc_scale = std::max(acc_scale, std::abs(a_inst * (s.tan_start[k] - prev.tan_end[k])) /
                                        cfg.axis[k].max_acceleration);
  }
  if (prev.circle || s.circle) acc_scale /= k_acc_ratio_tan;
  constexpr double k_sharp = (k_pi * 2.0 / 180.0) * (k_pi * 2.0 / 180.0);  // 2 degrees
  if (sum2 < k_sharp) {                                                    // a reversal: exact stop
    prev.blend = false;
    prev.stop_term = true;
    return arc;
  }
  const double kink = cfg.arc_blend_kink_ratio;
  const bool tangent = acc_scale < kink;
  prev.kink_vel = tangent ? v_max : v_max * kink / acc_scale;
  prev.kink_reduce = std::max(prev.kink_reduce, tangent ? acc_scale : kink);
  s.kink_reduce_prev = std::max(s.kink_reduce_prev, tangent ? acc_scale : kink);
  if (tangent) {  // TC_TERM_COND_TANGENT, in G61 as in G64
    prev.tangent = true;
    prev.blend = false;
    s.blend_prev = false;
    return arc;
  }
  if (!prev.blend) return arc;  // G61: the chooser keeps the stop, and the reduction
  LineBlend b;
  Segment prev2 = prev, s2 = s;  // trimmed to the blend arc
  bool ok = false;
  if (!prev.circle && !s.circle) {
    ok = line_line_blend(prev, s, cfg, dt_, b);
  } else if (!prev.circle) {
    ok = line_circle_blend(prev, s, true, cfg, dt_, b, prev2, s2);
  } else if (!s.circle) {
    ok = line_circle_blend(prev, s, false, cfg, dt_, b, prev2, s2);
  } else {
    ok = arc_arc_blend(prev, s, cfg, b, prev2, s2);
  }
  if (!ok || !init_blend_arc(arc, b, b.u_tan1)) {
    arc.sph = false;
    choose_best_blend(prev, s, 0.0);
    return arc;
  }
  // tpInitBlendArcFromPrev: the arc's limits, finalized and tangent to the next line.
  arc.sph = true;
  arc.line = s.line;  // queued with the next line's id
  arc.rapid = prev.rapid;
  arc.xyz0 = b.consume ? prev.xyz0 : b.start;
  arc.xyz1 = b.end;
  arc.abc0 = arc.abc1 = prev.abc1;
  arc.xyz_zero = false;
  arc.reqvel = b.v_req;
  arc.maxaccel = b.a_max;
  arc.target = arc.a_radius * arc.a_angle + arc.a_line_len;
  arc.nominal = arc.target;
  arc.maxvel = std::min(b.v_plan, arc.target / dt_);
  arc.maxvel_final = arc.maxvel;
  arc.tangent = true;
  arc.finalized = true;
  arc.tolerance = s.tolerance;
  arc.tool_offset = prev.tool_offset;
  arc.cycle_time = dt_;
  const bool meets = (!prev.circle || tangent_ok(prev2, arc, b, dt_, false)) &&
                     (!s.circle || tangent_ok(s2, arc, b, dt_, true));
  if (!meets) {
    arc.sph = false;
    choose_best_blend(prev, s, 0.0);
    return arc;
  }
  if (choose_best_blend(prev, s, arc.maxvel) != 2) {  // a parabolic blend or tangency is faster
    arc.sph = false;
    choose_best_blend(prev, s, 0.0);
    return arc;
  }
  // The segments trimmed to the blend arc's ends (tcConnectBlendArc, tcSetLineXYZ,
  // tcSetCircleXYZ); a previous line consumed if short, then the arc replaces it.
  if (!prev.circle && !s.circle) {
    if (!b.consume) set_line(prev, prev.xyz0, b.start);
    set_line(s, b.end, s.xyz1);
  } else {
    if (!b.consume) copy_geometry(prev, prev2);
    copy_geometry(s, s2);
  }
  if (!b.consume) {
    prev.tangent = true;
    prev.blend = false;
  }
  s.blend_prev = false;
  return arc;
}

void LinuxcncPlanner::add_segment(Segment s, const nc::LinuxcncConfig& cfg) {
  s.nominal = s.target;
  if (s.circle) {  // the start acceleration direction's parts (start_acc)
    const V3 r = sub(circle_point(s, 0.0), s.c_center);
    s.c_tan0 = unit(cross(s.c_normal, r));
    s.c_in0 = unit(mul(r, -1.0));
    s.c_acc_n = 0.25 * s.reqvel * s.reqvel / s.c_radius;
  }
  if (segs_.empty() || s.queue_start) {
    s.arrive = 0;
    segs_.push_back(s);
    return;
  }
  s.arrive = segs_.back().arrive + 1;
  Segment& prev = segs_.back();
  Segment arc = choose_blend(prev, s, cfg);
  const auto warn_late = [&] {
    warn_.push_back(
        {SourcePos{"", s.line, 1},
         fmt::format("line {}, the first move queued after a stop, runs alone until line {} "
                     "arrives and then changes its acceleration: LinuxCNC's task sends line {} "
                     "1 cycle later on an idle machine, up to 31 cycles later under load "
                     "(measured), which rotsync does not model; it assumes 1 cycle",
                     prev.line, s.line, s.line)});
  };
  bool warned = false;
  if (prev.queue_start &&
      ((prev.blend_queued && !prev.blend) || prev.kink_reduce > 0.0 || prev.tangent)) {
    warn_late();
    warned = true;
  }
  if (arc.sph && arc.consumes) {  // the blend arc consumes the previous line
    arc.queue_start = prev.queue_start;
    arc.wait_cycles = prev.wait_cycles;
    arc.arrive = prev.queue_start ? prev.arrive : s.arrive;
    if (prev.queue_start) {
      warn_.push_back({SourcePos{"", s.line, 1},
                       fmt::format("LinuxCNC's blend arc to line {} replaces line {}, which has "
                                   "started moving: rotsync does not model that",
                                   s.line, prev.line)});
    }
    segs_.back() = arc;
  } else {
    prev.finalized = true;  // tcFinalizeLength
    prev.maxvel = std::min(prev.maxvel, prev.target / prev.cycle_time);
    prev.maxvel_final = prev.maxvel;
    if (prev.circle) {  // tcUpdateCircleAccRatio
      std::tie(prev.maxvel_final, prev.acc_ratio_final) =
          circle_max_vel(prev, prev.maxvel, overall_accel(prev));
      prev.maxvel_final = std::min(prev.maxvel_final, prev.target / prev.cycle_time);
      // A circle runs at half its acceleration tangentially until its successor arrives:
      // the first of a queue changes then (random seed 438).
      if (prev.queue_start && !warned &&
          (prev.acc_ratio_final != k_acc_ratio_tan || prev.maxvel_final < prev.maxvel)) {
        warn_late();
      }
    }
    if (arc.sph) {
      arc.arrive = s.arrive;
      segs_.push_back(arc);
    }
  }
  segs_.push_back(s);
}

Result<LinuxcncPlanner> LinuxcncPlanner::create(const nc::LinuxcncProgram& program,
                                                const nc::LinuxcncConfig& cfg) {
  if (!(cfg.servo_period_s > 0.0)) {
    return fail(ErrorCode::InvalidArgument, "the servo period must be > 0");
  }
  LinuxcncPlanner p;
  p.dt_ = cfg.servo_period_s;
  p.vlimit_ = cfg.max_linear_velocity;
  p.max_feed_scale_ = cfg.max_feed_scale;
  p.ramp_cutoff_s_ = 1.0 / std::max(cfg.arc_blend_ramp_freq, k_time_eps);
  p.depth_ = cfg.arc_blend_optimization_depth;
  p.pos_ = program.start;
  std::array<double, 6> from = program.start;
  bool pending_start = true;  // a queue start carried over dropped moves
  double pending_wait = 0.0;
  for (const nc::LinuxcncMove& mv : program.moves) {
    pending_start = pending_start || mv.queue_start;
    pending_wait += mv.wait_s;
    double vel_lim = 0.0, acc = 0.0;
    if (mv.arc) {
      std::tie(vel_lim, acc) = arc_limits(from, mv, cfg);
    } else {
      vel_lim = straight_limit(from, mv.end, cfg, false);
      acc = straight_limit(from, mv.end, cfg, true);
    }
    Segment s;
    s.line = mv.line;
    s.rapid = mv.rapid;
    const Line3 lx = line3(&from[0], &mv.end[0]);
    const Line3 la = line3(&from[3], &mv.end[3]);
    for (std::size_t i = 0; i < 3; ++i) {
      s.xyz0[i] = from[i];
      s.xyz1[i] = mv.end[i];
      s.abc0[i] = from[i + 3];
      s.abc1[i] = mv.end[i + 3];
    }
    from = mv.end;
    s.xyz_u = lx.u;
    s.abc_u = la.u;
    s.xyz_len = lx.len;
    s.abc_len = la.len;
    s.xyz_zero = lx.zero;
    s.abc_zero = la.zero;
    s.target = !lx.zero ? lx.len : (!la.zero ? la.len : 0.0);
    s.tan_start = s.tan_end = s.acc_start = s.acc_end = s.xyz_u;
    if (mv.arc) {
      s.circle = true;
      const int turn = mv.rotation > 0 ? mv.rotation - 1 : mv.rotation;
      if (!init_circle(s, s.xyz0, s.xyz1, mv.center, mv.normal, turn)) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("line {}: LinuxCNC's planner refuses this arc (its spiral "
                                "arc-length fit fails)",
                                mv.line));
      }
      s.target = std::sqrt(s.fit_len * s.fit_len + dot(s.c_rhelix, s.c_rhelix));
      s.xyz_zero = false;
      s.tan_start = circle_tangent(s, 0.0);
      s.tan_end = circle_tangent(s, s.c_angle);
      s.acc_end = unit(cross(s.c_normal, sub(circle_point(s, s.c_angle), s.c_center)));
    }
    for (std::size_t k = 0; k < 3; ++k) {  // world motion per unit of progress
      s.per_progress[k] = lx.zero || s.circle ? 0.0 : s.xyz_u[k] * (lx.len / s.target);
      s.per_progress[k + 3] = la.zero ? 0.0 : s.abc_u[k] * (la.len / s.target);
    }
    // A move to nowhere: LinuxCNC sends nothing.
    if (!(vel_lim > 0.0) || !(acc > 0.0) || s.target < k_pos_eps) continue;
    s.maxvel = vel_lim;
    s.reqvel = mv.rapid ? vel_lim : std::min(vel_lim, mv.feed);
    s.maxaccel = acc;
    s.blend = mv.term == nc::LinuxcncTerm::Blend;
    s.blend_queued = s.blend;
    s.stop_term = mv.term == nc::LinuxcncTerm::Stop;
    s.tolerance = mv.tolerance_mm;
    s.tool_offset = mv.tool_offset_mm;
    s.cycle_time = p.dt_;
    s.maxvel = std::min(s.maxvel, s.target / p.dt_);  // at most one segment per cycle
    s.maxvel_final = s.maxvel;
    s.queue_start = pending_start;
    if (pending_start && !p.segs_.empty()) {
      const double w = pending_wait / p.dt_;
      if (!(w < 1e15)) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("line {}: a wait of {:g} s is beyond any cycle count", mv.line,
                                pending_wait));
      }
      s.wait_cycles =
          nc::linuxcnc_task_reaction_cycles(cfg) + static_cast<std::size_t>(std::llround(w));
    }
    pending_start = false;
    pending_wait = 0.0;
    p.add_segment(s, cfg);
  }
  for (const Segment& s : p.segs_) {  // a circle's tangential share is at least 1/2
    Segment f = s;
    f.maxvel = std::min(s.maxvel, s.maxvel_final);
    const double a = s.maxaccel * (1.0 - std::max(s.kink_reduce, s.kink_reduce_prev)) *
                     (s.circle || s.sph ? k_acc_ratio_tan : 1.0);
    p.cycle_bound_ += segment_cycle_bound(s.target, p.target_vel_of(f), a, p.dt_) +
                      static_cast<double>(s.wait_cycles);
  }
  if (!p.segs_.empty()) p.start_batch(0);
  return p;
}

void LinuxcncPlanner::start_batch(std::size_t i) {
  batch_first_ = i;
  batch_cycle_ = 0;
  idle_left_ = segs_[i].wait_cycles;
  batch_end_ = i + 1;
  while (batch_end_ < segs_.size() && !segs_[batch_end_].queue_start) ++batch_end_;
  arrived_ = i;
}

/// Queued by now (i < batch_end_ && arrive <= batch_cycle_): the segments of a batch arrive
/// in order (`arrive` never decreases within a batch), and `step` has moved `arrived_` past
/// every one that has arrived, so this holds for the segments from the batch's first on,
/// the only ones asked about.
inline bool LinuxcncPlanner::visible(std::size_t i) const noexcept { return i < arrived_; }

inline bool LinuxcncPlanner::blend_now(std::size_t i) const noexcept {
  const Segment& s = segs_[i];
  return visible(i + 1) ? s.blend : s.blend_queued;
}

inline bool LinuxcncPlanner::tangent_now(std::size_t i) const noexcept {
  return segs_[i].tangent && visible(i + 1);
}

inline bool LinuxcncPlanner::finalized_now(std::size_t i) const noexcept {
  return segs_[i].sph || visible(i + 1);
}

inline double LinuxcncPlanner::maxvel_now(std::size_t i) const noexcept {
  const Segment& s = segs_[i];
  return s.circle && visible(i + 1) ? s.maxvel_final : s.maxvel;
}

/// tcGetOverallMaxAccel as the segment stands now.
inline double LinuxcncPlanner::overall_accel_now(std::size_t i) const {
  const Segment& s = segs_[i];
  const double kink = std::max(visible(i + 1) ? s.kink_reduce : 0.0, s.kink_reduce_prev);
  const double a = s.maxaccel * (1.0 - kink);
  return (s.blend_prev || blend_now(i)) ? 0.5 * a : a;
}

/// tcGetTangentialMaxAccel as the segment stands now.
inline double LinuxcncPlanner::tangential_accel(std::size_t i) const {
  const Segment& s = segs_[i];
  double ratio = 1.0;
  if (s.circle) ratio = visible(i + 1) ? s.acc_ratio_final : k_acc_ratio_tan;
  if (s.sph) ratio = k_acc_ratio_tan;
  return overall_accel_now(i) * ratio;
}

double LinuxcncPlanner::target_vel_of(const Segment& s) const {
  double v = std::min(s.reqvel, s.maxvel);
  const bool pure_rotary = s.xyz_zero;
  if (!pure_rotary && vlimit_ > 0.0) v = std::min(v, vlimit_);
  return v;
}

inline double LinuxcncPlanner::target_vel(std::size_t i) const {
  const Segment& s = segs_[i];
  // A circle once finalized (its successor queued) has its normal acceleration's limit.
  double v = std::min(s.reqvel, maxvel_now(i));
  if (!s.xyz_zero && vlimit_ > 0.0) v = std::min(v, vlimit_);
  return v;
}

/// tpGetRealFinalVel: a tangent segment's final speed, under its and the next one's targets.
inline double LinuxcncPlanner::final_vel(std::size_t i, bool with_next) const {
  if (!tangent_now(i)) return 0.0;
  const double v_next = with_next ? target_vel(i + 1) : 0.0;
  return std::min(segs_[i].finalvel, std::min(target_vel(i), v_next));
}

/// tcGetOverallMaxAccel as the segment stands once its successor is queued.
double LinuxcncPlanner::overall_accel(const Segment& s) const {
  const double a = s.maxaccel * (1.0 - std::max(s.kink_reduce, s.kink_reduce_prev));
  return (s.blend_prev || s.blend) ? 0.5 * a : a;
}

/// tpRunOptimization after segment `last` is queued: the final speeds of the tangent
/// segments before it, propagated backwards ARC_BLEND_OPTIMIZATION_DEPTH segments.
void LinuxcncPlanner::optimize(std::size_t last) {
  ++gen_;
  const std::size_t len = last + 1 - head_;
  bool hit_non_tangent = false;
  int hit_peaks = 0;
  for (std::size_t x = 1; x < static_cast<std::size_t>(depth_) + 2; ++x) {
    if (x + 1 > len) return;  // the queue's front reached
    const std::size_t j = head_ + len - x;
    Segment& tc = segs_[j];
    Segment& prev = segs_[j - 1];
    if (!tangent_now(j - 1)) {
      if (hit_non_tangent) return;
      hit_non_tangent = true;
      continue;
    }
    if (prev.progress / prev.target >= 0.25) return;
    if (prev.splitting || prev.blending_next) return;
    if (!finalized_now(j)) {  // up to half of it may still go to a blend
      const double tri = std::sqrt(tangential_accel(j) * tc.target);
      double v_max = std::min(tc.reqvel * max_feed_scale_, maxvel_now(j));
      if (!tc.xyz_zero && vlimit_ > 0.0) v_max = std::min(v_max, vlimit_);
      prev.finalvel = std::min(maxvel_now(j - 1), std::min(tri, v_max));
      if (prev.kink_vel >= 0.0) prev.finalvel = std::min(prev.finalvel, prev.kink_vel);
      tc.finalvel = 0.0;
    } else {  // tpComputeOptimalVelocity
      double vs_back = std::sqrt(tc.finalvel * tc.finalvel + 2.0 * tangential_accel(j) * tc.target);
      double vf_limit_prev = maxvel_now(j - 1);
      if (prev.kink_vel >= 0.0) vf_limit_prev = std::min(vf_limit_prev, prev.kink_vel);
      const double vf_limit = std::min(maxvel_now(j), vf_limit_prev);
      if (vs_back >= vf_limit) {
        vs_back = vf_limit;
        prev.at_max = true;
      }
      prev.finalvel = vs_back;
      const double sample_maxvel = tc.target / (dt_ * 1.02);  // TP_MIN_SEGMENT_CYCLES
      tc.maxvel = std::min(tc.maxvel, sample_maxvel);
      tc.maxvel_final = std::min(tc.maxvel_final, sample_maxvel);
    }
    if (tc.at_max) ++hit_peaks;
    if (hit_peaks > 4) return;  // TP_OPTIMIZATION_CUTOFF
  }
}

[[gnu::always_inline]] inline void LinuxcncPlanner::advance(std::size_t i, double progress_before) {
  Segment& s = segs_[i];
  const double d = s.progress - progress_before;
  if (s.sph) {
    if (d == 0.0) return;
    const V3 a =
        s.c_last_progress == progress_before ? s.c_last_point : arc_point(s, progress_before);
    const V3 b = arc_point(s, s.progress);
    s.c_last_progress = s.progress;
    s.c_last_point = b;
    for (std::size_t k = 0; k < 3; ++k) pos_[k] += b[k] - a[k];
    return;
  }
  for (std::size_t k = 0; k < 6; ++k) pos_[k] += s.per_progress[k] * d;
  if (s.circle && d != 0.0) {  // tcGetPos after minus before
    const V3 a = s.c_last_progress == progress_before
                     ? s.c_last_point
                     : circle_point(s, circle_angle(s, progress_before / s.target));
    const V3 b = circle_point(s, circle_angle(s, s.progress / s.target));
    s.c_last_progress = s.progress;
    s.c_last_point = b;
    for (std::size_t k = 0; k < 3; ++k) pos_[k] += b[k] - a[k];
  }
}

[[gnu::always_inline]] inline const LinuxcncPlanner::CycleLimits& LinuxcncPlanner::cycle_limits(
    std::size_t i, bool with_next) {
  const CycleLimits& l = limits_;
  if (l.i == i && l.with_next == with_next && l.arrived == arrived_ && l.gen == gen_) return l;
  return refresh_limits(i, with_next);
}

const LinuxcncPlanner::CycleLimits& LinuxcncPlanner::refresh_limits(std::size_t i, bool with_next) {
  CycleLimits& l = limits_;
  l.i = i;
  l.with_next = with_next;
  l.arrived = arrived_;
  l.gen = gen_;
  l.tangent = tangent_now(i);
  l.goes_on = blend_now(i) || l.tangent;
  l.a_max = tangential_accel(i);
  l.v_f = final_vel(i, with_next);
  l.v_target = target_vel(i);
  // sqrt(disc) - h >= v_target holds, in floating point too, once disc >= (v_target + h)^2
  // by a relative margin (1e-9) far above the few roundings of disc, the square root and the
  // difference (each within 2^-53 relative).
  const double h = l.a_max * dt_ * 0.5;
  l.cruise_disc = l.v_target > 0.0 && h >= 0.0 ? (l.v_target + h) * (l.v_target + h) * (1.0 + 1e-9)
                                               : std::numeric_limits<double>::infinity();
  return l;
}

[[gnu::always_inline]] inline void LinuxcncPlanner::check_end(std::size_t i,
                                                              const CycleLimits& lim) {
  Segment& s = segs_[i];
  double v_f = lim.v_f;
  const double a_max = lim.a_max;
  s.cycle_time = dt_;
  const double dx = s.target - s.progress;
  const auto split = [&](double t, double vf) {
    if (s.splitting && t > 0.0) return;  // LinuxCNC reports and ignores this
    s.splitting = true;
    s.cycle_time = t;
    s.term_vel = vf;
  };
  const bool goes_on = lim.goes_on;
  if (dx <= k_pos_eps) {
    s.progress = s.target;
    split(0.0, s.currentvel);
    if (!goes_on) s.remove = true;
    return;
  }
  if (!goes_on) return;
  const double v_avg = 0.5 * (s.currentvel + v_f);
  double t = 0.5 * k_time_eps;
  if (v_avg > k_vel_eps) {
    t = std::max(t, dx / v_avg);
  } else if (dx > v_avg * dt_ && dx > k_pos_eps) {
    return;
  }
  double a = (v_f - s.currentvel) / t;
  if (a > a_max || a < -a_max) {
    a = saturate(a, a_max);
    const double disc = (s.currentvel / a) * (s.currentvel / a) + 2.0 / a * dx;
    if (disc < 0.0) return;
    if (disc < k_time_eps * k_time_eps) {
      t = -s.currentvel / a;
    } else if (a > 0.0) {
      t = -s.currentvel / a + std::sqrt(disc);
    } else {
      t = -s.currentvel / a - std::sqrt(disc);
    }
    v_f = s.currentvel + t * a;
  }
  if (t < k_time_eps) {
    s.progress = s.target;
    split(0.0, v_f);
  } else if (t < dt_) {
    split(t, v_f);
  }
}

[[gnu::always_inline]] inline void LinuxcncPlanner::update_cycle(std::size_t i, bool with_next) {
  Segment& s = segs_[i];
  const double before = s.progress;
  if (!s.blending_next) s.vel_at_blend_start = s.currentvel;
  const double dx = s.target - s.progress;
  const CycleLimits& lim = cycle_limits(i, with_next);
  const double a_max = lim.a_max;
  const double v_f = lim.v_f;  // (the state it depends on stays as it is)
  double acc = 0.0, vel_desired = 0.0;
  bool ramped = false;
  if (s.ramp && lim.tangent) {  // tpCalculateRampAccel
    if (v_f >= k_vel_eps) {
      const double v_avg = 0.5 * (s.currentvel + v_f);
      double t = 1e-16;
      if (v_avg > k_vel_eps) t = std::max(dx / v_avg, 1e-16);
      acc = saturate((v_f - s.currentvel) / t, a_max);
      vel_desired = v_f;
      ramped = true;
    }
  }
  if (!ramped) {  // tpCalculateTrapezoidalAccel: the highest speed from which the segment
    // still reaches its final speed at its end, clipped to its target speed
    const double half_adt = a_max * s.cycle_time * 0.5;
    const double term3 = half_adt * half_adt;
    const double disc = v_f * v_f + a_max * (2.0 * dx - s.currentvel * s.cycle_time) + term3;
    if (disc >= lim.cruise_disc && s.currentvel <= lim.v_target && s.cycle_time == dt_) {
      // Cruising (or still accelerating to it): the clipped speed is v_target, acc >= 0, so
      // the final deceleration (which needs acc < 0, whatever vel_desired) does not start.
      // The values below without the square root, and at v_target without the division
      // (+0 / cycle_time is +0).
      vel_desired = lim.v_target;
      acc =
          s.currentvel == lim.v_target
              ? 0.0
              : saturate((lim.v_target - s.currentvel) / std::max(s.cycle_time, k_time_eps), a_max);
    } else {
      vel_desired = -half_adt;
      if (disc > term3) vel_desired += std::sqrt(disc);
      const double new_vel = saturate(vel_desired, lim.v_target);
      acc = saturate((new_vel - s.currentvel) / std::max(s.cycle_time, k_time_eps), a_max);
    }
  }
  // Progress by trapezoidal integration.
  double v_next = s.currentvel + acc * s.cycle_time;
  if (v_next < 0.0) {
    v_next = 0.0;
    if (s.target - s.progress < s.currentvel * s.cycle_time) s.progress = s.target;
  } else {
    s.progress += (v_next + s.currentvel) * 0.5 * s.cycle_time;
    s.progress = std::clamp(s.progress, 0.0, s.target);
  }
  s.currentvel = v_next;
  s.on_final_decel = std::abs(vel_desired - s.currentvel) < k_vel_eps && acc < 0.0;
  check_end(i, lim);
  advance(i, before);
}

[[gnu::always_inline]] inline void LinuxcncPlanner::run_segment_cycle(std::size_t i,
                                                                      std::size_t next_i) {
  Segment& s = segs_[i];
  const bool has_next = visible(next_i);
  if (s.splitting) {  // tpHandleSplitCycle
    if (s.remove) return;
    const double before = s.progress;
    s.progress = s.target;
    advance(i, before);
    s.remove = true;
    if (!has_next) return;
    Segment& n = segs_[next_i];
    if (tangent_now(i)) {  // the rest of the cycle on the next segment, at the end speed
      n.cycle_time = dt_ - s.cycle_time;
      n.currentvel = s.term_vel;
    }
    update_cycle(next_i, visible(next_i + 1));
    const bool this_one = s.cycle_time > n.cycle_time && tangent_now(i);
    status_vel_ = this_one ? s.currentvel : n.currentvel;
    status_line_ = this_one ? s.line : n.line;
    return;
  }
  if (s.remove) return;
  s.cycle_time = dt_;
  update_cycle(i, has_next);
  // The parabolic blend speed (tpComputeBlendVelocity runs every cycle; its result only
  // matters on the final deceleration, before the blend starts).
  if (has_next && s.on_final_decel && !s.blending_next && blend_now(i)) {
    const Segment& n = segs_[next_i];
    const auto tri = [&](const Segment& g, std::size_t k) {
      return finalized_now(k) ? g.target : 0.5 * g.target;
    };
    const BlendSpeeds b =
        blend_speeds(tangential_accel(i), tangential_accel(next_i), s.target, n.target, tri(s, i),
                     tri(n, next_i), target_vel(i), target_vel(next_i),
                     dot(s.acc_end, start_acc(n, overall_accel_now(next_i))), s.tolerance);
    s.blend_vel = b.v_this;
  }
  const bool starts = blend_now(i) && s.on_final_decel && s.currentvel < s.blend_vel;
  s.blending_next = s.blending_next || starts;
  if (has_next && s.blending_next) {
    update_cycle(next_i, false);  // the next segment runs alongside (its own target speed)
    const Segment& n = segs_[next_i];
    status_line_ = s.currentvel > n.currentvel ? s.line : n.line;
    status_vel_ = s.currentvel + n.currentvel;
  } else {
    status_vel_ = s.currentvel;
    status_line_ = s.line;
  }
}

std::size_t LinuxcncPlanner::segment_count() const noexcept { return segs_.size(); }

/// tpActivateSegment: a short tangent segment ramps its speed (ARC_BLEND_RAMP_FREQ).
void LinuxcncPlanner::activate(std::size_t i) {
  ++gen_;
  Segment& s = segs_[i];
  if (std::getenv("LNC_DEBUG"))
    std::fprintf(stderr,
                 "act %zu cyc %zu line %d sph %d tgt %.9g max %.9g fv %.9g tan %d bl %d req %.9g "
                 "cv %.9g kink %g/%g kv %g acc %g cons %d\n",
                 i, batch_cycle_, s.line, s.sph, s.target, s.maxvel, s.finalvel, s.tangent, s.blend,
                 s.reqvel, s.currentvel, s.kink_reduce, s.kink_reduce_prev, s.kink_vel, s.maxaccel,
                 s.consumes);
  s.active = true;
  s.blending_next = false;
  s.on_final_decel = false;
  const double length = s.target - s.progress;
  const double v_sum = s.currentvel + std::min(s.finalvel, target_vel(i));
  if (v_sum > 0.0 && 2.0 * length / v_sum < ramp_cutoff_s_ && !s.rapid && tangent_now(i) &&
      length != 0.0) {
    s.ramp = true;
  }
}

bool LinuxcncPlanner::step(LinuxcncCycle& out) {
  status_vel_ = 0.0;
  if (head_ >= segs_.size() || idle_left_ > 0) {
    out.world = pos_;
    out.vel = 0.0;
    out.line = 0;
    out.tool_offset_mm = status_tool_;
    if (head_ >= segs_.size()) return false;
    --idle_left_;  // the task has not queued the batch yet
    return true;
  }
  // The task queues this cycle's move (and the blend arc before it), then optimises.
  if (arrived_ < batch_end_ && segs_[arrived_].arrive <= batch_cycle_) {
    while (arrived_ < batch_end_ && segs_[arrived_].arrive <= batch_cycle_) ++arrived_;
    optimize(arrived_ - 1);
  }
  Segment& s = segs_[head_];
  if (!s.active) activate(head_);
  status_tool_ = s.tool_offset;
  run_segment_cycle(head_, head_ + 1);
  ++batch_cycle_;
  if (s.remove) {
    s.currentvel = 0.0;
    ++head_;
    if (head_ < segs_.size() && head_ == batch_end_) start_batch(head_);
  }
  out.world = pos_;
  out.vel = status_vel_;
  out.line = status_line_;
  out.tool_offset_mm = status_tool_;
  return true;
}

std::size_t LinuxcncPlanner::cruise(std::size_t max, std::array<double, 6>* world, double* vel,
                                    int& line) {
  // The preconditions that hold for every cycle of the run (see step, run_segment_cycle,
  // update_cycle, check_end and advance for the general cycle).
  if (max == 0 || head_ >= segs_.size() || idle_left_ > 0) return 0;
  Segment& s = segs_[head_];
  if (!s.active || s.splitting || s.remove || s.blending_next || s.sph || s.circle) return 0;
  const bool has_next = visible(head_ + 1);
  const CycleLimits& lim = cycle_limits(head_, has_next);
  // At v_target exactly: the cruise branch of update_cycle gives acc = 0 (no ramp).
  if ((s.ramp && lim.tangent) || !(s.currentvel == lim.v_target) ||
      !(lim.cruise_disc < std::numeric_limits<double>::infinity())) {
    return 0;
  }
  std::size_t n = max;
  if (arrived_ < batch_end_) {  // no segment arrives during the run
    const std::size_t due = segs_[arrived_].arrive;
    if (due <= batch_cycle_) return 0;
    n = std::min(n, due - batch_cycle_);
  }
  const double v = s.currentvel, dt = dt_, a_max = lim.a_max, v_f = lim.v_f;
  const double half_adt = a_max * dt * 0.5;
  const double term3 = half_adt * half_adt;
  const double v_avg = 0.5 * (v + v_f);
  if (lim.goes_on && !(v_avg > k_vel_eps)) return 0;
  double progress = s.progress;
  std::array<double, 6> pos = pos_;
  std::size_t j = 0;
  for (; j < n; ++j) {
    // update_cycle's cruise test on the progress before the cycle ...
    const double dx = s.target - progress;
    const double disc = v_f * v_f + a_max * (2.0 * dx - v * dt) + term3;
    if (!(disc >= lim.cruise_disc)) break;
    double p = progress + v * dt;  // acc = 0: (v_next + v) / 2 = v, exactly
    p = std::clamp(p, 0.0, s.target);
    // ... and check_end's on the progress after it: neither the end nor a split is near.
    const double dx_end = s.target - p;
    if (dx_end <= k_pos_eps) break;
    if (lim.goes_on) {
      const double t = std::max(0.5 * k_time_eps, dx_end / v_avg);
      const double a = (v_f - v) / t;
      if (a > a_max || a < -a_max || t < k_time_eps || t < dt) break;
    }
    const double d = p - progress;
    for (std::size_t k = 0; k < 6; ++k) pos[k] += s.per_progress[k] * d;  // advance
    progress = p;
    world[j] = pos;
    vel[j] = v;
  }
  if (j == 0) return 0;
  // The state the j cycles leave, as step leaves it.
  s.progress = progress;  // (currentvel stays v)
  s.cycle_time = dt_;
  s.vel_at_blend_start = v;
  s.on_final_decel = false;
  pos_ = pos;
  batch_cycle_ += j;
  status_vel_ = v;
  status_line_ = s.line;
  status_tool_ = s.tool_offset;
  line = s.line;
  return j;
}

}  // namespace rotsync::interp
