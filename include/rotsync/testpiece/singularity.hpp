#pragma once
/// \file singularity.hpp
/// The near-singularity test of the paper's §5 (Fig. 15-17).
///
/// Geometry (WCS, mm): the surface is the plane z = y, tilted 45° from the XZ plane about
/// X, unit normal n = (0, −1, 1)/√2. A ball end mill of radius R is fed along +X; the
/// controlled point is the ball centre (the tool length is measured to it), so the tool
/// orientation does not move the contact point. The ball-centre line is
///   p(x) = (x, y0, y0 + R√2),  x in [−length/2, length/2].
/// Tool orientation: first half v1 = Ry(−tilt)·z = (−sin t, 0, cos t) (tilted about Y),
/// second half v2 = Rx(tilt)·z = (0, −sin t, cos t) (tilted about X). Near the pole (tool
/// ∥ C) the primary axis must turn by the change of the tool's azimuth: 90°.
///
/// Transition (our design; the paper does not say how the control passes X = 0): the
/// orientation cannot jump, so over a transition of length T centred on X = 0 the tool
/// keeps its tilt t and its tilt axis turns from −Y to +X:
///   v(b) = Rot(k(b), t)·z,  k(b) = Rz(b·π/2)·(−Y),  b = 10u³ − 15u⁴ + 6u⁵,  u = (x + T/2)/T,
/// a quintic smoothstep (b', b'' = 0 at both ends), so on a B-C table-table machine C(x)
/// = C0 + 90°·b(u) and B stays at ∓tilt: C turns continuously, with peak rate
/// 90°·(15/8)·F/T, peak acceleration 90°·(10/√3)·F²/T² and jerk 90°·60·F³/T³ (at the ends
/// of the transition) in the WCS scheme. The transition is written as N short blocks
/// (component-wise orientation interpolation within each), N chosen so that a block is
/// at most a quarter of the distance fed per cycle (16 <= N <= 4000), or `transition_blocks`.

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"

namespace rotsync::testpiece {

struct SingularityConfig {
  double feed_mm_min = 1000.0;   ///< tool (ball-centre) feed in the WCS
  double tilt_deg = 0.1;         ///< tool tilt from the pole (Z), both halves
  double length_mm = 60.0;       ///< path length along X, centred on X = 0
  double y_mm = 2.0;             ///< y0: distance of the path from the C axis (WCS Y)
  double ball_radius_mm = 3.0;   ///< R
  double transition_mm = 1.0;    ///< T: length of the orientation transition at X = 0
  int transition_blocks = 0;     ///< N; 0 = automatic (see file comment)
};

/// Check (errors name the field, `Error::field`): feed_mm_min in [1e-3, 1e5] mm/min,
/// tilt_deg in [1e-6, 10] deg, length_mm in [1e-3, 1e4] mm, |y_mm| <= 1e4 mm,
/// ball_radius_mm in [0, 100] mm, transition_mm in [1e-6, length/2] mm, transition_blocks
/// in [0, 1e6].
[[nodiscard]] Result<void> validate(const SingularityConfig& cfg);

/// The pole tolerance of IK (kinematics::IkOptions::pole_tol_rad) must be below the test's
/// tilt, else the whole test counts as at the pole. Error field "pole_tol_rad".
[[nodiscard]] Result<void> check_pole_tolerance(const SingularityConfig& cfg, double pole_tol_rad);

/// Surface normal n (WCS), the direction of the signed contour error.
[[nodiscard]] Vec3 singularity_normal();

/// Tool orientation at WCS x (the definition above).
[[nodiscard]] Vec3 singularity_orientation(const SingularityConfig& cfg, double x_mm);

/// The number of transition blocks of the path: `transition_blocks`, or for 0 the automatic
/// count for `cycle_s` (see the file comment). Assumes a validated config and cycle_s > 0.
[[nodiscard]] int singularity_transition_blocks(const SingularityConfig& cfg, double cycle_s);

/// The test as a Path (tool orientations, no programmed rotary angles, so that IK runs
/// every cycle). `cycle_s` sizes the transition blocks when `transition_blocks` = 0.
[[nodiscard]] Result<Path> singularity_path(const SingularityConfig& cfg, double cycle_s);

}  // namespace rotsync::testpiece
