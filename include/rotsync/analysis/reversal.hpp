#pragma once
/// \file reversal.hpp
/// Results of the reversal test: plateaus of the contour error either side of the reversal,
/// the step between them, and their closed-form prediction.
///
/// Closed form (docs/math/reversal-closed-form.md). In the steady parts, with the reference
/// linear in time (feed F, rotary rate ω) and a filter kernel h of mean delay μ that is
/// symmetric about μ, the contour error along n is constant:
///   ΔwX = X0·(φ(ω) − 1) − F·φ'(ω),   φ(ω) = Σ_k h_k cos(ω(τ_k − μ)),
/// φ the characteristic function of the centred kernel (a product over the stages of a
/// chain). ω > 0 before the reversal and −ω after it (φ' is odd), so
///   plateau_before/after = X0(φ(ω) − 1) ∓ F φ'(ω),   step = after − before = 2 F φ'(ω).
/// For small ω: φ ≈ 1 − σ²ω²/2, so ΔwX ≈ σ²ω(±F − X0 ω/2) and |step| ≈ 2 F σ² ω, with σ²
/// the kernel variance (Σ T_i²/12 for continuous moving averages).

#include <array>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/sim/simulation.hpp"
#include "rotsync/smoothing/filter.hpp"
#include "rotsync/testpiece/reversal.hpp"

namespace rotsync::analysis {

/// Predicted plateaus and step, mm.
struct ReversalPrediction {
  double plateau_before_mm = 0.0;
  double plateau_after_mm = 0.0;
  double step_mm = 0.0;
};

/// Closed form for a chain sampled at its cycle (exact for the simulation), φ computed from
/// each stage's centred kernel. Valid for symmetric kernels (smoothing::is_symmetric):
/// moving averages, bell and resolved constant-acceleration stages.
/// `omega_rad_s` is the signed rate of the rotation sense that moves the table point along
/// the feed (see `reversal_sense`), F in mm/s.
[[nodiscard]] ReversalPrediction predict_reversal(double feed_mm_s, double omega_rad_s,
                                                  double offset_mm,
                                                  const smoothing::FilterConfig& filter);

/// Same, for continuous-time moving averages (φ_i = sinc(ωT_i/2)); differs from the
/// sampled form by O((ωΔt)²) relative.
[[nodiscard]] ReversalPrediction predict_reversal_continuous(double feed_mm_s, double omega_rad_s,
                                                             double offset_mm,
                                                             const std::vector<double>& t_s);

/// Small-ω form from the kernel variance σ² (s²): ΔwX ≈ σ²ω(±F − X0 ω/2).
[[nodiscard]] ReversalPrediction predict_reversal_moments(double feed_mm_s, double omega_rad_s,
                                                          double offset_mm, double variance_s2);

/// The paper's Eq. 14 at time t (s), for T1, T2: (1 − G11 G21) X0 + G12 G22 F (t − T1 − T2)
/// sin(ω(T1 + T2)/2). Kept to document where it goes wrong; not used for predictions.
[[nodiscard]] double paper_eq14(double feed_mm_s, double omega_rad_s, double offset_mm, double t1_s,
                                double t2_s, double t_s);

/// +1 or −1: the sign that turns the test's |ω| into the `omega_rad_s` of the prediction,
/// for a table-mounted reversing axis normal to the path plane, wherever it lies (the test's
/// line is placed relative to the axis, testpiece::reversal_line_origin). std::nullopt when
/// the machine's axis does not meet those conditions (no closed form; see
/// `reversal_geometry_note` for why).
[[nodiscard]] std::optional<double> reversal_sense(const testpiece::ReversalConfig& cfg,
                                                   const kinematics::Machine& m);

/// Why the closed form does not apply to the machine's reversing axis ("" when it does).
[[nodiscard]] std::string reversal_geometry_note(const testpiece::ReversalConfig& cfg,
                                                 const kinematics::Machine& m);

/// Measured summary of one reversal run.
struct ReversalSummary {
  double omega_rad_s = 0.0;  ///< |ω| of the reversing axis
  double max_abs_error_mm = 0.0;
  double max_abs_error_t_s = 0.0;
  std::optional<double> plateau_before_mm;  ///< mean over the steady window before the reversal
  std::optional<double> plateau_after_mm;
  std::optional<double> step_mm;          ///< after − before
  double plateau_before_spread_mm = 0.0;  ///< max − min within the window
  double plateau_after_spread_mm = 0.0;
  /// Least-squares slope of the contour error along the path in each window, mm per mm of
  /// travel (de/dt / F), and its standard error from the residual scatter. A kernel symmetric
  /// about its mean gives 0; a first-order lag τ gives ±(ωτ)³/3 (identify.hpp). Set with the
  /// plateaus (windows of at least 3 samples).
  std::optional<double> plateau_before_tilt;
  std::optional<double> plateau_after_tilt;
  double plateau_before_tilt_u = 0.0;
  double plateau_after_tilt_u = 0.0;
  std::string plateau_note;  ///< why a plateau is missing, if it is
  std::optional<ReversalPrediction> predicted;
  std::string prediction_note;  ///< why `predicted` is missing, if it is
  // With a servo (SimConfig::servo): the same for the actual axes' contour error. The
  // steady windows of the actual positions start half of `servo::settle_time_s` later
  // (transients decayed to e^{-7} ≈ 1e-3).
  std::optional<double> max_abs_error_act_mm;
  std::optional<double> plateau_before_act_mm;
  std::optional<double> plateau_after_act_mm;
  std::optional<double> step_act_mm;
  double motion_time_s = 0.0;             ///< duration of the reference motion (SimStats)
  std::optional<interp::PlanStats> plan;  ///< planned scheme: tolerances and deviations
};

/// Steady windows [lo, hi] (s) of the filtered output: from `span` after a change of the
/// reference law (start, reversal) to the next change (reversal, end).
struct ReversalWindows {
  double before_lo_s = 0.0, before_hi_s = 0.0, after_lo_s = 0.0, after_hi_s = 0.0;
};
[[nodiscard]] ReversalWindows reversal_windows(const testpiece::ReversalConfig& cfg,
                                               const smoothing::FilterConfig& filter);
/// Windows with acc/dec before interpolation (SimConfig::before) reaching the feed F: the
/// reference is F(t − t_a/2 − μ_j) in the cruise (t_a = F/A, μ_j the jerk filter's mean
/// delay), so the windows shift by t_a/2 + μ_j and start after t_a + span_j. std::nullopt if
/// the feed is not reached in each half.
[[nodiscard]] std::optional<ReversalWindows> reversal_windows_before(
    const testpiece::ReversalConfig& cfg, const smoothing::FilterConfig& filter,
    const interp::FeedProfileConfig& before, double cycle_s);

/// Streaming accumulator: feed it every Sample, then `finish`.
class ReversalAccumulator {
 public:
  /// `act_settle_s` >= 0 enables the actual-position windows (servo), which start that
  /// much later than the command windows; < 0 (default) disables them.
  ReversalAccumulator(const testpiece::ReversalConfig& cfg, const smoothing::FilterConfig& filter,
                      double act_settle_s = -1.0);
  /// Same with explicit command windows (e.g. acc/dec before interpolation).
  ReversalAccumulator(const testpiece::ReversalConfig& cfg, const ReversalWindows& windows,
                      double act_settle_s = -1.0);
  void add(const Sample& s);
  /// `add` of each sample of a block (in time order, as a SampleBlockSink's).
  void add_block(std::span<const Sample> block);
  /// `add_block` of a block of columns.
  void add_columns(const SampleColumns& c);
  [[nodiscard]] ReversalSummary finish(const SimStats& stats) const;

 private:
  /// One steady window: the sum, extremes and count of e, in sample order; and for the slope
  /// de/dt the means and centred sums of t and e of the samples taken so far, merged in
  /// chunks of k_chunk samples counted from the window's first (Chan, Golub and LeVeque's
  /// pairwise update; each chunk's own sums are two-pass): the same chunks, so the same
  /// bits, whether the samples come one at a time, in blocks or as columns.
  struct Window {
    static constexpr std::size_t k_chunk = 256;
    double lo, hi, sum = 0.0, min = 1e300, max = -1e300;
    std::size_t n = 0;  ///< samples taken (merged and pending)
    double mt = 0.0, me = 0.0, ctt = 0.0, cte = 0.0, cee = 0.0;  ///< of the merged samples
    std::size_t pending = 0;                                     ///< samples not yet merged
    std::array<double, k_chunk> pt{}, pe{};
    [[nodiscard]] bool inside(double t) const { return !(t < lo - 1e-9 || t > hi + 1e-9); }
    void add(double t, double e);
    /// `add` of samples i = 0..count-1 (t in time order; e null: zeros).
    void add_run(const double* t, const double* e, std::size_t count);
    /// The pending samples merged into the means and centred sums.
    void merge();
    /// de/dt and its standard error (n >= 3 and a time span), else nullopt.
    [[nodiscard]] std::optional<std::pair<double, double>> slope() const;
  };
  testpiece::ReversalConfig cfg_;
  Window before_, after_;
  bool with_act_ = false;
  Window before_act_{0, 0}, after_act_{0, 0};
};

}  // namespace rotsync::analysis

namespace rotsync::analysis {

/// One reversal run end to end: path, simulation (sink sees every cycle), summary and, where
/// the closed form applies, its prediction.
[[nodiscard]] Result<ReversalSummary> run_reversal(const testpiece::ReversalConfig& cfg,
                                                   const kinematics::Machine& machine,
                                                   const SimConfig& sim,
                                                   const SampleSink& sink = {});
/// `run_reversal` with the samples handed to `sink` a block at a time (Simulator::run_blocks).
[[nodiscard]] Result<ReversalSummary> run_reversal_blocks(const testpiece::ReversalConfig& cfg,
                                                          const kinematics::Machine& machine,
                                                          const SimConfig& sim,
                                                          const SampleBlockSink& sink);

/// `run_reversal` with each block handed to `columns` (SampleColumns), then to `samples`
/// if given (without it no Sample is built unless a servo runs).
[[nodiscard]] Result<ReversalSummary> run_reversal_columns(const testpiece::ReversalConfig& cfg,
                                                           const kinematics::Machine& machine,
                                                           const SimConfig& sim,
                                                           const SampleColumnsSink& columns,
                                                           const SampleBlockSink& samples = {});

/// How a reversal run is measured: its steady windows (shifted by acc/dec before
/// interpolation), the servo's settle before the actual-position windows (< 0: no servo),
/// and, when acc/dec before interpolation does not reach the feed, why no plateau or closed
/// form holds (empty otherwise). `sim` as it runs (resolved), `path` the test's path.
struct ReversalMeasure {
  ReversalWindows windows;
  double act_settle_s = -1.0;
  std::string before_note;
};
[[nodiscard]] Result<ReversalMeasure> reversal_measure(const testpiece::ReversalConfig& cfg,
                                                       const kinematics::Machine& machine,
                                                       const SimConfig& sim, const Path& path);

/// The summary of a reversal run measured with `acc` (made from `m`): plateaus, motion time,
/// plan and, where the closed form applies (one symmetric chain for every axis, the MCS
/// scheme; 0 along the path for WCS and planned), its prediction, else the reason.
[[nodiscard]] ReversalSummary finish_reversal(const ReversalAccumulator& acc, const SimStats& stats,
                                              const testpiece::ReversalConfig& cfg,
                                              const kinematics::Machine& machine,
                                              const SimConfig& sim, const ReversalMeasure& m);

/// The SimConfig of a reversal test: `sim` with the test's error direction set.
[[nodiscard]] SimConfig reversal_sim_config(const testpiece::ReversalConfig& cfg, SimConfig sim);

}  // namespace rotsync::analysis
