#pragma once
/// \file path_ik.hpp
/// Rotary angles for a path given by tool orientations, as the simulation solves them: IK
/// point after point by continuity from the home position (`inverse` with the branch
/// preference and pole handling of `IkOptions`; at the pole the primary axis stays where
/// it was).

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"

namespace rotsync::kinematics {

/// The path with `rotary` set on every point: point 0 solved from all axes at 0 (as
/// `simulate` seeds its start), every further point from the previous solution.
/// \return the error of `inverse` (NoSolution, LimitExceeded, NotFinite) prefixed with the
/// point index and its WCS tool tip.
[[nodiscard]] Result<Path> with_rotary_angles(const Path& path, const Machine& m,
                                              const IkOptions& ik = {});

/// Axes for a sample of a path: its programmed rotary angles with the linear axes that put
/// the tip there, if it has angles; else IK of its pose by continuity from `previous`.
[[nodiscard]] Result<Axes5> axes_for(const Machine& m, const PathSample& ps,
                                     const Axes5& previous, const IkOptions& ik);

}  // namespace rotsync::kinematics
