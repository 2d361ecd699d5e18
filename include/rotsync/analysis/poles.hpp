#pragma once
/// \file poles.hpp
/// Passages of a simulation through the pole of the machine's rotary axes (the primary axis
/// undetermined), detected from the reference axes cycle by cycle.

#include <vector>

#include "rotsync/kinematics/machine.hpp"

namespace rotsync::analysis {

using kinematics::Machine;

/// One passage through the pole: the free axis was held from `enter_t_s` to `leave_t_s`
/// and had to swing by `swing_rad` in the first cycle after leaving it.
struct PoleEvent {
  int axis = -1;          ///< free axis (0 = R1, 1 = R2)
  double enter_t_s = 0.0;
  double leave_t_s = 0.0;  ///< equal to the end time if it never left
  double held_rad = 0.0;   ///< angle it was held at
  double swing_rad = 0.0;  ///< signed jump on leaving (0 if it never left)
  bool left = false;
};

/// Streaming detector of pole passages from the reference axes of a simulation (feed it
/// each cycle's time and reference axes; it recomputes the orientation by FK).
class PoleMonitor {
 public:
  explicit PoleMonitor(const Machine& m, double tol_rad = 1e-9) : m_(&m), tol_(tol_rad) {}
  void add(double t_s, const Axes5& ref);
  /// Events so far (an open one is closed at the last time seen).
  [[nodiscard]] std::vector<PoleEvent> events() const;

 private:
  const Machine* m_;
  double tol_;
  bool in_ = false;
  double last_t_ = 0.0;
  PoleEvent open_{};
  std::vector<PoleEvent> done_;
};

}  // namespace rotsync::analysis
