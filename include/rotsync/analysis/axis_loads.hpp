#pragma once
/// \file axis_loads.hpp
/// Axis loads of a simulation: per axis the peak velocity, acceleration and jerk of the
/// commanded positions, from backward finite differences of the cycle samples
///   v_k = (q_k − q_{k−1})/Δt,  a_k = (v_k − v_{k−1})/Δt,  j_k = (a_k − a_{k−1})/Δt,
/// compared with the machine's limits (0 = not limited), and the travel used. For the WCS
/// scheme, whose axis motion the filters do not limit, `feed_within_limits` finds the feed
/// scale that keeps every axis within its dynamic limits and its cycle-time cost.

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync::analysis {

/// Peak of one derivative: value (mm/s^n or rad/s^n, absolute) and time (s) of the cycle
/// whose difference ended there.
struct Peak {
  double value = 0.0;
  double t_s = 0.0;
  int line = 0;  ///< NC line of the path segment nearest to the tool then (0 if none)
};

/// Loads of one axis. Rotary values are in rad, rad/s, ...; linear in mm, mm/s, ...
struct AxisLoad {
  std::string name;  ///< "X", ..., "C"
  bool rotary = false;
  Peak velocity, accel, jerk;
  double min_pos = 0.0, max_pos = 0.0;     ///< travel used
  int min_pos_line = 0, max_pos_line = 0;  ///< NC lines where min_pos and max_pos occur
  double limit_velocity = 0.0, limit_accel = 0.0, limit_jerk = 0.0;  ///< 0 = not limited
  bool velocity_exceeded = false, accel_exceeded = false, jerk_exceeded = false;
  bool travel_exceeded = false;
  /// Largest ratio peak/limit over the limited derivatives (0 if none is limited).
  [[nodiscard]] double worst_ratio() const;
};

/// One exceedance of a limit: within one NC block (and one kind of move), the peak of a
/// derivative (or the position) of one axis beyond the machine's limit.
struct LimitExceedance {
  std::size_t axis = 0;  ///< 0..4 (X, Y, Z, R1, R2)
  enum class Quantity { Velocity, Accel, Jerk, Travel } quantity = Quantity::Velocity;
  double value = 0.0;  ///< peak |derivative| (mm/s^n or rad/s^n), or the position (mm, rad)
  double limit = 0.0;  ///< the limit exceeded (travel: the bound crossed)
  double t_s = 0.0;    ///< time of the peak
  int line = 0;        ///< NC line of the block being run (Sample::ref_line; 0 if none)
  bool rapid = false;  ///< during a rapid move (Sample::rapid)
};

/// Loads of all five axes.
struct AxisLoads {
  std::array<AxisLoad, 5> axis{};
  double cycle_s = 0.001;
  /// One line per exceeded limit, e.g. "C velocity 812.3 deg/s > limit 360 deg/s at t = 1.234 s".
  std::vector<std::string> violations;
  /// Every exceedance, in time order of its first cycle: the exceedances of one limit on one
  /// NC line (and kind of move), with no other line's exceedance of that limit between, are
  /// one entry with their peak.
  std::vector<LimitExceedance> exceedances;
  /// Samples whose commands or time were not finite (not folded into the peaks).
  std::size_t nonfinite_samples = 0;
  /// True if a dynamic limit is exceeded, or if any sample was not finite.
  [[nodiscard]] bool dynamic_exceeded() const;
};

/// Streaming accumulator (constant memory): feed it every Sample's commands, then `finish`.
/// Samples are kept in blocks of `k_block` and processed a block at a time (the five axes'
/// differences as array loops, the peaks from each block's extremes); the result is the
/// same, bit for bit, as processing them one by one.
class AxisLoadAccumulator {
 public:
  AxisLoadAccumulator(const kinematics::Machine& m, double cycle_s);
  /// The peaks name the line nearest to the tool (Sample::line), the exceedances the block
  /// being run (Sample::ref_line).
  void add(const Sample& s) { add(s.t_s, s.cmd, s.line, s.rapid, s.ref_line); }
  /// `add` of each sample of a block.
  void add_block(std::span<const Sample> block) {
    for (const Sample& s : block) add(s);
  }
  /// `add` of each cycle of a block of columns (copied as arrays into the pending block).
  void add_columns(const SampleColumns& c);
  void add(double t_s, const Axes5& cmd, int line = 0, bool rapid = false, int block_line = -1) {
    Pending& p = pending_;
    const std::size_t k = p.n;
    p.t[k] = t_s;
    for (std::size_t i = 0; i < 5; ++i) p.q[i][k] = cmd[i];
    p.line[k] = line;
    p.block_line[k] = block_line < 0 ? line : block_line;
    p.rapid[k] = rapid;
    if (++p.n == k_block) flush();
  }
  [[nodiscard]] AxisLoads finish() const;

  static constexpr std::size_t k_block = 256;

 private:
  AxisLoads loads_;
  std::array<double, 5> q_{}, v_{}, a_{};
  std::size_t n_ = 0;
  double first_nonfinite_t_s_ = 0.0;
  std::array<std::pair<double, double>, 2> rot_travel_{};
  std::array<std::pair<double, double>, 3> lin_travel_{};
  /// Per axis and quantity, the index in `loads_.exceedances` of its latest entry (or none).
  std::array<std::array<std::size_t, 4>, 5> last_{};
  /// Per axis: the travel (lo, hi), the positions beyond it with the slack, and the
  /// |derivative| above which a limit counts as exceeded (infinity if not limited).
  struct Thresholds {
    double lo = 0.0, hi = 0.0, below = 0.0, above = 0.0;
    double velocity = 0.0, accel = 0.0, jerk = 0.0;
  };
  std::array<Thresholds, 5> thresholds_{};
  double inv_cycle_ = 1000.0;
  /// Samples added but not yet processed (structure of arrays).
  struct Pending {
    std::size_t n = 0;
    std::array<double, k_block> t{};
    std::array<std::array<double, k_block>, 5> q{};
    std::array<int, k_block> line{}, block_line{};
    std::array<bool, k_block> rapid{};
  };
  Pending pending_;
  /// A block of samples as arrays: the pending ones, or a whole block of columns.
  struct BlockView {
    std::size_t n = 0;
    const double* t = nullptr;
    std::array<const double*, 5> q{};
    const int *line = nullptr, *block_line = nullptr;
    const bool* rapid = nullptr;
    bool finite = false;  ///< every t and q known to be finite
  };
  [[nodiscard]] BlockView pending_view() const;
  /// Process the pending samples (then none are pending).
  void flush();
  /// Process a block: as a block where that is exact, else one by one.
  void flush(const BlockView& v);
  /// The block at once, when velocity, acceleration and jerk are all defined at its start,
  /// every value is finite and no limit is exceeded in it; false (nothing changed)
  /// otherwise.
  bool flush_block(const BlockView& v);
  void add_one(double t_s, const Axes5& cmd, int line, bool rapid, int block_line);
  void exceed(std::size_t axis, LimitExceedance::Quantity q, double value, double limit, double t_s,
              int line, bool rapid);
  /// `add_one` once velocity, acceleration and jerk are all defined (the fourth sample on).
  void add_steady(double t_s, const Axes5& cmd, int line, bool rapid, int block_line);
};

/// Result of the feed search for the WCS scheme.
struct FeedLimit {
  bool within_at_programmed = false;  ///< the programmed feed already keeps every limit
  std::optional<double> scale;        ///< largest feed scale found within every limit (<= 1)
  double motion_time_s = 0.0;         ///< motion time at the programmed feed
  std::optional<double> limited_motion_time_s;  ///< motion time at `scale`
  std::optional<double> extra_time_s;           ///< limited − programmed
  /// When not within even at k_min: k_min / (largest peak/limit at k_min), an estimate
  /// (not simulated) from the linear scaling of the peaks below k_min, which holds when
  /// they come from kinks of the path in joint space (peak ∝ k).
  std::optional<double> estimated_scale;
  int simulations = 0;  ///< runs the search took
  std::string note;     ///< why `scale` is missing, if it is
};

/// Largest uniform feed scale k in [k_min, 1] (all segment feeds × k) at which the commands
/// of `sim` stay within every dynamic limit of the machine. Starts at the scale implied by
/// geometric scaling of the peaks at k = 1 (velocity ∝ k, acceleration ∝ k², jerk ∝ k³:
/// an upper estimate, since the filter parts of acceleration and jerk scale only ∝ k),
/// steps down by 0.7 until within, then bisects to 0.5 % of k. When even that estimate is
/// below k_min nothing is simulated and `estimated_scale` = 1/(largest peak/limit at k = 1).
/// `path_at` builds the path for a scale (so that test pieces can refine blocks at lower feeds).
/// \return errors of the simulations (e.g. LimitExceeded from IK).
[[nodiscard]] Result<FeedLimit> feed_within_limits(
    const std::function<Result<Path>(double scale)>& path_at, const kinematics::Machine& m,
    const SimConfig& sim, const AxisLoads& at_programmed, double motion_time_s,
    double k_min = 0.01);

/// Loads of one simulation run (helper for tests and commands).
[[nodiscard]] Result<AxisLoads> simulate_loads(const Path& path, const kinematics::Machine& m,
                                               const SimConfig& sim, SimStats* stats = nullptr);

}  // namespace rotsync::analysis
