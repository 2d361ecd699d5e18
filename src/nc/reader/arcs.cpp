// Arcs of the NC reader beyond G2/G3 with I J K or R: the general arc geometry (ArcGeom)
// of plane arcs and helices with extra turns (LinuxCNC P), Siemens CR= (radius) and CIP
// (circle through an intermediate point). See reader_impl.hpp.

#include <cmath>

#include "reader_impl.hpp"

namespace rotsync::nc::detail {

ArcGeom plane_arc(const Vec3& p0, const Vec3& p1, const Vec3& centre,
                  const std::array<int, 3>& axes, MotionMode mo, bool full, int extra_turns) {
  const int u = axes[0], v = axes[1], w = axes[2];
  ArcGeom g;
  g.n = Vec3::Zero();
  g.n[w] = 1.0;
  g.centre = p0;
  g.centre[u] = centre[u];
  g.centre[v] = centre[v];
  const Vec3 d0 = p0 - g.centre;  // in the plane (its w component is 0)
  g.radius = d0.norm();
  g.e1 = g.radius > 0.0 ? Vec3(d0 / g.radius) : Vec3::Zero();
  g.e2 = g.n.cross(g.e1);
  const double a0 = std::atan2(d0[v], d0[u]);
  const double a1 = std::atan2(p1[v] - g.centre[v], p1[u] - g.centre[u]);
  double sweep = a1 - a0;
  if (mo == MotionMode::ArcCcw) {  // CCW: positive sweep
    while (sweep <= 1e-12) sweep += 2 * k_pi;
    if (!full && sweep > 2 * k_pi - 1e-12) sweep -= 2 * k_pi;
    sweep += 2 * k_pi * extra_turns;
  } else {
    while (sweep >= -1e-12) sweep -= 2 * k_pi;
    if (!full && sweep < -2 * k_pi + 1e-12) sweep += 2 * k_pi;
    sweep -= 2 * k_pi * extra_turns;
  }
  g.sweep = sweep;
  g.rise = p1[w] - p0[w];
  return g;
}

Result<const char*> Reader::siemens_geometry_word(Block& b, const char* at, const char* end,
                                                  int col) {
  const char L = up(at[0]);
  const char* p = at + 1;
  if (L == 'C' && p + 1 < end && up(p[0]) == 'R' && p[1] == '=') {  // CR=
    double v = 0.0;
    const char* q = parse_num(p + 2, end, v);
    if (!q) return error(b.line, col, "word 'CR=' needs a number (the arc radius)");
    if (b.geo.cr) return error(b.line, col, "word 'CR=' appears twice in the block");
    if (!std::isfinite(v) || std::abs(v) > k_max_word_value) {
      return error(b.line, col,
                   fmt::format("word 'CR=': number out of range (|value| <= {:g})", k_max_word_value));
    }
    b.geo.cr = v;
    b.geo.cr_col = col;
    return q;
  }
  if ((L == 'I' || L == 'J' || L == 'K') && p + 1 < end && p[0] == '1' && p[1] == '=') {
    const std::string name = fmt::format("{}1=", L);
    double v = 0.0;
    const char* q = parse_num(p + 2, end, v);
    if (!q) return error(b.line, col, fmt::format("word '{}' needs a number", name));
    const unsigned bit = 1u << (L - 'I');
    if (b.geo.ip_mask & bit) return error(b.line, col, fmt::format("word '{}' appears twice in the block", name));
    if (!std::isfinite(v) || std::abs(v) > k_max_word_value) {
      return error(b.line, col, fmt::format("word '{}': number out of range (|value| <= {:g})",
                                            name, k_max_word_value));
    }
    if (!b.geo.ip_mask) b.geo.ip_col = col;
    b.geo.ip_mask |= bit;
    b.geo.ip[static_cast<std::size_t>(L - 'I')] = v;
    return q;
  }
  return static_cast<const char*>(nullptr);
}

Result<ArcGeom> Reader::cip_arc(const Block& b, const Vec3& p0, const Vec3& p1, int col) const {
  const int ln = b.line;
  if (!b.geo.ip_mask) {
    return error(ln, col, "CIP needs the intermediate point I1= J1= K1= (a component left out is "
                          "the start point's)");
  }
  if (b.geo.cr) return error(ln, b.geo.cr_col, "CR= in a CIP block: give the intermediate point only");
  // The intermediate point: absolute (G90) or relative to the start (G91), in program units.
  const double unit = inch_ ? k_mm_per_inch : 1.0;
  Vec3 pi = p0;
  for (int a = 0; a < 3; ++a) {
    if (!((b.geo.ip_mask >> a) & 1u)) continue;
    const double v = b.geo.ip[static_cast<std::size_t>(a)] * unit;
    pi[a] = absolute_ ? v : p0[a] + v;
  }
  const Vec3 a = pi - p0, c = p1 - p0;
  const Vec3 axc = a.cross(c);
  const double scale = a.norm() * c.norm();
  if (a.norm() < 1e-9 || c.norm() < 1e-9 || (pi - p1).norm() < 1e-9 ||
      !(axc.norm() > 1e-9 * scale)) {
    return error(ln, b.geo.ip_col,
                 fmt::format("CIP: the start ({:.4f}, {:.4f}, {:.4f}), the intermediate point "
                             "({:.4f}, {:.4f}, {:.4f}) and the end ({:.4f}, {:.4f}, {:.4f}) are "
                             "not three distinct points off one line, so no circle passes "
                             "through them",
                             p0.x(), p0.y(), p0.z(), pi.x(), pi.y(), pi.z(), p1.x(), p1.y(),
                             p1.z()));
  }
  ArcGeom g;
  // Circumcentre of the triangle p0, pi, p1.
  g.centre = p0 + (a.squaredNorm() * c - c.squaredNorm() * a).cross(axc) / (2.0 * axc.squaredNorm());
  const Vec3 d0 = p0 - g.centre, d1 = p1 - g.centre;
  g.radius = d0.norm();
  if (!(g.radius <= 1e7)) {
    return error(ln, b.geo.ip_col,
                 fmt::format("CIP: the circle's radius {:.3g} mm is beyond 10 km (the three "
                             "points are nearly on one line)",
                             g.radius));
  }
  // Normal: the turning sense start -> intermediate -> end.
  g.n = (pi - p0).cross(p1 - pi).normalized();
  g.e1 = d0 / g.radius;
  g.e2 = g.n.cross(g.e1);
  double sweep = std::atan2(d1.dot(g.e2), d1.dot(g.e1));
  if (sweep <= 1e-12) sweep += 2 * k_pi;
  g.sweep = sweep;
  g.rise = 0.0;
  return g;
}

}  // namespace rotsync::nc::detail
