#pragma once
// The near-singularity test's options, shared by `rotsync singularity` and
// `rotsync generate singularity`.
#include <string>

#include "options.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/testpiece/singularity.hpp"

namespace rotsync::cli {

/// --feed --tilt --length --y --ball-radius --transition --transition-blocks (the test) and
/// --branch --pole-tol (how its orientations are solved).
struct SingularityTestOptions {
  double feed = 1000;          ///< mm/min
  double tilt = 0.1;           ///< deg
  double length = 60;          ///< mm
  double y = 2;                ///< mm
  double ball_radius = 3;      ///< mm
  double transition = 1;       ///< mm
  int transition_blocks = 0;
  IkChoiceOptions ik_choice;  ///< --branch --pole-tol
  void add_to(CLI::App& app);
  /// The test, validated.
  [[nodiscard]] Result<testpiece::SingularityConfig> config() const;
  /// IK options from --branch and --pole-tol (travel checked), validated.
  [[nodiscard]] Result<kinematics::IkOptions> ik() const;
};

}  // namespace rotsync::cli
