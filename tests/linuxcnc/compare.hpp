#pragma once
// Cycle-by-cycle comparison of rotsync's LinuxCNC control model with a log sampled from
// LinuxCNC itself (tests/linuxcnc/run_linuxcnc.sh): the two series are aligned at their
// first joint command that leaves home, then every joint is compared at every cycle. Where
// the program has queue busters (whose rests LinuxCNC's task times differently from run to
// run by a cycle or two, and the model warns about), `compare_pieces` aligns every piece of
// motion between rests at its start instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "rotsync/nc/linuxcnc_ini.hpp"
#include "rotsync/nc/linuxcnc_program.hpp"
#include "rotsync/sim/linuxcnc.hpp"

namespace rotsync::test {

/// X Y Z B C joint commands and the program line of one cycle.
struct Joints {
  std::array<double, 5> v{};
  int line = 0;
  bool operator!=(const Joints& o) const { return v != o.v; }
};

/// Columns 1..5 (X Y Z B C joint commands) and the last (line) of a LinuxCNC log CSV.
inline std::vector<Joints> read_log_joints(const std::filesystem::path& csv) {
  std::vector<Joints> out;
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string cell;
    std::getline(ss, cell, ',');  // t
    Joints j{};
    for (double& v : j.v) {
      std::getline(ss, cell, ',');
      v = std::stod(cell);
    }
    while (std::getline(ss, cell, ',')) j.line = static_cast<int>(std::stod(cell));
    out.push_back(j);
  }
  return out;
}

/// The model's joint commands of a program under an INI, cycle 0 (rest) first.
/// `edit` changes the configuration read before the run (as a changed INI key would).
template <class Edit = void (*)(nc::LinuxcncConfig&)>
inline std::vector<Joints> model_joints(
    const std::filesystem::path& ini, const std::filesystem::path& program,
    Edit edit = [](nc::LinuxcncConfig&) {}) {
  std::vector<Joints> out;
  auto cfg = nc::read_linuxcnc_ini(ini);
  EXPECT_TRUE(cfg) << (cfg ? "" : cfg.error().to_string());
  if (!cfg) return out;
  edit(*cfg);
  auto home = sim::linuxcnc_home_world(*cfg, std::nullopt, true);
  EXPECT_TRUE(home);
  if (!home) return out;
  auto prog = nc::read_linuxcnc_program_file(program, *cfg, *home);
  EXPECT_TRUE(prog) << (prog ? "" : prog.error().to_string());
  if (!prog) return out;
  auto r = sim::simulate_linuxcnc(*prog, *cfg, std::nullopt, [&](const sim::LinuxcncSample& s) {
    out.push_back({s.joint, s.line});
  });
  EXPECT_TRUE(r);
  return out;
}

/// Whether the model warns about a program something it does not reproduce ("... which
/// rotsync does not model"): where LinuxCNC's task timing decides, a live run may differ.
inline bool model_warns_unmodelled(const std::filesystem::path& ini,
                                   const std::filesystem::path& program) {
  auto cfg = nc::read_linuxcnc_ini(ini);
  if (!cfg) return false;
  auto home = sim::linuxcnc_home_world(*cfg, std::nullopt, true);
  if (!home) return false;
  auto prog = nc::read_linuxcnc_program_file(program, *cfg, *home);
  if (!prog) return false;
  auto r = sim::simulate_linuxcnc(*prog, *cfg, std::nullopt, {});
  if (!r) return false;
  for (const auto& w : r->warnings) {
    if (w.message.find("not model") != std::string::npos) return true;
  }
  return false;
}

struct Comparison {
  double max_linear_mm = 0.0;   ///< worst |joint difference| of X Y Z
  double max_rotary_deg = 0.0;  ///< of B C
  std::size_t worst_linear_cycle = 0, worst_rotary_cycle = 0;
  long motion_cycles_log = 0, motion_cycles_model = 0;
  std::size_t line_mismatches = 0;  ///< cycles whose program line differs
};

/// First and last index at which a joint command changes.
inline std::pair<std::size_t, std::size_t> motion_span(const std::vector<Joints>& s) {
  std::size_t first = 0, last = 0;
  bool seen = false;
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i] != s[i - 1]) {
      if (!seen) first = i;
      seen = true;
      last = i;
    }
  }
  return {first, last};
}

inline Comparison compare_joints(const std::vector<Joints>& log, const std::vector<Joints>& model) {
  Comparison c;
  const auto [a0, a1] = motion_span(log);
  const auto [b0, b1] = motion_span(model);
  c.motion_cycles_log = static_cast<long>(a1 - a0 + 1);
  c.motion_cycles_model = static_cast<long>(b1 - b0 + 1);
  // Every cycle from rest before the motion to rest after both have stopped.
  const std::size_t n = std::max(a1 - a0, b1 - b0) + 5;
  for (std::size_t k = 0; k <= n; ++k) {
    const Joints& x = log[std::min(a0 + k - 1, log.size() - 1)];
    const Joints& y = model[std::min(b0 + k - 1, model.size() - 1)];
    if (x.line != y.line) ++c.line_mismatches;
    for (std::size_t j = 0; j < 5; ++j) {
      const double d = std::abs(x.v[j] - y.v[j]);
      if (j < 3 && d > c.max_linear_mm) {
        c.max_linear_mm = d;
        c.worst_linear_cycle = k;
      } else if (j >= 3 && d > c.max_rotary_deg) {
        c.max_rotary_deg = d;
        c.worst_rotary_cycle = k;
      }
    }
  }
  return c;
}

/// Runs of motion between the task's stops: [first, end) indices of the cycles whose
/// program line is not 0 (LinuxCNC shows line 0 only while its planner is idle), and the
/// idle lengths between them.
struct Pieces {
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  std::vector<long> rests;
};

inline Pieces motion_pieces(const std::vector<Joints>& s) {
  Pieces p;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i].line == 0) ++i;
    if (i == s.size()) break;
    const std::size_t start = i;
    while (i < s.size() && s[i].line != 0) ++i;
    if (!p.runs.empty()) p.rests.push_back(static_cast<long>(start - p.runs.back().second));
    p.runs.emplace_back(start, i);
  }
  return p;
}

/// Every piece of motion of the log against the model's, each aligned at its start; the
/// motion cycles compared are the worst piece's difference.
struct PieceComparison {
  Comparison worst;  ///< worst differences over all pieces
  std::size_t pieces_log = 0, pieces_model = 0;
  long worst_cycle_diff = 0;  ///< largest |motion cycles log - model| of a piece
  long worst_rest_diff = 0;   ///< largest |rest log - rest model| (the task's timing)
};

/// `skip_start`: cycles at the start of each piece (from the one before its first) left out,
/// for a tool length changed while tilted: LinuxCNC moves the joints with the move's first
/// cycle or one cycle before it, from run to run.
inline PieceComparison compare_pieces(const std::vector<Joints>& log,
                                      const std::vector<Joints>& model,
                                      std::size_t skip_start = 0) {
  PieceComparison out;
  const Pieces a = motion_pieces(log), b = motion_pieces(model);
  out.pieces_log = a.runs.size();
  out.pieces_model = b.runs.size();
  for (std::size_t k = 0; k < std::min(a.rests.size(), b.rests.size()); ++k) {
    out.worst_rest_diff = std::max(out.worst_rest_diff, std::abs(a.rests[k] - b.rests[k]));
  }
  for (std::size_t k = 0; k < std::min(a.runs.size(), b.runs.size()); ++k) {
    const auto [a0, a1] = a.runs[k];
    const auto [b0, b1] = b.runs[k];
    const long la = static_cast<long>(a1 - a0), lb = static_cast<long>(b1 - b0);
    out.worst_cycle_diff = std::max(out.worst_cycle_diff, std::abs(la - lb));
    // Up to the end of the shorter piece (the cubic stage's last cycles after it depend on
    // when the task queues the next piece); the last piece to rest after both.
    const bool last = k + 1 == a.runs.size() || k + 1 == b.runs.size();
    const std::size_t n = static_cast<std::size_t>(last ? std::max(la, lb) + 5 : std::min(la, lb));
    for (std::size_t t = skip_start; t <= n; ++t) {
      const Joints& x = log[std::min(a0 + t - 1, log.size() - 1)];
      const Joints& y = model[std::min(b0 + t - 1, model.size() - 1)];
      if (x.line != y.line) ++out.worst.line_mismatches;
      for (std::size_t j = 0; j < 5; ++j) {
        const double d = std::abs(x.v[j] - y.v[j]);
        Comparison& c = out.worst;
        if (j < 3 && d > c.max_linear_mm) {
          c.max_linear_mm = d;
          c.worst_linear_cycle = a0 + t;
        } else if (j >= 3 && d > c.max_rotary_deg) {
          c.max_rotary_deg = d;
          c.worst_rotary_cycle = a0 + t;
        }
      }
    }
    out.worst.motion_cycles_log += la;
    out.worst.motion_cycles_model += lb;
  }
  return out;
}

/// The linear tolerance the comparisons assert by default: the log's 6-decimal rounding, of
/// both series together.
constexpr double k_log_rounding_mm = 1e-3 * 1e-3 + 1e-12;

/// Whether expect_pieces_match would pass (nothing printed or asserted).
inline bool pieces_match(const PieceComparison& p) {
  const Comparison& c = p.worst;
  return p.pieces_log == p.pieces_model && c.max_linear_mm <= k_log_rounding_mm &&
         c.max_rotary_deg <= 1e-3 && p.worst_cycle_diff <= 2 && c.line_mismatches == 0 &&
         c.motion_cycles_log > 100;
}

/// Whether expect_matches would pass (nothing printed or asserted).
inline bool matches(const Comparison& c, double linear_mm = k_log_rounding_mm) {
  return c.max_linear_mm <= linear_mm && c.max_rotary_deg <= 1e-3 &&
         std::abs(c.motion_cycles_log - c.motion_cycles_model) <= 2 && c.line_mismatches == 0 &&
         c.motion_cycles_log > 100;
}

/// The targets per piece: 1 µm, 0.001°, every piece's motion time within 2 servo cycles.
inline void expect_pieces_match(const PieceComparison& p, const std::string& what) {
  const Comparison& c = p.worst;
  std::printf(
      "%s: %zu pieces of motion (model %zu); worst |joint - LinuxCNC|: %.3g mm (log "
      "cycle %zu), %.3g deg (log cycle %zu); worst piece %ld cycles apart; rests differ "
      "by up to %ld cycles; %zu line mismatches\n",
      what.c_str(), p.pieces_log, p.pieces_model, c.max_linear_mm, c.worst_linear_cycle,
      c.max_rotary_deg, c.worst_rotary_cycle, p.worst_cycle_diff, p.worst_rest_diff,
      c.line_mismatches);
  EXPECT_EQ(p.pieces_log, p.pieces_model) << what << ": the stops";
  EXPECT_LE(c.max_linear_mm, k_log_rounding_mm) << what;
  EXPECT_LE(c.max_rotary_deg, 1e-3) << what;
  EXPECT_LE(p.worst_cycle_diff, 2) << what;
  EXPECT_EQ(c.line_mismatches, 0U) << what << ": the program line column";
  EXPECT_GT(c.motion_cycles_log, 100) << what << ": the log must hold the motion";
}

/// The targets: 1 µm, 0.001°, motion time within 2 servo cycles.
/// Every joint within `linear_mm` (default: the log's 6-decimal rounding, both series'
/// together) and 0.001 deg, the motion time within 2 cycles, the same program line.
inline void expect_matches(const Comparison& c, const std::string& what,
                           double linear_mm = k_log_rounding_mm) {
  std::printf(
      "%s: worst |joint - LinuxCNC|: %.3g mm (cycle %zu), %.3g deg (cycle %zu); "
      "motion %ld cycles in LinuxCNC, %ld in the model; %zu line mismatches\n",
      what.c_str(), c.max_linear_mm, c.worst_linear_cycle, c.max_rotary_deg, c.worst_rotary_cycle,
      c.motion_cycles_log, c.motion_cycles_model, c.line_mismatches);
  EXPECT_LE(c.max_linear_mm, linear_mm) << what;
  EXPECT_LE(c.max_rotary_deg, 1e-3) << what;
  EXPECT_LE(std::abs(c.motion_cycles_log - c.motion_cycles_model), 2) << what;
  EXPECT_EQ(c.line_mismatches, 0U) << what << ": the program line column";
  EXPECT_GT(c.motion_cycles_log, 100) << what << ": the log must hold the motion";
}

}  // namespace rotsync::test
