#pragma once
/// \file paper_figures.hpp
/// The data of the figures a reader of the paper expects beside the contour error, for the
/// PNG/SVG figures (plots.hpp) and the HTML report (html.hpp) alike:
/// - the path speed against time: the reference Ṡ (the programmed feed, step-shaped, Eq. 15)
///   and the speed of the commanded tool tip, which is the filtered Ṡ* of the WCS scheme
///   (Figs. 7, 13) and shows what per-axis smoothing does to the tip (MCS scheme);
/// - the kernel of the filter chain and its step response (Figs. 7, 9, 13);
/// - the window of the singularity test's transition, for a zoom of the axes (Fig. 16).
/// No I/O: time series come in as a Table (read_series).

#include <array>
#include <optional>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/smoothing/filter.hpp"

namespace rotsync::report {

/// The impulse response of a chain (smoothing::kernel) per unit time and the chain's
/// response to a unit step, at the chain's cycle.
struct FilterResponse {
  std::vector<double> t_s;           ///< k·Δt, k = 0 … kernel length
  std::vector<double> kernel_per_s;  ///< h_k / Δt, 1/s (its integral over t is 1)
  std::vector<double> step;          ///< output of the streaming chain for a unit step at t = 0
};

/// The response of a validated chain (ConstAccel stages resolved). InvalidArgument for a
/// chain `smoothing::validate` refuses, or a kernel longer than 1e6 cycles.
[[nodiscard]] Result<FilterResponse> filter_response(const smoothing::FilterConfig& cfg);

/// Path speeds of a time series, mm/min, by central differences over t_s.
struct PathSpeed {
  std::vector<double> t_s;
  std::vector<double> reference_mm_min;  ///< Ṡ = d s_ref / dt: the programmed feed profile
  std::vector<double> tip_mm_min;        ///< |d tip / dt| of the commanded tool tip (WCS)
};

/// From the columns t_s, s_ref_mm and tip_x/y/z_mm. Parse error naming a missing column.
[[nodiscard]] Result<PathSpeed> path_speed(const Table& series);

/// [t0, t1] around the motion of the rotary axes (the singularity test's transition, Fig.
/// 16): the times where a rotary command (columns *_cmd_deg) moves faster than 1 % of its
/// peak speed, widened by half that width on each side and clipped to the series. Empty if
/// no rotary axis moves.
[[nodiscard]] std::optional<std::array<double, 2>> transition_window(const Table& series);

}  // namespace rotsync::report
