#include "rotsync/kinematics/machine.hpp"

#include <fmt/format.h>
#include <math.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "rotsync/kinematics/prepared.hpp"
#include "rotsync/kinematics/tool_frame.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/named.hpp"

namespace rotsync::kinematics {
namespace {

/// Angle that turns u into v about unit axis w (Paden-Kahan subproblem 1).
double subproblem1(const Vec3& w, const Vec3& u, const Vec3& v) {
  const Vec3 up = u - w * w.dot(u);
  const Vec3 vp = v - w * w.dot(v);
  return std::atan2(w.dot(up.cross(vp)), up.dot(vp));
}

double wrap_pi(double a) {
  a = std::remainder(a, 2.0 * k_pi);
  return a <= -k_pi ? a + 2.0 * k_pi : a;
}

}  // namespace

int Machine::rotary_index(char axis) const noexcept {
  for (int i = 0; i < 2; ++i) {
    if (rotary[static_cast<std::size_t>(i)].name == axis) return i;
  }
  return -1;
}

std::array<std::string, 5> Machine::axis_names() const {
  return {std::string(1, linear[0].name), std::string(1, linear[1].name),
          std::string(1, linear[2].name), std::string(1, rotary[0].name),
          std::string(1, rotary[1].name)};
}

KinematicType kinematic_type(const Machine& m) noexcept {
  const bool h1 = m.rotary[0].mount == Mount::Head, h2 = m.rotary[1].mount == Mount::Head;
  if (h1 && h2) return KinematicType::HeadHead;
  if (!h1 && !h2) return KinematicType::TableTable;
  return KinematicType::HeadTable;
}

constexpr Named<KinematicType> k_kinematic_types[] = {{KinematicType::TableTable, "table-table"},
                                                      {KinematicType::HeadHead, "head-head"},
                                                      {KinematicType::HeadTable, "head-table"}};

const char* to_string(KinematicType t) noexcept { return name_of(k_kinematic_types, t).data(); }

int tilt_axis(const Machine& m) noexcept {
  const double z0 = std::abs(m.rotary[0].direction.z());
  const double z1 = std::abs(m.rotary[1].direction.z());
  return z0 <= z1 ? 0 : 1;
}

constexpr Named<Branch> k_branches[] = {{Branch::Continuity, "continuity"},
                                        {Branch::SymPlus, "sym+"},
                                        {Branch::SymMinus, "sym-"},
                                        {Branch::Shortest, "shortest"}};

const char* to_string(Branch b) noexcept { return name_of(k_branches, b).data(); }

Result<Branch> parse_branch(const std::string& text) {
  if (const auto b = parse_named(k_branches, text)) return *b;
  return fail_field(
      ErrorCode::InvalidArgument, "branch",
      fmt::format("branch must be continuity, sym+, sym- or shortest (got '{}')", text));
}

Machine paper_machine() {
  Machine m;
  m.name = "paper-bc";
  m.description =
      "B-C table-table machine of the paper (Fig. 2, DMG Mori NMV3000DCG): B about -Y "
      "carrying C about -Z, both through the WCS origin";
  m.rotary[0] = RotaryAxis{.name = 'B', .mount = Mount::Table, .direction = -Vec3::UnitY()};
  m.rotary[1] = RotaryAxis{.name = 'C', .mount = Mount::Table, .direction = -Vec3::UnitZ()};
  m.tool_length_mm = 0.0;
  return m;
}

namespace {

/// Travel min < max, and the dynamic limits (velocity, acceleration, jerk) finite and >= 0.
Result<void> validate_limits(const Machine& m, char axis, double min, double max,
                             const std::array<double, 3>& dynamic) {
  if (!(min < max)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("machine '{}': axis {} travel needs min < max", m.name, axis));
  }
  for (double lim : dynamic) {
    if (!(lim >= 0.0) || !std::isfinite(lim)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("machine '{}': axis {} dynamic limits must be finite and >= 0 "
                              "(0 = not limited)",
                              m.name, axis));
    }
  }
  return {};
}

}  // namespace

Result<void> validate(const Machine& m) {
  for (const RotaryAxis& ax : m.rotary) {
    if (!ax.direction.allFinite() || std::abs(ax.direction.norm() - 1.0) > 1e-9) {
      return fail(
          ErrorCode::InvalidArgument,
          fmt::format("machine '{}': axis {} direction must be a unit vector", m.name, ax.name));
    }
    if (!ax.centre.allFinite() || !(ax.centre.cwiseAbs().maxCoeff() <= k_max_machine_length_mm)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("machine '{}': axis {} centre must be finite, each coordinate "
                              "within ±{:g} mm",
                              m.name, ax.name, k_max_machine_length_mm));
    }
    ROTSYNC_TRY(validate_limits(m, ax.name, ax.min_rad, ax.max_rad,
                                {ax.max_velocity_rad_s, ax.max_accel_rad_s2, ax.max_jerk_rad_s3}));
  }
  for (const LinearAxis& ax : m.linear) {
    ROTSYNC_TRY(validate_limits(m, ax.name, ax.min_mm, ax.max_mm,
                                {ax.max_velocity_mm_s, ax.max_accel_mm_s2, ax.max_jerk_mm_s3}));
  }
  if (m.rotary[0].name == m.rotary[1].name) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("machine '{}': the two rotary axes are both named {}", m.name,
                            m.rotary[0].name));
  }
  if (m.rotary[0].direction.cross(m.rotary[1].direction).norm() < 1e-6) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("machine '{}': rotary axes {} and {} are parallel", m.name,
                            m.rotary[0].name, m.rotary[1].name));
  }
  for (int k = 0; k < 2; ++k) {
    const auto& r = m.reference[static_cast<std::size_t>(k)];
    if (!r) continue;
    const std::string v = travel_violation(m, *r);
    if (!v.empty()) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("machine '{}': the {} puts axis {}", m.name,
                              k == 0 ? "home position" : "second reference point", v));
    }
  }
  if (!(std::abs(m.tool_length_mm) <= k_max_machine_length_mm)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("machine '{}': tool length must be finite, within ±{:g} mm", m.name,
                            k_max_machine_length_mm));
  }
  return {};
}

Axes5 reference_point(const Machine& m, int which) {
  const auto& own = m.reference[which == 0 ? 0 : 1];
  if (own) return *own;
  if (which != 0 && m.reference[0]) return *m.reference[0];
  Axes5 a;
  for (std::size_t i = 0; i < 3; ++i) {
    const LinearAxis& ax = m.linear[i];
    const double want = i == 2 && std::isfinite(ax.max_mm) ? ax.max_mm : 0.0;
    a[i] = std::clamp(want, ax.min_mm, ax.max_mm);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    a[3 + i] = std::clamp(0.0, m.rotary[i].min_rad, m.rotary[i].max_rad);
  }
  return a;
}

Pose forward(const Machine& m, const Axes5& a) { return forward(PreparedMachine(m), a); }

Mat3 tool_frame(const Machine& m, double r1, double r2) {
  // As PreparedMachine::orientation, for the three machine directions at once: spindle ->
  // MCS through the head axes (R2 innermost), then MCS -> table (R1 outermost first).
  const double th[2] = {r1, r2};
  Mat3 q = Mat3::Identity();
  for (std::size_t k = 2; k-- > 0;) {
    if (m.rotary[k].mount == Mount::Head) q = Eigen::AngleAxisd(th[k], m.rotary[k].direction) * q;
  }
  for (std::size_t k = 0; k < 2; ++k) {
    if (m.rotary[k].mount == Mount::Table) q = Eigen::AngleAxisd(-th[k], m.rotary[k].direction) * q;
  }
  return q;
}

Vec3 forward_tip(const Machine& m, const Axes5& a) { return forward_tip(PreparedMachine(m), a); }

Vec3 linear_for(const Machine& m, const Vec3& tip, double r1, double r2) {
  return linear_for(PreparedMachine(m), tip, r1, r2);
}

Vec3 forward_tip(const Machine& m, const Vec3& linear, const AxisTrig& t) {
  return PreparedMachine(m).forward_tip(linear, t);
}

Vec3 linear_for(const Machine& m, const Vec3& tip, const AxisTrig& t) {
  return PreparedMachine(m).linear_for(tip, t);
}

RotarySolutions rotary_solutions(const Machine& m, const Vec3& orientation,
                                 const std::array<double, 2>& previous, double pole_tol_rad) {
  // The orientation condition, with Ri = Rot(di, θi), written uniformly as
  //   Rot(w1, θ1) Rot(w2, θ2) p = q   (Paden-Kahan subproblem 2):
  //   table-table  R1 R2 v = z           -> w = (d1, d2), p = v, q = z
  //   head-head    R1 R2 z = v           -> w = (d1, d2), p = z, q = v
  //   head-table   Rt v = Rh z  <=>  Rot(-dh, θh) Rot(dt, θt) v = z -> w = (-dh, dt)
  const RotaryAxis& a1 = m.rotary[0];
  const RotaryAxis& a2 = m.rotary[1];
  const Vec3 z = Vec3::UnitZ();
  const Vec3& v = orientation;
  Vec3 w1 = a1.direction, w2 = a2.direction, p = v, q = z;
  bool swap = false;  // solved (θ1, θ2) are (R2, R1)
  if (a1.mount == Mount::Head && a2.mount == Mount::Head) {
    p = z;
    q = v;
  } else if (a1.mount != a2.mount) {
    const bool first_is_head = a1.mount == Mount::Head;
    const RotaryAxis& h = first_is_head ? a1 : a2;
    const RotaryAxis& t = first_is_head ? a2 : a1;
    w1 = -h.direction;
    w2 = t.direction;
    swap = !first_is_head;
  }
  const double prev1 = swap ? previous[1] : previous[0];
  const double prev2 = swap ? previous[0] : previous[1];

  RotarySolutions out;
  auto push = [&](double th1, double th2) {
    const std::array<double, 2> s{wrap_pi(th1), wrap_pi(th2)};
    out.sol[static_cast<std::size_t>(out.count++)] = swap ? std::array<double, 2>{s[1], s[0]} : s;
  };
  const double tol_len = std::sin(pole_tol_rad);
  if (p.cross(w2).norm() <= tol_len) {  // θ2 free: p lies on axis 2
    if (std::abs(w1.dot(p) - w1.dot(q)) > 1e-9) return out;
    out.pole = true;
    out.free_axis = swap ? 0 : 1;
    push(subproblem1(w1, p, q), prev2);
    return out;
  }
  if (q.cross(w1).norm() <= tol_len) {  // θ1 free: q lies on axis 1
    if (std::abs(w2.dot(p) - w2.dot(q)) > 1e-9) return out;
    out.pole = true;
    out.free_axis = swap ? 1 : 0;
    const Vec3 c = Eigen::AngleAxisd(-prev1, w1).toRotationMatrix() * q;
    push(prev1, subproblem1(w2, p, c));
    return out;
  }
  const double c12 = w1.dot(w2);
  const double denom = c12 * c12 - 1.0;
  const double alpha = (c12 * w2.dot(p) - w1.dot(q)) / denom;
  const double beta = (c12 * w1.dot(q) - w2.dot(p)) / denom;
  const Vec3 w12 = w1.cross(w2);
  const double g2 =
      (p.squaredNorm() - alpha * alpha - beta * beta - 2 * alpha * beta * c12) / w12.squaredNorm();
  if (g2 < -1e-12) return out;  // unreachable orientation
  const int n = g2 <= 1e-18 ? 1 : 2;
  for (int k = 0; k < n; ++k) {
    const double gamma = (k == 0 ? 1.0 : -1.0) * std::sqrt(std::max(0.0, g2));
    const Vec3 c = alpha * w1 + beta * w2 + gamma * w12;
    push(subproblem1(w1, c, q), subproblem1(w2, p, c));
  }
  return out;
}

double unwind(double a, double reference) noexcept {
  return reference + std::remainder(a - reference, 2.0 * k_pi);
}

namespace {

constexpr double k_travel_tol = 1e-9;  // rad or mm of slack on travel limits

/// `a` unwound next to `reference`, shifted by whole turns into [lo, hi] when possible
/// (the equivalent nearest to `reference` among those inside).
double place_in_travel(double a, double reference, double lo, double hi) {
  const double u = unwind(a, reference);
  if (u >= lo - k_travel_tol && u <= hi + k_travel_tol) return u;
  if (!std::isfinite(lo) && !std::isfinite(hi)) return u;
  double best = u, best_d = std::numeric_limits<double>::infinity();
  for (int k = -3; k <= 3; ++k) {
    const double c = u + 2.0 * k_pi * k;
    if (c >= lo - k_travel_tol && c <= hi + k_travel_tol && std::abs(c - reference) < best_d) {
      best = c;
      best_d = std::abs(c - reference);
    }
  }
  return best;
}

std::string fmt_limit(double v) {
  return std::isfinite(v) ? fmt::format("{:g}", v) : (v < 0 ? "-inf" : "inf");
}

}  // namespace

std::string travel_violation(const Machine& m, const Axes5& a) {
  for (std::size_t i = 0; i < 3; ++i) {
    const LinearAxis& ax = m.linear[i];
    if (a[i] < ax.min_mm - k_travel_tol || a[i] > ax.max_mm + k_travel_tol) {
      return fmt::format("{} = {:.3f} mm beyond its travel [{}, {}] mm", ax.name, a[i],
                         fmt_limit(ax.min_mm), fmt_limit(ax.max_mm));
    }
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const RotaryAxis& ax = m.rotary[i];
    const double v = a[3 + i];
    if (v < ax.min_rad - k_travel_tol || v > ax.max_rad + k_travel_tol) {
      return fmt::format("{} = {:.3f} deg beyond its travel [{}, {}] deg", ax.name, rad_to_deg(v),
                         fmt_limit(rad_to_deg(ax.min_rad)), fmt_limit(rad_to_deg(ax.max_rad)));
    }
  }
  return {};
}

IkBranches inverse_branches(const Machine& m, const Pose& pose, const Axes5& previous,
                            const IkOptions& opt) {
  IkBranches out;
  if (!pose.tip.allFinite() || !pose.orientation.allFinite() || !(pose.orientation.norm() > 0.0)) {
    return out;
  }
  const RotarySolutions rs = rotary_solutions(m, pose.orientation.normalized(),
                                              {previous[3], previous[4]}, opt.pole_tol_rad);
  out.pole = rs.pole;
  out.free_axis = rs.free_axis;
  for (int k = 0; k < rs.count; ++k) {
    const auto& s = rs.sol[static_cast<std::size_t>(k)];
    const double r1 = place_in_travel(s[0], previous[3], m.rotary[0].min_rad, m.rotary[0].max_rad);
    const double r2 = place_in_travel(s[1], previous[4], m.rotary[1].min_rad, m.rotary[1].max_rad);
    const Vec3 lin = linear_for(m, pose.tip, r1, r2);
    IkBranch& b = out.branch[static_cast<std::size_t>(out.count++)];
    b.axes.v = {lin.x(), lin.y(), lin.z(), r1, r2};
    b.violation = travel_violation(m, b.axes);
    b.within_travel = b.violation.empty();
  }
  return out;
}

PoleState pole_state(const Machine& m, const Vec3& orientation, double tol_rad) {
  const RotarySolutions rs = rotary_solutions(m, orientation.normalized(), {0.0, 0.0}, tol_rad);
  return {rs.pole, rs.free_axis};
}

Result<void> validate(const IkOptions& opt) {
  if (!(opt.pole_tol_rad >= 0.0 && opt.pole_tol_rad <= k_max_pole_tol_rad)) {
    return fail_field(
        ErrorCode::InvalidArgument, "pole_tol_rad",
        fmt::format("pole_tol_rad must be in [0, {:g}] rad = [0, {:.4g}] deg (got {:g} rad "
                    "= {:.4g} deg)",
                    k_max_pole_tol_rad, rad_to_deg(k_max_pole_tol_rad), opt.pole_tol_rad,
                    rad_to_deg(opt.pole_tol_rad)));
  }
  return {};
}

Result<Axes5> inverse(const Machine& m, const Pose& pose, const Axes5& previous,
                      const IkOptions& opt) {
  if (!pose.tip.allFinite() || !pose.orientation.allFinite() ||
      !(pose.orientation.norm() > 1e-12)) {
    return fail(ErrorCode::NotFinite, "inverse kinematics: pose is not finite");
  }
  if (!std::all_of(previous.v.begin(), previous.v.end(),
                   [](double x) { return std::isfinite(x); })) {
    return fail_field(ErrorCode::InvalidArgument, "previous",
                      "inverse kinematics: previous axes must be finite");
  }
  ROTSYNC_TRY(validate(opt));
  const IkBranches bs = inverse_branches(m, pose, previous, opt);
  if (bs.count == 0) {
    return fail(
        ErrorCode::NoSolution,
        fmt::format("machine '{}' cannot reach tool orientation ({:.6f}, {:.6f}, {:.6f})", m.name,
                    pose.orientation.x(), pose.orientation.y(), pose.orientation.z()));
  }
  const std::size_t tilt = 3 + static_cast<std::size_t>(tilt_axis(m));
  auto motion_sum = [&](const Axes5& a) {
    return std::abs(a[3] - previous[3]) + std::abs(a[4] - previous[4]);
  };
  auto motion_max = [&](const Axes5& a) {
    return std::max(std::abs(a[3] - previous[3]), std::abs(a[4] - previous[4]));
  };
  auto preferred = [&](const Axes5& a) {
    const double t = wrap_pi(a[tilt]);
    if (opt.branch == Branch::SymPlus) return t >= -1e-12;
    if (opt.branch == Branch::SymMinus) return t <= 1e-12;
    return true;
  };
  int pick = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  bool best_pref = false;
  for (int k = 0; k < bs.count; ++k) {
    const IkBranch& b = bs.branch[static_cast<std::size_t>(k)];
    if (opt.check_travel && !b.within_travel) continue;
    const bool pref = preferred(b.axes);
    const double cost = opt.branch == Branch::Shortest
                            ? motion_max(b.axes) + 1e-9 * motion_sum(b.axes)
                            : motion_sum(b.axes);
    if (pick < 0 || (pref && !best_pref) || (pref == best_pref && cost < best_cost)) {
      pick = k;
      best_cost = cost;
      best_pref = pref;
    }
  }
  if (pick < 0) {
    return fail(ErrorCode::LimitExceeded,
                fmt::format("machine '{}': every inverse-kinematics solution is outside the "
                            "travel: {}",
                            m.name, bs.branch[0].violation));
  }
  return bs.branch[static_cast<std::size_t>(pick)].axes;
}

}  // namespace rotsync::kinematics
