#include "rotsync/kinematics/catalog.hpp"

#include <string>
#include <utility>

namespace rotsync::kinematics {
namespace {

/// Travel and dynamic limits of a linear axis (mm, mm/s, mm/s², mm/s³).
LinearAxis linear(char name, double min_mm, double max_mm, double v, double a, double j) {
  return LinearAxis{name, min_mm, max_mm, v, a, j};
}

/// The dynamic limits of a rotary axis from degrees (deg/s, deg/s², deg/s³).
void set_limits(RotaryAxis& r, double v, double a, double j) {
  r.max_velocity_rad_s = deg_to_rad(v);
  r.max_accel_rad_s2 = deg_to_rad(a);
  r.max_jerk_rad_s3 = deg_to_rad(j);
}

/// A rotary axis from degrees (travel, deg/s, deg/s², deg/s³).
RotaryAxis rotary(char name, Mount mount, const Vec3& dir, const Vec3& centre, double min_deg,
                  double max_deg, double v, double a, double j) {
  RotaryAxis r;
  r.name = name;
  r.mount = mount;
  r.direction = dir;
  r.centre = centre;
  r.min_rad = deg_to_rad(min_deg);
  r.max_rad = deg_to_rad(max_deg);
  set_limits(r, v, a, j);
  return r;
}

/// A machine of the catalogue from its axes (the rotary axes in chain order, R1 then R2).
Machine machine(std::string name, std::string description, std::array<LinearAxis, 3> linear,
                const RotaryAxis& first, const RotaryAxis& second, double tool_length_mm) {
  Machine m;
  m.name = std::move(name);
  m.description = std::move(description);
  m.linear = linear;
  m.rotary = {first, second};
  m.tool_length_mm = tool_length_mm;
  return m;
}

constexpr double k_inf = std::numeric_limits<double>::infinity();

/// Typical limits of a small machining centre (assumed, not from a data sheet): 50 m/min,
/// 0.5 g, 50 m/s³ on the linear axes.
std::array<LinearAxis, 3> small_vmc_linear(double x, double y, double z_lo, double z_hi) {
  return {linear('X', -x, x, 833.333, 5000.0, 50000.0),
          linear('Y', -y, y, 833.333, 5000.0, 50000.0),
          linear('Z', z_lo, z_hi, 833.333, 5000.0, 50000.0)};
}

Machine linuxcnc_trt(bool offsets) {
  // xyzbc-trt-kins: J = Ry(B)(Rz(C)(P - r) - d) + d + r, +B about +Y, +C about +Z.
  // As a chain: C about +Z through r, carried by B about +Y through r + d.
  const Vec3 r = offsets ? Vec3(10.0, 20.0, 30.0) : Vec3::Zero();  // x/y/z-rot-point
  const Vec3 d = offsets ? Vec3(40.0, 0.0, 60.0) : Vec3::Zero();   // x-offset, 0, z-offset
  return machine(
      offsets ? "linuxcnc-xyzbc-trt-offsets" : "linuxcnc-xyzbc-trt",
      offsets ? "LinuxCNC xyzbc-trt-kins, B-C table-table, +B about +Y, +C about +Z (CCW); "
                "rotation point (10, 20, 30) mm, x-offset 40 mm, z-offset 60 mm (example "
                "offsets, not LinuxCNC's defaults)"
              : "LinuxCNC xyzbc-trt-kins as it ships: every rotation point and offset 0 "
                "(B-C table-table, +B about +Y, +C about +Z, CCW)",
      small_vmc_linear(500.0, 500.0, -500.0, 500.0),
      rotary('B', Mount::Table, Vec3::UnitY(), r + d, -120.0, 120.0, 180.0, 1800.0, 36000.0),
      rotary('C', Mount::Table, Vec3::UnitZ(), r, -k_inf, k_inf, 360.0, 3600.0, 72000.0), 0.0);
}

Machine paper() {
  Machine m = paper_machine();
  m.linear = small_vmc_linear(350.0, 300.0, -200.0, 500.0);
  // Travel as assumed for a trunnion of this size; dynamic limits assumed too.
  m.rotary[0].min_rad = deg_to_rad(-120.0);
  m.rotary[0].max_rad = deg_to_rad(120.0);
  set_limits(m.rotary[0], 180.0, 1800.0, 36000.0);
  set_limits(m.rotary[1], 360.0, 3600.0, 72000.0);
  return m;
}

Machine ac_table() {
  return machine(
      "ac-table",
      "A-C table-table (trunnion): A about +X through (0, 0, -80) mm carrying C about +Z "
      "through the WCS origin",
      small_vmc_linear(400.0, 400.0, -300.0, 400.0),
      rotary('A', Mount::Table, Vec3::UnitX(), Vec3(0.0, 0.0, -80.0), -120.0, 30.0, 180.0, 1800.0,
             36000.0),
      rotary('C', Mount::Table, Vec3::UnitZ(), Vec3::Zero(), -k_inf, k_inf, 360.0, 3600.0, 72000.0),
      0.0);
}

Machine bc_head() {
  return machine(
      "bc-head-head",
      "B-C head-head (tilting spindle, fork head): C about +Z on the ram carrying B about +Y "
      "through the pivot 150 mm above the gauge point; tool length 100 mm",
      small_vmc_linear(1000.0, 800.0, -600.0, 600.0),
      rotary('C', Mount::Head, Vec3::UnitZ(), Vec3::Zero(), -360.0, 360.0, 180.0, 1800.0, 36000.0),
      rotary('B', Mount::Head, Vec3::UnitY(), Vec3(0.0, 0.0, 150.0), -110.0, 110.0, 180.0, 1800.0,
             36000.0),
      100.0);
}

Machine head_table() {
  return machine(
      "bc-head-table",
      "B head + C table: B about +Y in the head, pivot 120 mm above the gauge point, tool "
      "length 80 mm; C rotary table about +Z through the WCS origin",
      small_vmc_linear(800.0, 600.0, -500.0, 500.0),
      rotary('B', Mount::Head, Vec3::UnitY(), Vec3(0.0, 0.0, 120.0), -100.0, 100.0, 180.0, 1800.0,
             36000.0),
      rotary('C', Mount::Table, Vec3::UnitZ(), Vec3::Zero(), -k_inf, k_inf, 360.0, 3600.0, 72000.0),
      80.0);
}

}  // namespace

std::vector<Machine> builtin_machines() {
  return {paper(), linuxcnc_trt(false), linuxcnc_trt(true), ac_table(), bc_head(), head_table()};
}

Result<Machine> builtin_machine(const std::string& name) {
  std::string known;
  for (Machine& m : builtin_machines()) {
    if (m.name == name) return m;
    known += (known.empty() ? "" : ", ") + m.name;
  }
  return fail(ErrorCode::InvalidArgument, "unknown machine '" + name + "'; built-in: " + known);
}

}  // namespace rotsync::kinematics
