#pragma once
/// \file controller.hpp
/// The controller model as a user writes it (the CLI's --fir, --cycle, --accdec,
/// --axis-accdec, --servo, --axis-servo, --max-cycles, --tolerance, --rotary-tolerance;
/// Python's keywords of the same names), resolved for a machine into the SimConfig the
/// Simulator runs, and validated: the one place the text forms are turned into models.

#include <string>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/smoothing/filter.hpp"

namespace rotsync::run {

struct ControllerSpec {
  std::vector<double> fir_s = {0.1, 0.064};  ///< moving averages in series, s (no `accdec`)
  double cycle_s = 0.001;                    ///< interpolation cycle, s
  /// The shared chain, stages joined by '+' (smoothing/spec.hpp): fir:T1,T2 | exp:T |
  /// bell:T | const-acc:A | before:acc=A,jerk=J; replaces `fir_s` when not empty.
  std::string accdec;
  /// Per-axis chains AXIS=SPEC: AXIS a machine axis letter, "linear" (X, Y, Z) or "rotary".
  std::vector<std::string> axis_accdec;
  /// The servo of every axis, kv=..,ff=..[,aff=..,kp=..,ti=..,td=..] (servo/spec.hpp).
  std::string servo;
  std::vector<std::string> axis_servo;  ///< per-axis servo overrides AXIS=LIST
  double max_cycles = 1e8;              ///< refuse longer runs
  double tolerance_mm = 0.01;           ///< planned scheme: tip blend tolerance
  double rotary_tolerance_deg = 0.1;    ///< planned scheme: rotary blend tolerance
};

/// The shared chain `spec` describes (`accdec`, else `fir_s`), validated. Errors about the
/// cycle name the field "cycle_s"; every other names the setting whose text is wrong:
/// field "accdec" or "fir_s", the message the parser's.
[[nodiscard]] Result<smoothing::FilterConfig> resolve_filter(const ControllerSpec& spec);

/// Chains, servos and planner tolerances for machine `m` (axis letters from its axis
/// names), validated. Errors as resolve_filter's, and the field "tolerance_mm",
/// "rotary_tolerance_deg", "servo", "axis_accdec"/"axis_servo" (the list, or an entry's axis)
/// or "axis_accdec[i]"/"axis_servo[i]" (its entry i's text) with the message of what refused
/// it; the SimConfig's own checks name theirs.
[[nodiscard]] Result<SimConfig> resolve_sim_config(const ControllerSpec& spec,
                                                   const kinematics::Machine& m);

/// One-line description for reports, e.g. "fir:0.1,0.064; C=exp:0.03; servo kv=30".
[[nodiscard]] std::string describe(const ControllerSpec& spec);

/// IK options from a branch name (kinematics::parse_branch) and the pole tolerance in
/// degrees (its range stated to 4 digits), travel checked, validated.
[[nodiscard]] Result<kinematics::IkOptions> resolve_ik(const std::string& branch,
                                                       double pole_tol_deg);

/// deg -> rad for a setting whose range is stated in degrees to 4 digits (0.2 rad as
/// [0, 11.46] deg): the stated maximum is taken as the bound itself, so that it is accepted.
[[nodiscard]] double deg_to_rad_stated(double deg, double max_rad);

}  // namespace rotsync::run
