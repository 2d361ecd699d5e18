#pragma once
/// \file prepared.hpp
/// A machine's rotary-axis geometry prepared once for repeated kinematics: what kind of
/// rotation each axis makes and where it is mounted is decided when the model is built, not
/// on every call. The model works on blocks of cycles held as one array per coordinate
/// (structure of arrays), so that each rotation is one loop the compiler vectorises; the
/// simulation keeps one model for the whole run. machine.hpp's `forward`, `forward_tip` and
/// `linear_for` are the same model applied to one pose.

#include <array>
#include <cstddef>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/types.hpp"

namespace rotsync::kinematics {

/// Coordinates of n points, one array per coordinate (x, y, z), changed in place.
using PointBlock = std::array<double*, 3>;

/// cos and sin of the two rotary angles for n cycles, one array each.
struct TrigBlock {
  std::array<const double*, 2> c{};
  std::array<const double*, 2> s{};
};

/// One rotary axis' rotation x -> c + Rot(d, θ)(x - c), given cos θ and sin θ. An axis along
/// ±X, ±Y or ±Z (all real machines) turns two coordinates (i, j) in their plane,
/// (v_i, v_j) -> (cos θ v_i - σ sin θ v_j, σ sin θ v_i + cos θ v_j) with σ = ±1 the sense of
/// d; any other direction takes Rodrigues' formula.
class PreparedAxis {
 public:
  PreparedAxis() = default;
  explicit PreparedAxis(const RotaryAxis& ax);

  /// v_k = Rot(d, θ_k) v_k for k < n, θ_k given by c[k] and `sense` * s[k] (sense -1: the
  /// inverse rotation).
  void rotate(const double* c, const double* s, double sense, const PointBlock& v,
              std::size_t n) const;
  /// x_k = centre + Rot(d, θ_k)(x_k - centre) for points.
  void move(const double* c, const double* s, double sense, const PointBlock& x,
            std::size_t n) const;
  /// One vector: `rotate` with n = 1, without the block's loops (the same arithmetic).
  void rotate(double c, double s, double sense, Vec3& v) const;
  /// One point: `move` with n = 1 (the same arithmetic).
  void move(double c, double s, double sense, Vec3& x) const;

 private:
  /// Rodrigues' formula for a direction not along a coordinate axis; ss = sense · sin θ.
  [[nodiscard]] Vec3 rodrigues(const Vec3& p, double c, double ss) const {
    return p * c + d_.cross(p) * ss + d_ * (d_.dot(p) * (1.0 - c));
  }

  Vec3 d_ = -Vec3::UnitZ();
  Vec3 centre_ = Vec3::Zero();
  bool general_ = false;   ///< direction not along a coordinate axis: Rodrigues
  bool at_origin_ = true;  ///< centre at the origin: no translation
  int i_ = 0, j_ = 1;      ///< plane of the rotation (coordinate axis d = ±(e_i × e_j))
  double sense_ = -1.0;    ///< σ: +1 if d points along +(e_i × e_j)
};

/// Forward kinematics and linear axes of a machine for given rotary trig, on blocks of
/// cycles. The model copies what it needs from the Machine.
class PreparedMachine {
 public:
  explicit PreparedMachine(const Machine& m);

  /// Linear axes in, WCS tool tips out (n cycles, in place), at the rotary angles of `t`.
  void forward_tip(const PointBlock& p, const TrigBlock& t, std::size_t n) const;
  /// WCS tool tips in, the linear axes that put the tip there out (n cycles, in place).
  void linear_for(const PointBlock& p, const TrigBlock& t, std::size_t n) const;
  /// WCS tool orientations (unit vectors, tip -> spindle) of n cycles into `v`.
  void orientation(const PointBlock& v, const TrigBlock& t, std::size_t n) const;

  /// One pose: `forward_tip` of the linear axes `linear`.
  [[nodiscard]] Vec3 forward_tip(Vec3 linear, const AxisTrig& t) const;
  /// One pose: `linear_for` of the tool tip `tip`.
  [[nodiscard]] Vec3 linear_for(Vec3 tip, const AxisTrig& t) const;
  /// One pose: `orientation`.
  [[nodiscard]] Vec3 orientation(const AxisTrig& t) const;

 private:
  /// p_k += sign · (tool tip relative to the gauge point, MCS) for n cycles: (0, 0, -L)
  /// turned by the head axes, innermost (R2) first.
  void add_head_tip(const PointBlock& p, const TrigBlock& t, std::size_t n, double sign) const;
  /// One pose: `add_head_tip` with n = 1 (the same arithmetic).
  void add_head_tip(Vec3& p, const AxisTrig& t, double sign) const;

  std::array<PreparedAxis, 2> axis_{};
  std::array<bool, 2> table_{true, true};  ///< mount of R1, R2
  bool any_head_ = false;
  Vec3 tool_ = Vec3::Zero();  ///< (0, 0, -L): the tip at home relative to the gauge point
};

/// machine.hpp's `forward`, `forward_tip` and `linear_for` of one pose on a model prepared
/// once (the same arithmetic; for callers that evaluate many poses of one machine).
[[nodiscard]] Pose forward(const PreparedMachine& pm, const Axes5& a);
[[nodiscard]] Vec3 forward_tip(const PreparedMachine& pm, const Axes5& a);
[[nodiscard]] Vec3 linear_for(const PreparedMachine& pm, const Vec3& tip, double r1, double r2);

/// cos/sin of two angles, exactly (1, 0) for an angle of 0 (an idle axis).
[[nodiscard]] AxisTrig axis_trig(double r1, double r2);

/// `axis_trig` of a block into arrays: c1[i], s1[i] = cos, sin r1[i]; c2, s2 of r2
/// (vectorised, within 4 ulp; an axis at 0 throughout gives exactly 1 and 0).
void axis_trig(const double* r1, const double* r2, std::size_t n, double* c1, double* s1,
               double* c2, double* s2);

}  // namespace rotsync::kinematics
