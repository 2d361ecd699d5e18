// rotsync compensate: a program rewritten so that the control's per-axis smoothing leaves no
// synchronisation error (docs/math/compensation.md).
#include "rotsync/run/compensate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "compensate_internal.hpp"
#include "rotsync/interp/interpolator.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/nc/writer.hpp"
#include "rotsync/servo/servo.hpp"
#include "rotsync/testpiece/markers.hpp"

namespace rotsync::run {

const char* to_string(CompensateTarget t) noexcept {
  return t == CompensateTarget::Wcs ? "wcs" : "planned";
}

namespace {

using detail::AxisSolver;
using detail::BlockGrid;
using detail::Trace;
using detail::Window;

/// A feed section: points a .. b of the original path, its timing in the original, target
/// and program timelines, its linear model and its block points.
struct Section {
  std::size_t a = 0, b = 0;
  double t0 = 0.0, duration = 0.0;               ///< original: leaves a, arrives at b
  double target_t0 = 0.0;                        ///< target timeline: leaves a
  double program_s = 0.0;                        ///< D: the program's blocks last this long
  BlockGrid grid;                                ///< program timeline
  std::vector<AxisSolver> solver;                ///< per axis (joint-space solve)
  std::optional<detail::ContourSolver> contour;  ///< the five axes together
  std::array<std::vector<double>, 5> z, zeff, p;
  std::array<std::vector<double>, 5> zj;  ///< the jerk's reference: z averaged over 5 cycles
  Axes5 start, end;
  detail::RotaryCurve rotary;  ///< the target's angles along the path
  bool corner_end = false;     ///< ends at a corner of the path (a standstill added there)
};

Result<void> validate_request(const CompensateRequest& r) {
  if (r.sim.scheme != smoothing::Scheme::Mcs) {
    return fail_field(ErrorCode::InvalidArgument, "scheme",
                      "the control to compensate must smooth per axis (the MCS scheme)");
  }
  const double dt = r.sim.filter.cycle_s;
  ROTSYNC_TRY(check_range(
      "block_s", r.block_s, dt, 1.0,
      fmt::format("block_s must be in [{:g}, 1] s (the cycle to 1 s; got {:g})", dt, r.block_s)));
  if (r.block_mm) {
    ROTSYNC_TRY(
        check_range("block_mm", *r.block_mm, 1e-3, 1e3,
                    fmt::format("block_mm must be in [0.001, 1000] mm (got {:g})", *r.block_mm)));
  }
  ROTSYNC_TRY(check_range("rotary_tolerance_rad", r.rotary_tolerance_rad, 0.0, k_pi,
                          "rotary_tolerance_rad must be in [0, pi] rad (0 to 180 deg)"));
  ROTSYNC_TRY(
      check_range("decimals", r.decimals, 3, 9,
                  fmt::format("decimals must be an integer in [3, 9] (got {})", r.decimals)));
  ROTSYNC_TRY(check_range("model_uncertainty", r.model_uncertainty, 0.0, 0.5,
                          fmt::format("model_uncertainty must be in [0, 0.5] (0 to 50 %; got {:g})",
                                      r.model_uncertainty)));
  if (r.robust && r.model_uncertainty <= 0.0) {
    return fail_field(ErrorCode::InvalidArgument, "robust",
                      "a robust solve needs a model_uncertainty > 0");
  }
  ROTSYNC_TRY(
      check_range("max_iterations", r.max_iterations, 0, 100,
                  fmt::format("max_iterations must be in [0, 100] (got {})", r.max_iterations)));
  return check_range("regularisation", r.regularisation, 0.0, 1.0,
                     fmt::format("regularisation must be in [0, 1] (got {:g})", r.regularisation));
}

SourcePos where(const CompensateRequest& r, const Path& path, std::size_t i) {
  return SourcePos{r.program_name, path.points[i].source_line, 1};
}

/// The runs of feed segments between standstills (the start, rapids, exact stops, dwells at
/// least the filter's span, the end).
Result<std::vector<Section>> find_sections(const CompensateRequest& r, const Path& path,
                                           const interp::Interpolator& timing, double span_s,
                                           const std::vector<bool>& corner) {
  std::vector<Section> out;
  const std::size_t n = path.size();
  std::size_t i = 1;
  while (i < n) {
    if (path.points[i].motion != Motion::Feed) {
      ++i;
      continue;
    }
    std::size_t b = i;
    auto joins = [&](std::size_t k) {
      return k + 1 < n && path.points[k + 1].motion == Motion::Feed && !path.points[k].exact_stop;
    };
    while (joins(b) && path.points[b].dwell_s == 0.0) ++b;
    if (joins(b) && path.points[b].dwell_s < span_s) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("a dwell of {:g} s inside a cut is shorter than the filter's span "
                              "{:g} s: the cuts it separates would overlap in the filters (not "
                              "supported)",
                              path.points[b].dwell_s, span_s),
                  where(r, path, b));
    }
    Section s;
    s.a = i - 1, s.b = b;
    s.t0 = timing.depart_time(i - 1);
    s.duration = timing.arrive_time(b) - s.t0;
    s.corner_end = corner[b];
    out.push_back(std::move(s));
    i = b + 1;
  }
  return out;
}

/// The target's trace: the WCS scheme's (one chain for every axis, its time constants
/// ×stretch, no servo: the motion the output is to follow) or the planned scheme's.
Result<Trace> target_trace(const CompensateRequest& r, double stretch) {
  SimConfig t = r.sim;
  detail::scale_chain(t.filter, stretch);
  t.scheme =
      r.target == CompensateTarget::Wcs ? smoothing::Scheme::Wcs : smoothing::Scheme::Planned;
  t.axis_filter = {};
  t.servo.reset();
  t.extra_settle_s =
      r.sim.extra_settle_s + (r.sim.servo ? servo::settle_time_s(*r.sim.servo) : 0.0);
  auto tr = detail::simulate_trace(r.program.path, r.machine, t);
  if (!tr || r.target != CompensateTarget::Wcs) return tr;
  // s*: the reference path length through the WCS chain, as the simulation filters it.
  auto res = resolve_feed(t, max_feed_mm_s(r.program.path));
  if (!res) return Unexpected{res.error()};
  smoothing::FilterChain<1> chain(res->filter);
  chain.reset({0.0});
  tr->s_cmd = tr->s_ref;
  chain.step_block({tr->s_cmd.data()}, tr->s_cmd.size());
  return tr;
}

/// Where each section runs in the target: WCS, as in the original (the path length through
/// the chain: the program lasts as long as the original); planned, from the planner's path
/// length (the program ends the filter's span before the planned motion does).
Result<void> time_target(const CompensateRequest& r, const Path& path, const Trace& target,
                         double span_s, double target_span_s, std::vector<Section>& secs) {
  for (Section& s : secs) {
    if (r.target == CompensateTarget::Wcs) {
      s.target_t0 = s.t0;
      s.program_s = s.duration + target_span_s - span_s;
      continue;
    }
    const double sa = path.s_mm[s.a] + 1e-9, sb = path.s_mm[s.b] - 1e-9;
    std::size_t k0 = 0;
    while (k0 + 1 < target.s_ref.size() && target.s_ref[k0 + 1] <= sa) ++k0;
    std::size_t k1 = k0;
    while (k1 + 1 < target.s_ref.size() && target.s_ref[k1] < sb) ++k1;
    s.target_t0 = static_cast<double>(k0) * target.cycle_s;
    s.program_s = static_cast<double>(k1 - k0) * target.cycle_s - span_s;
    if (s.program_s <= target.cycle_s) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("the planned motion of this cut ({:g} s) is not longer than the "
                              "filter's span {:g} s: no program can reproduce it",
                              static_cast<double>(k1 - k0) * target.cycle_s, span_s),
                  where(r, path, s.a + 1));
    }
  }
  return {};
}

std::vector<Window> target_windows(const Path& path, const std::vector<Section>& secs,
                                   double tail_s) {
  std::vector<Window> w;
  for (const Section& s : secs) {
    w.push_back({s.target_t0, s.target_t0 + s.program_s + tail_s, path.s_mm[s.a], path.s_mm[s.b]});
  }
  return w;
}

/// The worst judged load ratio (`detail::judged_loads`) over the windows (the cuts: rapids
/// are the original's), and the loads of the window where it is.
std::pair<double, analysis::AxisLoads> window_loads(const kinematics::Machine& m, const Trace& tr,
                                                    const std::vector<Window>& windows) {
  std::pair<double, analysis::AxisLoads> worst{-1.0, {}};
  for (const Window& w : windows) {
    const auto k0 = static_cast<std::size_t>(std::max(0.0, std::floor(w.t0_s / tr.cycle_s)));
    const auto k1 = static_cast<std::size_t>(std::ceil(w.t1_s / tr.cycle_s)) + 1;
    analysis::AxisLoads l = detail::judged_loads(m, tr, k0, k1);
    const double ratio = detail::worst_load_ratio(l);
    if (ratio > worst.first) worst = {ratio, std::move(l)};
  }
  return worst;
}

/// The NC line where the largest load relative to its limit occurs.
int worst_line(const analysis::AxisLoads& l) {
  double worst = -1.0;
  int line = 0;
  for (const analysis::AxisLoad& a : l.axis) {
    const std::array<std::pair<const analysis::Peak*, double>, 3> d{
        {{&a.velocity, a.limit_velocity}, {&a.accel, a.limit_accel}, {&a.jerk, a.limit_jerk}}};
    for (const auto& [peak, limit] : d) {
      if (limit > 0.0 && peak->value / limit > worst)
        worst = peak->value / limit, line = peak->line;
    }
  }
  return line;
}

/// The WCS target's rotary blend: the shortest (doubling, then bisection) that keeps every
/// axis within 90 % of its limits (jerk included) where it changes the angles; refused where that
/// takes more than the tolerance. `width_mm` gets the blend's width.
Result<detail::Blend> blend_target(const CompensateRequest& r, const Trace& target,
                                   const std::vector<Window>& windows, CompensateReport& rep) {
  constexpr double k_margin = 0.9;
  rep.blend_mm = 0.0;
  rep.rotary_change_rad = 0.0;
  if (window_loads(r.machine, target, windows).first <= k_margin) {
    detail::Blend none;
    none.trace = target;
    none.curves.resize(windows.size());
    return none;
  }
  const Path& path = r.program.path;
  auto ratio = [&](const detail::Blend& b) {
    if (b.first > b.last) return window_loads(r.machine, b.trace, windows).first;
    return detail::worst_load_ratio(
        detail::judged_loads(r.machine, b.trace, b.first > 4 ? b.first - 4 : 0, b.last + 5), true);
  };
  double lo = 0.0, hi = 0.5;
  std::optional<detail::Blend> best;
  for (; hi <= 2.0 * path.length_mm(); hi *= 2.0) {
    detail::Blend b = detail::blend_rotary(target, r.machine, path, windows, hi);
    if (ratio(b) <= k_margin) {
      best = std::move(b);
      break;
    }
    lo = hi;
  }
  if (!best) {
    const analysis::AxisLoads l = window_loads(r.machine, target, windows).second;
    std::string what = "an axis limit";
    for (const std::string& v : l.violations) {
      if (v.find(" jerk ") == std::string::npos) {
        what = v;
        break;
      }
    }
    return fail(ErrorCode::InvalidArgument,
                fmt::format("the target exceeds {} and no rotary blend up to twice the path's "
                            "length brings every axis within its limits: lower the feed",
                            what),
                SourcePos{r.program_name, worst_line(l), 1});
  }
  for (int it = 0; it < 6; ++it) {
    const double mid = 0.5 * (lo + hi);
    detail::Blend b = detail::blend_rotary(target, r.machine, path, windows, mid);
    if (ratio(b) <= k_margin) {
      hi = mid;
      best = std::move(b);
    } else {
      lo = mid;
    }
  }
  rep.blend_mm = hi;
  rep.rotary_change_rad = best->change_rad;
  if (best->change_rad > r.rotary_tolerance_rad) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("keeping every axis within its limits takes a rotary blend over "
                            "{:.3f} mm of path that changes the angles by up to {:.4g} deg, "
                            "beyond the rotary tolerance {:.4g} deg: raise the tolerance or lower "
                            "the feed",
                            hi, rad_to_deg(best->change_rad), rad_to_deg(r.rotary_tolerance_rad)),
                SourcePos{r.program_name, worst_line(detail::loads_of(r.machine, target)), 1});
  }
  return std::move(*best);
}

/// Program timeline of the sections: the first leaves where the original's does; between
/// sections the original's standstills and rapids, unchanged.
void time_program(std::vector<Section>& secs, double cycle_s, double block_s,
                  const std::optional<double>& block_mm, const Path& path) {
  double t = secs.empty() ? 0.0 : secs.front().t0;
  for (std::size_t k = 0; k < secs.size(); ++k) {
    Section& s = secs[k];
    if (k > 0) t += s.t0 - (secs[k - 1].t0 + secs[k - 1].duration);
    std::size_t n = 0;
    if (block_mm) {
      n = static_cast<std::size_t>(std::ceil((path.s_mm[s.b] - path.s_mm[s.a]) / *block_mm - 1e-9));
    } else {
      n = static_cast<std::size_t>(std::ceil(s.program_s / block_s - 1e-9));
    }
    n = std::max<std::size_t>(n, 1);
    s.grid = BlockGrid{t, s.program_s / static_cast<double>(n), n, cycle_s};
    t += s.program_s;
  }
}

/// Kernels per axis over the models the solve uses.
Result<std::array<std::vector<std::vector<double>>, 5>> solve_kernels(
    const std::vector<detail::Model>& models, bool robust, double feed_mm_s) {
  std::array<std::vector<std::vector<double>>, 5> k;
  for (std::size_t m = 0; m < (robust ? models.size() : 1); ++m) {
    auto res = resolve_feed(models[m].sim, feed_mm_s);
    if (!res) return Unexpected{res.error()};
    for (std::size_t a = 0; a < 5; ++a) k[a].push_back(detail::axis_kernel(*res, a));
  }
  return k;
}

/// The linear model of every section and axis, and the target at its rows.
/// W at a target pose: Jᵀ(I − t tᵀ)J (the tip's motion off the path) + 10⁻² Jᵀt tᵀJ (along
/// it, so that the output does not drift) + (100 mm)² on the rotary axes (1e-5 rad counts as
/// 1 µm), J the tool tip's Jacobian (central differences), t the path's tangent there.
std::array<double, 25> contour_weight(const kinematics::Machine& m, const Path& path,
                                      const Axes5& q, std::size_t& hint) {
  constexpr double k_h = 1e-6, k_along = 1e-2, k_rot_mm = 100.0;
  Eigen::Matrix<double, 3, 5> jac;
  for (std::size_t a = 0; a < 5; ++a) {
    Axes5 lo = q, hi = q;
    lo.v[a] -= k_h;
    hi.v[a] += k_h;
    jac.col(static_cast<Eigen::Index>(a)) =
        (kinematics::forward_tip(m, hi) - kinematics::forward_tip(m, lo)) / (2.0 * k_h);
  }
  const ClosestPoint cp =
      closest_point(path, kinematics::forward_tip(m, q), 0.0, path.length_mm(), hint);
  Vec3 t = path.points[cp.segment].tip - path.points[cp.segment - 1].tip;
  t = t.norm() > 0.0 ? Vec3(t.normalized()) : Vec3::Zero();
  const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - (1.0 - k_along) * (t * t.transpose());
  Eigen::Matrix<double, 5, 5> w = jac.transpose() * proj * jac;
  w(3, 3) += k_rot_mm * k_rot_mm;
  w(4, 4) += k_rot_mm * k_rot_mm;
  std::array<double, 25> out{};
  for (Eigen::Index a = 0; a < 5; ++a) {
    for (Eigen::Index b = 0; b < 5; ++b) out[static_cast<std::size_t>(5 * a + b)] = w(a, b);
  }
  return out;
}

/// Weights of the axes' jerk residuals in the contour solve: a jerk off the target's by
/// `k_jerk_share` of the axis's limit (0.1 first) counts as 1 µm of contour error (0 for an axis
/// without a jerk limit). The residual is the third difference over the cycles, jerk·Δt³.
std::array<double, 5> jerk_weights(const kinematics::Machine& m, double cycle_s,
                                   double k_jerk_share) {
  constexpr double k_um = 1e-3;
  std::array<double, 5> mu{};
  for (std::size_t a = 0; a < 5; ++a) {
    const double limit = a < 3 ? m.linear[a].max_jerk_mm_s3 : m.rotary[a - 3].max_jerk_rad_s3;
    if (!(limit > 0.0)) continue;
    const double d3 = k_jerk_share * limit * cycle_s * cycle_s * cycle_s;
    // A rotary residual of 1e-5 rad weighs as 1 um (contour_weight): its unit is 100 mm.
    const double unit = a < 3 ? 1.0 : 100.0;
    mu[a] = std::pow(k_um / (d3 * unit), 2.0) * unit * unit;
  }
  return mu;
}

Result<void> prepare_sections(const CompensateRequest& r, std::vector<Section>& secs,
                              const Trace& target,
                              const std::array<std::vector<std::vector<double>>, 5>& kernels,
                              double regularisation, double jerk_share) {
  for (Section& s : secs) {
    s.start = target.at(s.target_t0 - target.cycle_s);
    s.end = target.out.back();
    s.end = target.at(s.target_t0 + s.program_s + 10.0 * target.cycle_s +
                      static_cast<double>(kernels[0].front().size()) * target.cycle_s);
    for (std::size_t a = 0; a < 5; ++a) {
      auto sol = AxisSolver::create(s.grid, kernels[a], regularisation);
      if (!sol) return Unexpected{sol.error()};
      const std::size_t rows = sol->rows(), k0 = s.grid.first_row();
      s.z[a].resize(rows);
      for (std::size_t i = 0; i < rows; ++i) {
        const double tau = static_cast<double>(k0 + i) * s.grid.cycle_s - s.grid.t0_s;
        s.z[a][i] = target.at(s.target_t0 + tau)[a];
      }
      s.zeff[a] = s.z[a];
      // The jerk to follow: the target's at the scale of a few cycles (without the one-cycle
      // spikes of a polyline's vertices, which no program follows; as `judged_loads`).
      s.zj[a].resize(rows);
      for (std::size_t i = 0; i < rows; ++i) {
        const std::size_t lo = i >= 2 ? i - 2 : 0, hi = std::min(i + 3, rows);
        double sum = 0.0;
        for (std::size_t k = lo; k < hi; ++k) sum += s.z[a][k];
        s.zj[a][i] = sum / static_cast<double>(hi - lo);
      }
      s.solver.push_back(std::move(*sol));
    }
    if (!r.contour_weighted) continue;
    std::vector<std::array<double, 25>> w(s.z[0].size());
    std::size_t hint = 1;
    for (std::size_t i = 0; i < w.size(); ++i) {
      Axes5 q;
      for (std::size_t a = 0; a < 5; ++a) q.v[a] = s.z[a][i];
      w[i] = contour_weight(r.machine, r.program.path, q, hint);
    }
    auto cs = detail::ContourSolver::create(s.grid, kernels, w, regularisation,
                                            jerk_weights(r.machine, s.grid.cycle_s, jerk_share));
    if (!cs) return Unexpected{cs.error()};
    s.contour.emplace(std::move(*cs));
  }
  return {};
}

double round_to(double v, int decimals) {
  const double f = std::pow(10.0, decimals);
  return std::round(v * f) / f;
}

/// The compensated path: the original's points outside the sections, each section's block
/// points (rounded as written) with the feed that makes each block last its duration. A
/// block that would move the tool tip less than ten units of the last decimal (the start of
/// a planned motion) joins the next one: its feed would be too coarse. `written` gets the
/// points written per section.
Result<std::vector<PathPoint>> build_points(const CompensateRequest& r,
                                            const std::vector<Section>& secs, double corner_stop_s,
                                            std::vector<std::size_t>& written) {
  const Path& path = r.program.path;
  const double unit = std::pow(10.0, -r.decimals);
  std::vector<PathPoint> pts;
  written.clear();
  std::size_t next = 0;  // next original point to copy
  for (const Section& s : secs) {
    for (; next <= s.a; ++next) pts.push_back(path.points[next]);
    const std::size_t before = pts.size();
    double pending_s = 0.0;
    for (std::size_t j = 1; j <= s.grid.blocks; ++j) {
      PathPoint q = path.points[s.b];
      if (j < s.grid.blocks) {
        Axes5 ax;
        for (std::size_t a = 0; a < 5; ++a) ax.v[a] = s.p[a][j];
        const Pose pose = kinematics::forward(r.machine, ax);
        for (Eigen::Index i = 0; i < 3; ++i) q.tip[i] = round_to(pose.tip[i], r.decimals);
        q.orientation = pose.orientation;
        q.rotary = std::array<double, 2>{deg_to_rad(round_to(rad_to_deg(ax[3]), r.decimals)),
                                         deg_to_rad(round_to(rad_to_deg(ax[4]), r.decimals))};
        q.exact_stop = false;
        q.dwell_s = 0.0;
      }
      const double len = (q.tip - pts.back().tip).norm();
      pending_s += s.grid.block_s;
      if (len < 10.0 * unit && j < s.grid.blocks) continue;
      if (len < unit) {
        return fail(ErrorCode::InvalidArgument,
                    "the last block of this cut would not move the tool tip (its feed is "
                    "undefined): use longer blocks",
                    where(r, path, s.b));
      }
      q.feed_mm_s = len / pending_s;
      pending_s = 0.0;
      q.motion = Motion::Feed;
      if (j == s.grid.blocks && s.corner_end) {  // the standstill at a corner: a dwell
        q.exact_stop = false;
        q.dwell_s = corner_stop_s;
      }
      pts.push_back(q);
    }
    written.push_back(pts.size() - before);
    next = s.b + 1;
  }
  for (; next < path.size(); ++next) pts.push_back(path.points[next]);
  return pts;
}

/// The header of the written program: the original's, without rotsync's test markers (the
/// written path is not the test's), and what was compensated.
std::vector<std::string> header(const CompensateRequest& r) {
  std::vector<std::string> c;
  for (const std::string& h : r.program.header_comments) {
    const std::array<std::string, 1> one{h};
    if (testpiece::find_reversal_marker(one) || testpiece::find_singularity_marker(one)) continue;
    // What the writer writes itself (a program rotsync wrote): not twice.
    const bool own = h.starts_with("ROTSYNC DIALECT=") || h.starts_with("MACHINE: ") ||
                     h.starts_with("TOOL: ") || h.starts_with("COORDINATES: ") ||
                     h.starts_with("coordinates: ");
    if (!own) c.push_back(h);
  }
  c.push_back(fmt::format("COMPENSATED BY ROTSYNC: TARGET {}, BLOCKS {:g} MS", to_string(r.target),
                          r.block_s * 1e3));
  return c;
}

/// One written program: its text, the path read back from it, and its run.
struct Written {
  std::string text;
  Path path;
  Trace trace;
  std::vector<Window> windows;
  detail::ContourError error;
  std::size_t motion_blocks = 0;
  std::vector<std::size_t> written;  ///< block points per section
};

Result<Written> write_and_run(const CompensateRequest& r, const std::vector<Section>& secs,
                              double exact_stop_s, double tail_s) {
  Written w;
  auto pts = build_points(r, secs, exact_stop_s, w.written);
  if (!pts) return Unexpected{pts.error()};
  auto built = make_path(std::move(*pts));
  if (!built) return Unexpected{built.error()};
  nc::WriteOptions wo;
  wo.machine = r.machine;
  wo.program_name = r.program_name;
  wo.comments = header(r);
  wo.decimals = r.decimals;
  auto text = nc::write_program(*built, r.program.dialect, wo);
  if (!text) return Unexpected{text.error()};
  w.text = std::move(*text);
  nc::ReadOptions ro = r.read;
  ro.dialect = r.program.dialect;
  ro.machine = r.machine;
  auto back = nc::read_program(w.text, r.program_name, ro);
  if (!back) return Unexpected{back.error()};
  w.path = std::move(back->path);
  w.motion_blocks = back->motion_blocks;
  if (w.path.size() != built->size()) {
    return fail(ErrorCode::NoSolution,
                fmt::format("the written program reads back as {} points, not {}", w.path.size(),
                            built->size()));
  }
  // The sections' windows in the written program's own timing.
  const double dt = r.sim.filter.cycle_s;
  const interp::Interpolator timing(w.path, {dt, 0.0, exact_stop_s});
  std::size_t idx = 0, orig = 0;
  for (std::size_t k = 0; k < secs.size(); ++k) {
    const Section& s = secs[k];
    idx += s.a - orig;  // points copied since the last section
    const double t0 = timing.depart_time(idx);
    w.windows.push_back(
        {t0, t0 + s.program_s + tail_s, r.program.path.s_mm[s.a], r.program.path.s_mm[s.b]});
    idx += w.written[k];
    orig = s.b;
  }
  auto tr = detail::simulate_trace(w.path, r.machine, r.sim);
  if (!tr) return Unexpected{tr.error()};
  w.trace = std::move(*tr);
  w.error = detail::contour_error(r.program.path, w.windows, w.trace);
  return w;
}

void solve_points(std::vector<Section>& secs) {
  for (Section& s : secs) {
    if (s.contour) {
      s.p = s.contour->solve(s.zeff, s.start.v, s.end.v, &s.zj);
      continue;
    }
    for (std::size_t a = 0; a < 5; ++a) s.p[a] = s.solver[a].solve(s.zeff[a], s.start[a], s.end[a]);
  }
}

/// zeff += Q(s_near) − y: the full model's output y of the written program at each
/// section's rows against the target's joints at the path point nearest to y's tool tip
/// (along the path the output may lead or lag: only the contour error and the angles count).
double correct_targets(const CompensateRequest& r, std::vector<Section>& secs, const Written& w) {
  double worst = 0.0;
  const Path& path = r.program.path;
  for (std::size_t k = 0; k < secs.size(); ++k) {
    Section& s = secs[k];
    // The rows of the written program: its section may start a little off the plan.
    const double shift = w.windows[k].t0_s - s.grid.t0_s;
    std::size_t hint = 1, hint_q = 1;
    const double s0 = path.s_mm[s.a], s1 = path.s_mm[s.b];
    for (std::size_t i = 0; i < s.z[0].size(); ++i) {
      const double t = static_cast<double>(s.grid.first_row() + i) * s.grid.cycle_s + shift;
      const Axes5 y = w.trace.at(t);
      const ClosestPoint cp =
          closest_point(path, kinematics::forward_tip(r.machine, y), s0 - 1.0, s1 + 1.0, hint);
      const Axes5 q =
          detail::joints_on_path(r.machine, path, s.rotary, std::clamp(cp.s_mm, s0, s1), hint_q);
      for (std::size_t a = 0; a < 5; ++a) {
        const double res = q[a] - y[a];
        worst = std::max(worst, std::abs(res));
        s.zeff[a][i] += res;
      }
    }
  }
  return worst;
}

/// The worst contour error of a program over the models (the nominal one excluded).
Result<double> worst_over(const CompensateRequest& r, const std::vector<detail::Model>& models,
                          const Path& path, const std::vector<Window>& windows,
                          detail::ContourError* where_worst, Trace* worst_trace) {
  double worst = 0.0;
  for (std::size_t m = 1; m < models.size(); ++m) {
    auto tr = detail::simulate_trace(path, r.machine, models[m].sim);
    if (!tr) return Unexpected{tr.error()};
    const detail::ContourError e = detail::contour_error(r.program.path, windows, *tr);
    if (e.max_mm > worst) {
      worst = e.max_mm;
      if (where_worst) *where_worst = e;
      if (worst_trace) *worst_trace = std::move(*tr);
    }
  }
  return worst;
}

/// Blocks, block rate, and the largest change the compensation made to a program point.
void fill_program_stats(const CompensateRequest& r, const std::vector<Section>& secs,
                        const Written& w, CompensateReport& rep) {
  const Path& orig = r.program.path;
  rep.blocks_after = w.motion_blocks;
  rep.block_s = std::numeric_limits<double>::infinity();
  std::size_t idx = 0, prev = 0, hint = 1;
  for (std::size_t k = 0; k < secs.size(); ++k) {
    const Section& s = secs[k];
    rep.block_s = std::min(rep.block_s, s.grid.block_s);
    idx += s.a - prev;
    for (std::size_t j = 1; j < w.written[k]; ++j) {
      const PathPoint& q = w.path.points[idx + j];
      const ClosestPoint cp =
          closest_point(orig, q.tip, orig.s_mm[s.a] - 1.0, orig.s_mm[s.b] + 1.0, hint);
      if (cp.distance_mm > rep.max_change_mm) {
        rep.max_change_mm = cp.distance_mm;
        rep.max_change_line = q.source_line;
      }
      std::size_t h = cp.segment;
      const std::array<double, 2> rot = rotary_at(orig, position_at(orig, cp.s_mm, h));
      for (std::size_t i = 0; i < 2; ++i) {
        rep.max_rotary_change_rad =
            std::max(rep.max_rotary_change_rad,
                     std::abs(std::remainder((*q.rotary)[i] - rot[i], 2.0 * k_pi)));
      }
    }
    idx += w.written[k];
    prev = s.b;
  }
  rep.block_rate_hz = 1.0 / rep.block_s;
}

/// Points where the tool tip's direction turns by more than 20 deg: no per-axis
/// program can follow a sharp corner at speed, so the compensated program stops there (an
/// exact stop in the target, a dwell of the filter's span in the program).
std::vector<bool> find_corners(const Path& path) {
  constexpr double k_corner_cos = 0.9396926207859084;  // 20 deg
  std::vector<bool> c(path.size(), false);
  for (std::size_t i = 1; i + 1 < path.size(); ++i) {
    const PathPoint &p = path.points[i], &n = path.points[i + 1];
    if (p.motion != Motion::Feed || n.motion != Motion::Feed || p.exact_stop || p.dwell_s > 0.0) {
      continue;
    }
    const Vec3 d0 = p.tip - path.points[i - 1].tip, d1 = n.tip - p.tip;
    const double l0 = d0.norm(), l1 = d1.norm();
    if (l0 > 1e-9 && l1 > 1e-9 && d0.dot(d1) < k_corner_cos * l0 * l1) c[i] = true;
  }
  return c;
}

/// How hard the solve works for the axis limits: the WCS target's chain at least ×stretch,
/// the jerk residual's weight (`jerk_weights`).
struct Effort {
  double stretch = 1.0;
  double jerk_share = 0.1;
};

Result<CompensateReport> compensate_at_corners(const CompensateRequest& r, const Path& original,
                                               const std::vector<bool>& corner,
                                               const Effort& effort);

/// Largest peak / limit of every axis's velocity, acceleration and jerk (finite differences
/// of the cycles, as `loads_of` measures them).
double load_ratio(const analysis::AxisLoads& l) {
  double worst = 0.0;
  for (const analysis::AxisLoad& a : l.axis) worst = std::max(worst, a.worst_ratio());
  return worst;
}

/// `compensate_at_corners`, then, for the WCS target, while an axis of the compensated
/// motion exceeds a limit over the cuts (the jerk at a cut's start or end: the target's own
/// acceleration there, the chain's along the path through the nonlinear joints): the target's
/// chain stretched (jerk falls as 1/k², acceleration as 1/k) as long as the motion time grows
/// by at most 0.1 s, and where that does not lower the load, the jerk residual's weight ×16;
/// the attempt with the lowest load is kept.
Result<CompensateReport> compensate_within_limits(const CompensateRequest& r, const Path& original,
                                                  const std::vector<bool>& corner) {
  constexpr double k_time_budget_s = 0.1, k_aim = 0.98, k_min_share = 1e-3;
  Effort effort;
  auto best = compensate_at_corners(r, original, corner, effort);
  if (!best || r.target != CompensateTarget::Wcs) return best;
  double ratio = best->cut_load_ratio;
  for (int attempt = 0; attempt < 3 && ratio > 1.0; ++attempt) {
    Effort next_effort = effort;
    const double k = best->target_stretch * std::sqrt(ratio / k_aim);
    const double grows = (k - 1.0) * best->filter_length_s * static_cast<double>(best->sections);
    if (grows <= k_time_budget_s) next_effort.stretch = k;
    auto next = compensate_at_corners(r, original, corner, next_effort);
    if (!next) return next;
    if (next->cut_load_ratio >= ratio && next_effort.jerk_share > k_min_share) {
      next_effort.jerk_share /= 16.0;
      next = compensate_at_corners(r, original, corner, next_effort);
      if (!next) return next;
    }
    if (next->cut_load_ratio >= ratio) break;  // neither helps here
    best = std::move(next);
    effort = next_effort;
    ratio = best->cut_load_ratio;
  }
  return best;
}

}  // namespace

Result<CompensateReport> compensate(const CompensateRequest& r) {
  ROTSYNC_TRY(validate_request(r));
  ROTSYNC_TRY(validate(r.sim));
  if (!r.program.path.points.front().rotary) {
    return fail(ErrorCode::InvalidArgument, "the program has no rotary angles to compensate");
  }
  const std::vector<bool> corner = find_corners(r.program.path);
  CompensateRequest work = r;
  for (std::size_t i = 0; i < corner.size(); ++i) {
    if (corner[i]) work.program.path.points[i].exact_stop = true;
  }
  return compensate_within_limits(work, r.program.path, corner);
}

namespace {

/// `compensate` of a path whose corners stop (`r.program.path`); "before" is `original`'s.
Result<CompensateReport> compensate_at_corners(const CompensateRequest& r, const Path& original,
                                               const std::vector<bool>& corner,
                                               const Effort& effort) {
  const Path& path = r.program.path;
  if (!path.points.front().rotary) {
    return fail(ErrorCode::InvalidArgument, "the program has no rotary angles to compensate");
  }
  const double feed = max_feed_mm_s(path);
  auto resolved = resolve_feed(r.sim, feed);
  if (!resolved) return Unexpected{resolved.error()};
  const double dt = r.sim.filter.cycle_s;
  const int span = smoothing::span_cycles(longest_chain(*resolved));
  const double span_s = span * dt;
  const double tail_s = span_s + dt + (r.sim.servo ? servo::settle_time_s(*r.sim.servo) : 0.0);
  const interp::Interpolator timing(path, {dt, 0.0, (span + 1) * dt});
  auto secs_r = find_sections(r, path, timing, span_s, corner);
  if (!secs_r) return Unexpected{secs_r.error()};
  std::vector<Section>& secs = *secs_r;
  if (secs.empty()) return fail(ErrorCode::InvalidArgument, "the program has no feed moves");

  CompensateReport rep;
  rep.dialect = r.program.dialect;
  rep.target = r.target;
  rep.filter_length_s = span_s;
  rep.sections = secs.size();
  rep.blocks_before = r.program.motion_blocks;
  const std::vector<detail::Model> models = detail::perturbed_models(r.sim, r.model_uncertainty);
  rep.models = models.size();

  // Before: the original through the control.
  auto before = detail::simulate_trace(original, r.machine, r.sim);
  if (!before) return Unexpected{before.error()};
  const interp::Interpolator orig_timing(original, {dt, 0.0, (span + 1) * dt});
  std::vector<Window> orig_windows;
  for (const Section& s : secs) {
    const double t0 = orig_timing.depart_time(s.a);
    orig_windows.push_back(
        {t0, orig_timing.arrive_time(s.b) + tail_s, path.s_mm[s.a], path.s_mm[s.b]});
  }
  rep.error_before_mm = detail::contour_error(path, orig_windows, *before, &rep.curve.s_before_mm,
                                              &rep.curve.before_mm)
                            .max_mm;
  rep.loads_before = detail::loads_of(r.machine, *before);
  rep.motion_time_before_s = before->motion_time_s;
  if (models.size() > 1) {
    auto wb = worst_over(r, models, original, orig_windows, nullptr, nullptr);
    if (!wb) return Unexpected{wb.error()};
    rep.worst_before_mm = std::max(*wb, rep.error_before_mm);
  }

  // The target. WCS: blended; where its own loads (the chain's along the path) exceed a
  // limit, its chain is stretched (at most to twice its length: the motion time grows by
  // the stretch of the span).
  Trace target;
  double stretch = effort.stretch;
  for (int attempt = 0;; ++attempt) {
    auto raw = target_trace(r, stretch);
    if (!raw) return Unexpected{raw.error()};
    double target_span_s = span_s;
    if (r.target == CompensateTarget::Wcs) {
      SimConfig t = r.sim;
      detail::scale_chain(t.filter, stretch);
      auto res = resolve_feed(t, feed);
      if (!res) return Unexpected{res.error()};
      target_span_s = smoothing::span_cycles(res->filter) * dt;
    }
    ROTSYNC_TRY(time_target(r, path, *raw, span_s, target_span_s, secs));
    if (r.target != CompensateTarget::Wcs) {
      target = std::move(*raw);
      break;
    }
    auto blended = blend_target(r, *raw, target_windows(path, secs, tail_s), rep);
    if (!blended) return Unexpected{blended.error()};
    target = std::move(blended->trace);
    for (std::size_t k = 0; k < secs.size(); ++k) secs[k].rotary = std::move(blended->curves[k]);
    const double worst = window_loads(r.machine, target, target_windows(path, secs, tail_s)).first;
    if (worst <= 1.0 || attempt == 4 || stretch >= 2.0) break;
    stretch = std::min(2.0, stretch * std::sqrt(worst / 0.95));
  }
  rep.target_stretch = stretch;
  const std::vector<Window> twin = target_windows(path, secs, tail_s);
  rep.target_error_mm = detail::contour_error(path, twin, target).max_mm;
  rep.loads_target = detail::loads_of(r.machine, target);

  // The linear solve, then the full model's corrections.
  time_program(secs, dt, r.block_s, r.block_mm, path);
  auto kernels = solve_kernels(models, r.robust, feed);
  if (!kernels) return Unexpected{kernels.error()};
  ROTSYNC_TRY(prepare_sections(r, secs, target, *kernels, r.regularisation, effort.jerk_share));
  std::optional<Written> best;
  for (int it = 0; it <= r.max_iterations; ++it) {
    solve_points(secs);
    auto w = write_and_run(r, secs, (span + 1) * dt, tail_s);
    if (!w) return Unexpected{w.error()};
    const double residual = correct_targets(r, secs, *w);
    rep.iterations.push_back({w->error.max_mm, residual});
    const bool better = !best || w->error.max_mm < best->error.max_mm;
    const bool stalled = best && w->error.max_mm > 0.98 * best->error.max_mm;
    if (better) best = std::move(*w);
    if (stalled) break;
  }
  Written& b = *best;
  rep.text = b.text;
  rep.error_after_mm = b.error.max_mm;
  rep.error_after_t_s = b.error.t_s;
  rep.error_after_s_mm = b.error.s_mm;
  (void)detail::contour_error(path, b.windows, b.trace, &rep.curve.s_after_mm, &rep.curve.after_mm);
  rep.loads_after = detail::loads_of(r.machine, b.trace);
  rep.cut_load_ratio = 0.0;
  for (const Window& w : b.windows) {
    const auto k0 = static_cast<std::size_t>(std::max(0.0, std::floor(w.t0_s / dt)));
    const auto k1 = static_cast<std::size_t>(std::ceil(w.t1_s / dt)) + 1;
    rep.cut_load_ratio =
        std::max(rep.cut_load_ratio, load_ratio(detail::loads_of(r.machine, b.trace, k0, k1)));
  }
  rep.motion_time_after_s = b.trace.motion_time_s;
  if (models.size() > 1) {
    Trace worst_trace;
    auto wa = worst_over(r, models, b.path, b.windows, nullptr, &worst_trace);
    if (!wa) return Unexpected{wa.error()};
    rep.worst_after_mm = std::max(*wa, rep.error_after_mm);
    if (!worst_trace.tip.empty()) {
      (void)detail::contour_error(path, b.windows, worst_trace, &rep.curve.s_worst_mm,
                                  &rep.curve.worst_mm);
    }
  }
  fill_program_stats(r, secs, b, rep);
  return rep;
}

}  // namespace
}  // namespace rotsync::run
