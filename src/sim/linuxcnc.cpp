#include "rotsync/sim/linuxcnc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "rotsync/interp/linuxcnc_planner.hpp"
#include "rotsync/kinematics/prepared.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/smoothing/linuxcnc_cubic.hpp"

namespace rotsync::sim {
namespace {

/// World indices (A=3, B=4, C=5) of the machine's two rotary axes.
Result<std::array<std::size_t, 2>> rotary_world_index(const kinematics::Machine& m,
                                                      const nc::LinuxcncConfig& cfg) {
  std::array<std::size_t, 2> out{};
  for (std::size_t k = 0; k < 2; ++k) {
    const char n = m.rotary[k].name;
    if (n < 'A' || n > 'C') {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("machine '{}': rotary axis '{}'", m.name, n));
    }
    out[k] = static_cast<std::size_t>(3 + (n - 'A'));
    if (!cfg.axis[out[k]].present) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("machine '{}' has a {} axis, which [TRAJ]COORDINATES of {} lacks",
                              m.name, n, cfg.file));
    }
  }
  return out;
}

/// Joints of world positions: X Y Z, then the machine's rotary axes (mm, deg), a block of
/// cycles at a time (the block kinematics of kinematics/prepared.hpp, the same arithmetic as
/// one point at a time).
class Kinematics {
 public:
  static Result<Kinematics> create(const nc::LinuxcncConfig& cfg,
                                   const std::optional<kinematics::Machine>& machine, bool tcp) {
    Kinematics k;
    k.identity_ = !tcp;  // the program's kinematics (LinuxcncProgram::tcp)
    k.machine_ = machine ? *machine : nc::linuxcnc_machine(cfg);
    auto idx = rotary_world_index(k.machine_, cfg);
    if (!idx) return Unexpected{idx.error()};
    k.rot_ = *idx;
    k.set_tool(0.0);
    return k;
  }

  void set_tool(double offset_mm) {
    if (prepared_ && offset_mm == tool_) return;
    tool_ = offset_mm;
    machine_.tool_length_mm = offset_mm;
    prepared_.emplace(machine_);
  }
  [[nodiscard]] double tool() const noexcept { return tool_; }

  /// Joints of the world points w[0..n): `x`, `y`, `z` and `r` (the rotary joints) out.
  void inverse(const std::array<double, 6>* w, std::size_t n, double* x, double* y, double* z,
               std::array<double*, 2> r) {
    for (std::size_t i = 0; i < n; ++i) {
      // The planner's point includes the tool length offset in Z; the machine's tip does not.
      x[i] = w[i][0], y[i] = w[i][1], z[i] = identity_ ? w[i][2] : w[i][2] - tool_;
      for (std::size_t k = 0; k < 2; ++k) r[k][i] = w[i][rot_[k]];
    }
    if (identity_) return;
    std::array<std::array<double, k_block>, 2> rad;
    for (std::size_t k = 0; k < 2; ++k) {
      for (std::size_t i = 0; i < n; ++i) rad[k][i] = deg_to_rad(r[k][i]);
    }
    // Vectorised (libmvec, within 4 ulp of sincos: joints within 1e-13 mm of it)...
    kinematics::axis_trig(rad[0].data(), rad[1].data(), n, c_[0].data(), s_[0].data(), c_[1].data(),
                          s_[1].data());
    // ... and an angle held from the cycle before keeps that cycle's cos and sin: SIMD lanes
    // and the scalar tail may round one angle differently, and a held axis must give joints
    // that do not change (the motion time counts the cycles in which they do).
    for (std::size_t k = 0; k < 2; ++k) {
      for (std::size_t i = 0; i < n; ++i) {
        if (r[k][i] == last_deg_[k]) {
          c_[k][i] = last_c_[k], s_[k][i] = last_s_[k];
        } else {
          last_deg_[k] = r[k][i], last_c_[k] = c_[k][i], last_s_[k] = s_[k][i];
        }
      }
    }
    prepared_->linear_for({x, y, z}, {{c_[0].data(), c_[1].data()}, {s_[0].data(), s_[1].data()}},
                          n);
  }

  [[nodiscard]] std::array<double, 6> forward(const std::array<double, 5>& j) const {
    std::array<double, 6> w{};
    w[rot_[0]] = j[3];
    w[rot_[1]] = j[4];
    if (identity_) {
      w[0] = j[0], w[1] = j[1], w[2] = j[2];
      return w;
    }
    const Vec3 tip = prepared_->forward_tip(
        Vec3(j[0], j[1], j[2]), kinematics::axis_trig(deg_to_rad(j[3]), deg_to_rad(j[4])));
    w[0] = tip.x(), w[1] = tip.y(), w[2] = tip.z() + tool_;
    return w;
  }

  static constexpr std::size_t k_block = 256;

 private:
  bool identity_ = false;
  kinematics::Machine machine_;
  std::array<std::size_t, 2> rot_{};
  double tool_ = 0.0;
  std::optional<kinematics::PreparedMachine> prepared_;
  /// The last angle seen per rotary axis (none yet: NaN) and its cos and sin.
  std::array<double, 2> last_deg_{std::nan(""), std::nan("")}, last_c_{1.0, 1.0}, last_s_{};
  std::array<std::array<double, k_block>, 2> c_{}, s_{};
};

/// The number of leading cycles of a block whose five joints are all finite.
std::size_t finite_prefix(const std::array<double*, 5>& q, std::size_t n) {
  double zero = 0.0;  // x - x is 0 for a finite x, NaN otherwise: a loop GCC vectorises
  for (std::size_t j = 0; j < 5; ++j) {
    for (std::size_t i = 0; i < n; ++i) zero += q[j][i] - q[j][i];
  }
  if (zero == 0.0) return n;
  std::size_t i = 0;
  while (i < n &&
         std::all_of(q.begin(), q.end(), [&](const auto& r) { return std::isfinite(r[i]); }))
    ++i;
  return i;
}

/// The first i in [0, n) at which x[i] differs from the value before it (x[-1] = `prev`), or n:
/// eight at a time, then one at a time in the eight that hold it.
std::size_t first_difference(const double* x, double prev, std::size_t n) {
  if (n == 0 || x[0] != prev) return 0;
  std::size_t a = 1;
  for (; a + 8 <= n; a += 8) {
    bool any = false;
    for (std::size_t k = 0; k < 8; ++k) any |= x[a + k] != x[a + k - 1];
    if (any) break;
  }
  while (a < n && x[a] == x[a - 1]) ++a;
  return a;
}

}  // namespace

Result<std::array<double, 6>> linuxcnc_home_world(const nc::LinuxcncConfig& cfg,
                                                  const std::optional<kinematics::Machine>& machine,
                                                  bool tcp) {
  auto k = Kinematics::create(cfg, machine, tcp);
  if (!k) return Unexpected{k.error()};
  return k->forward(cfg.joint_home);
}

Result<LinuxcncRunResult> simulate_linuxcnc(const nc::LinuxcncProgram& program,
                                            const nc::LinuxcncConfig& cfg,
                                            const std::optional<kinematics::Machine>& machine,
                                            const std::function<void(const LinuxcncSample&)>& sink,
                                            std::size_t settle_cycles, double max_cycles) {
  if (!(max_cycles >= 1.0 && max_cycles <= k_max_cycles)) {
    return fail_field(ErrorCode::InvalidArgument, "max_cycles",
                      fmt::format("max_cycles must be in [1, 1e12] (got {})", max_cycles));
  }
  auto kin = Kinematics::create(cfg, machine, program.tcp);
  if (!kin) return Unexpected{kin.error()};
  auto planner = interp::LinuxcncPlanner::create(program, cfg);
  if (!planner) return Unexpected{planner.error()};
  const double bound = planner->cycle_bound() + static_cast<double>(settle_cycles) + 5.0;
  if (!(bound <= max_cycles)) {
    return fail_field(
        ErrorCode::InvalidArgument, "max_cycles",
        fmt::format("the program needs up to {:.3g} cycles ({:.6g} s at a {:g} s "
                    "servo period), more than max_cycles {:.3g}: check the feeds "
                    "and dwells, or raise the limit",
                    bound, bound * cfg.servo_period_s, cfg.servo_period_s, max_cycles));
  }
  // The last cycle the planner may start: cycle > bound for an integer cycle and a bound in
  // [0, 1e12].
  const auto last_cycle = static_cast<std::size_t>(bound);
  LinuxcncRunResult res;
  res.segments = planner->segment_count();
  res.warnings = cfg.warnings;
  res.warnings.insert(res.warnings.end(), program.warnings.begin(), program.warnings.end());
  for (nc::Diagnostic d : planner->warnings()) {
    d.where.file = program.file;
    res.warnings.push_back(std::move(d));
  }
  std::array<smoothing::LinuxcncCubic, 5> cubic;
  LinuxcncSample s;
  s.world = program.start;
  {
    double j[5];
    kin->inverse(&s.world, 1, &j[0], &j[1], &j[2], {&j[3], &j[4]});
    for (std::size_t k = 0; k < 5; ++k) s.coarse[k] = j[k];
  }
  s.joint = s.coarse;
  for (std::size_t j = 0; j < 5; ++j) cubic[j].reset(s.coarse[j]);
  std::array<double, 5> last = s.joint;
  std::optional<std::size_t> first_change;
  std::size_t last_change = 0;
  s.cycle = 0;  // at rest
  s.t_s = 0.0;
  if (sink) sink(s);
  res.cycles = 1;
  // The planner runs a block of cycles (one tool offset), then the kinematics and the cubic
  // stage run over the block, joint by joint.
  constexpr std::size_t k_block = Kinematics::k_block;
  std::array<std::array<double, 6>, k_block> world;
  std::array<double, k_block> vel;
  std::array<int, k_block> lines;
  // Per joint: three slots for the cubic stage's queue, then the block's coarse positions.
  std::array<std::array<double, k_block + 3>, 5> queue;
  std::array<double*, 5> coarse{};
  for (std::size_t j = 0; j < 5; ++j) coarse[j] = queue[j].data() + 3;
  std::array<std::array<double, k_block>, 5> joint;
  std::size_t cycle = 0;
  double cycle_d = 0.0;
  std::size_t rest = 0;
  interp::LinuxcncCycle c;
  bool pending = false;  // `c` is a planned cycle for the next block (another tool offset)
  int line = 0;          // motion.program-line shows the segment of the previous cycle
  while (rest < settle_cycles + 3 || pending) {  // the cubic stage settles 3 cycles after
    std::size_t n = 0;                           // the planner
    bool overrun = false;
    while (n < k_block && (pending || rest < settle_cycles + 3)) {
      if (!pending) {
        if (cycle + n > last_cycle) {
          overrun = true;
          break;
        }
        if (!planner->step(c)) ++rest;
      }
      const double tool = cfg.kins_tool_offset ? c.tool_offset_mm : 0.0;
      if (n == 0) {
        kin->set_tool(tool);
      } else if (tool != kin->tool()) {
        pending = true;
        break;
      }
      pending = false;
      world[n] = c.world;
      vel[n] = c.vel;
      lines[n] = line;
      line = c.line;
      ++n;
      // The cycles of plain cruise that follow, at once (the same segment: the same tool),
      // within the block and the bound.
      const std::size_t room =
          std::min(k_block - n, last_cycle + 1 - std::min(last_cycle + 1, cycle + n));
      int cruise_line = 0;
      const std::size_t k = planner->cruise(room, &world[n], &vel[n], cruise_line);
      for (std::size_t i = 0; i < k; ++i) lines[n + i] = line, line = cruise_line;
      n += k;
    }
    kin->inverse(world.data(), n, coarse[0], coarse[1], coarse[2], {coarse[3], coarse[4]});
    const std::size_t good = finite_prefix(coarse, n);
    for (std::size_t j = 0; j < 5; ++j) cubic[j].push(queue[j].data(), joint[j].data(), good);
    for (std::size_t j = 0; j < 5; ++j) {  // the first and the last cycle a joint changes in
      const std::size_t a = first_difference(joint[j].data(), last[j], good);
      if (a == good) continue;
      std::size_t b = good;
      while (joint[j][b - 1] == (b == 1 ? last[j] : joint[j][b - 2])) --b;
      if (!first_change || cycle + 1 + a < *first_change) first_change = cycle + 1 + a;
      last_change = std::max(last_change, cycle + b);
    }
    for (std::size_t j = 0; j < 5; ++j) {
      if (good > 0) last[j] = joint[j][good - 1];
    }
    for (std::size_t i = 0; sink && i < good; ++i) {
      s.cycle = cycle + 1 + i;
      s.t_s = (cycle_d + static_cast<double>(i + 1)) * cfg.servo_period_s;
      for (std::size_t j = 0; j < 5; ++j) s.coarse[j] = coarse[j][i], s.joint[j] = joint[j][i];
      s.world = world[i];
      s.vel = vel[i];
      s.line = lines[i];
      sink(s);
    }
    cycle += good;
    cycle_d += static_cast<double>(good);  // exact: cycles stay below 2^53 (max_cycles)
    for (std::size_t i = 0; i < good; ++i) res.peak_vel = std::max(res.peak_vel, vel[i]);
    res.cycles += good;
    if (good < n) {
      std::size_t j = 0;
      while (std::isfinite(coarse[j][good])) ++j;
      return fail(
          ErrorCode::NotFinite,
          fmt::format("inverse kinematics gave a non-finite joint {} at cycle {}", j, cycle + 1));
    }
    if (overrun) {
      return fail(
          ErrorCode::NotFinite,
          fmt::format("the planner ran past its bound of {:.3g} cycles (a rotsync bug)", bound));
    }
  }
  if (first_change) {
    res.motion_time_s = static_cast<double>(last_change - *first_change + 1) * cfg.servo_period_s;
  }
  return res;
}

}  // namespace rotsync::sim
