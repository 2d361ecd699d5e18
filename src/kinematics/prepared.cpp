#include "rotsync/kinematics/prepared.hpp"

#include <math.h>

#include <algorithm>

namespace rotsync::kinematics {
namespace {

PointBlock point(Vec3& p) { return {p.data(), p.data() + 1, p.data() + 2}; }

TrigBlock trig(const AxisTrig& t) { return {{&t.c[0], &t.c[1]}, {&t.s[0], &t.s[1]}}; }

/// (vi, vj) -> (c vi - sg s vj, sg s vi + c vj) for n cycles: inlined into a baseline and an
/// AVX2 variant, the same arithmetic element by element (no FMA), twice as wide.
[[gnu::always_inline]] inline void turn_body(const double* c, const double* s, double sg,
                                             double* vi, double* vj, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) {
    const double ss = sg * s[k], a = vi[k], b = vj[k];
    vi[k] = c[k] * a - ss * b;
    vj[k] = ss * a + c[k] * b;
  }
}
void turn(const double* c, const double* s, double sg, double* vi, double* vj, std::size_t n) {
  turn_body(c, s, sg, vi, vj, n);
}
__attribute__((target("avx2"))) void turn_avx2(const double* c, const double* s, double sg,
                                               double* vi, double* vj, std::size_t n) {
  turn_body(c, s, sg, vi, vj, n);
}

/// `t` from cycle `b` on.
TrigBlock offset(const TrigBlock& t, std::size_t b) {
  return {{t.c[0] + b, t.c[1] + b}, {t.s[0] + b, t.s[1] + b}};
}

}  // namespace

AxisTrig axis_trig(double r1, double r2) {
  AxisTrig t;
  for (int k = 0; k < 2; ++k) {
    const double a = k == 0 ? r1 : r2;
    if (a != 0.0) ::sincos(a, &t.s[k], &t.c[k]);
  }
  return t;
}

PreparedAxis::PreparedAxis(const RotaryAxis& ax) : d_(ax.direction), centre_(ax.centre) {
  const double x = d_.x(), y = d_.y(), z = d_.z();
  at_origin_ = centre_.x() == 0.0 && centre_.y() == 0.0 && centre_.z() == 0.0;
  if (x == 0.0 && y == 0.0) {
    i_ = 0, j_ = 1, sense_ = z > 0.0 ? 1.0 : -1.0;
  } else if (x == 0.0 && z == 0.0) {
    i_ = 2, j_ = 0, sense_ = y > 0.0 ? 1.0 : -1.0;
  } else if (y == 0.0 && z == 0.0) {
    i_ = 1, j_ = 2, sense_ = x > 0.0 ? 1.0 : -1.0;
  } else {
    general_ = true;
  }
}

void PreparedAxis::rotate(const double* c, const double* s, double sense, const PointBlock& v,
                          std::size_t n) const {
  if (general_) {
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 r = rodrigues(Vec3(v[0][k], v[1][k], v[2][k]), c[k], sense * s[k]);
      v[0][k] = r.x(), v[1][k] = r.y(), v[2][k] = r.z();
    }
    return;
  }
  static const bool avx2 = __builtin_cpu_supports("avx2");
  (avx2 ? turn_avx2 : turn)(c, s, sense_ * sense, v[static_cast<std::size_t>(i_)],
                            v[static_cast<std::size_t>(j_)], n);
}

void PreparedAxis::move(const double* c, const double* s, double sense, const PointBlock& x,
                        std::size_t n) const {
  if (at_origin_) return rotate(c, s, sense, x, n);
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t k = 0; k < n; ++k) x[a][k] -= centre_[static_cast<Eigen::Index>(a)];
  }
  rotate(c, s, sense, x, n);
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t k = 0; k < n; ++k) x[a][k] += centre_[static_cast<Eigen::Index>(a)];
  }
}

void PreparedAxis::rotate(double c, double s, double sense, Vec3& v) const {
  if (general_) {
    v = rodrigues(v, c, sense * s);
    return;
  }
  const double ss = sense_ * sense * s, a = v[i_], b = v[j_];
  v[i_] = c * a - ss * b;
  v[j_] = ss * a + c * b;
}

void PreparedAxis::move(double c, double s, double sense, Vec3& x) const {
  if (at_origin_) return rotate(c, s, sense, x);
  x -= centre_;
  rotate(c, s, sense, x);
  x += centre_;
}

PreparedMachine::PreparedMachine(const Machine& m) : tool_(0.0, 0.0, -m.tool_length_mm) {
  for (std::size_t k = 0; k < 2; ++k) {
    axis_[k] = PreparedAxis(m.rotary[k]);
    table_[k] = m.rotary[k].mount == Mount::Table;
    any_head_ = any_head_ || !table_[k];
  }
}

// Built for AVX2 too (target_clones; "avx2" without FMA: the same bits).
[[gnu::target_clones("avx2", "default")]] void PreparedMachine::add_head_tip(const PointBlock& p,
                                                                             const TrigBlock& t,
                                                                             std::size_t n,
                                                                             double sign) const {
  if (!any_head_) {
    for (std::size_t a = 0; a < 3; ++a) {
      const double h = sign * tool_[static_cast<Eigen::Index>(a)];
      for (std::size_t k = 0; k < n; ++k) p[a][k] += h;
    }
    return;
  }
  constexpr std::size_t k_chunk = 64;
  double h[3][k_chunk];
  for (std::size_t b = 0; b < n; b += k_chunk) {
    const std::size_t m = std::min(k_chunk, n - b);
    for (std::size_t a = 0; a < 3; ++a) std::fill_n(h[a], m, tool_[static_cast<Eigen::Index>(a)]);
    const PointBlock hb{h[0], h[1], h[2]};
    const TrigBlock tb = offset(t, b);
    for (std::size_t k = 2; k-- > 0;) {
      if (!table_[k]) axis_[k].move(tb.c[k], tb.s[k], 1.0, hb, m);
    }
    for (std::size_t a = 0; a < 3; ++a) {
      for (std::size_t k = 0; k < m; ++k) p[a][b + k] += sign * h[a][k];
    }
  }
}

void PreparedMachine::forward_tip(const PointBlock& p, const TrigBlock& t, std::size_t n) const {
  add_head_tip(p, t, n, 1.0);
  for (std::size_t k = 0; k < 2; ++k) {  // MCS -> table: outermost (R1) first, inverses
    if (table_[k]) axis_[k].move(t.c[k], t.s[k], -1.0, p, n);
  }
}

void PreparedMachine::linear_for(const PointBlock& p, const TrigBlock& t, std::size_t n) const {
  for (std::size_t k = 2; k-- > 0;) {  // table -> MCS: innermost (R2) first
    if (table_[k]) axis_[k].move(t.c[k], t.s[k], 1.0, p, n);
  }
  add_head_tip(p, t, n, -1.0);
}

void PreparedMachine::orientation(const PointBlock& v, const TrigBlock& t, std::size_t n) const {
  for (std::size_t k = 0; k < n; ++k) v[0][k] = 0.0, v[1][k] = 0.0, v[2][k] = 1.0;
  for (std::size_t k = 2; k-- > 0;) {  // spindle frame -> MCS through the head axes
    if (!table_[k]) axis_[k].rotate(t.c[k], t.s[k], 1.0, v, n);
  }
  for (std::size_t k = 0; k < 2; ++k) {  // MCS -> table
    if (table_[k]) axis_[k].rotate(t.c[k], t.s[k], -1.0, v, n);
  }
}

void PreparedMachine::add_head_tip(Vec3& p, const AxisTrig& t, double sign) const {
  if (!any_head_) {
    for (Eigen::Index a = 0; a < 3; ++a) p[a] += sign * tool_[a];
    return;
  }
  Vec3 h = tool_;
  for (std::size_t k = 2; k-- > 0;) {
    if (!table_[k]) axis_[k].move(t.c[k], t.s[k], 1.0, h);
  }
  for (Eigen::Index a = 0; a < 3; ++a) p[a] += sign * h[a];
}

Vec3 PreparedMachine::forward_tip(Vec3 linear, const AxisTrig& t) const {
  add_head_tip(linear, t, 1.0);
  for (std::size_t k = 0; k < 2; ++k) {
    if (table_[k]) axis_[k].move(t.c[k], t.s[k], -1.0, linear);
  }
  return linear;
}

Vec3 PreparedMachine::linear_for(Vec3 tip, const AxisTrig& t) const {
  for (std::size_t k = 2; k-- > 0;) {
    if (table_[k]) axis_[k].move(t.c[k], t.s[k], 1.0, tip);
  }
  add_head_tip(tip, t, -1.0);
  return tip;
}

Vec3 PreparedMachine::orientation(const AxisTrig& t) const {
  Vec3 v;
  orientation(point(v), trig(t), 1);
  return v;
}

Pose forward(const PreparedMachine& pm, const Axes5& a) {
  const AxisTrig t = axis_trig(a[3], a[4]);
  return Pose{pm.forward_tip(a.linear(), t), pm.orientation(t)};
}

Vec3 forward_tip(const PreparedMachine& pm, const Axes5& a) {
  return pm.forward_tip(a.linear(), axis_trig(a[3], a[4]));
}

Vec3 linear_for(const PreparedMachine& pm, const Vec3& tip, double r1, double r2) {
  return pm.linear_for(tip, axis_trig(r1, r2));
}

}  // namespace rotsync::kinematics
