#include "rotsync/analysis/poles.hpp"

namespace rotsync::analysis {

using kinematics::forward;
using kinematics::pole_state;
using kinematics::PoleState;

void PoleMonitor::add(double t_s, const Axes5& ref) {
  const PoleState ps = pole_state(*m_, forward(*m_, ref).orientation, tol_);
  if (ps.pole && !in_) {
    in_ = true;
    open_ = PoleEvent{};
    open_.axis = ps.free_axis;
    open_.enter_t_s = t_s;
    open_.held_rad = ref[3 + static_cast<std::size_t>(ps.free_axis)];
  } else if (!ps.pole && in_) {
    in_ = false;
    open_.leave_t_s = t_s;
    open_.swing_rad = ref[3 + static_cast<std::size_t>(open_.axis)] - open_.held_rad;
    open_.left = true;
    done_.push_back(open_);
  }
  last_t_ = t_s;
}

std::vector<PoleEvent> PoleMonitor::events() const {
  std::vector<PoleEvent> ev = done_;
  if (in_) {
    PoleEvent e = open_;
    e.leave_t_s = last_t_;
    ev.push_back(e);
  }
  return ev;
}

}  // namespace rotsync::analysis
