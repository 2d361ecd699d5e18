#pragma once
// Cycle-by-cycle comparison of rotsync's LinuxCNC control model with a log sampled from
// LinuxCNC itself (tests/linuxcnc/run_linuxcnc.sh): the two series are aligned at their
// first joint command that leaves home, then every joint is compared at every cycle.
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
inline std::vector<Joints> model_joints(const std::filesystem::path& ini,
                                        const std::filesystem::path& program) {
  std::vector<Joints> out;
  auto cfg = nc::read_linuxcnc_ini(ini);
  EXPECT_TRUE(cfg) << (cfg ? "" : cfg.error().to_string());
  if (!cfg) return out;
  auto home = sim::linuxcnc_home_world(*cfg, std::nullopt, true);
  EXPECT_TRUE(home);
  if (!home) return out;
  auto prog = nc::read_linuxcnc_program_file(program, *cfg, *home);
  EXPECT_TRUE(prog) << (prog ? "" : prog.error().to_string());
  if (!prog) return out;
  auto r = sim::simulate_linuxcnc(*prog, *cfg, std::nullopt,
                                  [&](const sim::LinuxcncSample& s) { out.push_back({s.joint, s.line}); });
  EXPECT_TRUE(r);
  return out;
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

/// The targets: 1 µm, 0.001°, motion time within 2 servo cycles.
inline void expect_matches(const Comparison& c, const std::string& what) {
  std::printf("%s: worst |joint - LinuxCNC|: %.3g mm (cycle %zu), %.3g deg (cycle %zu); "
              "motion %ld cycles in LinuxCNC, %ld in the model; %zu line mismatches\n",
              what.c_str(), c.max_linear_mm, c.worst_linear_cycle, c.max_rotary_deg,
              c.worst_rotary_cycle, c.motion_cycles_log, c.motion_cycles_model, c.line_mismatches);
  EXPECT_LE(c.max_linear_mm, 1e-3 * 1e-3 + 1e-12) << what;
  EXPECT_LE(c.max_rotary_deg, 1e-3) << what;
  EXPECT_LE(std::abs(c.motion_cycles_log - c.motion_cycles_model), 2) << what;
  EXPECT_EQ(c.line_mismatches, 0U) << what << ": the program line column";
  EXPECT_GT(c.motion_cycles_log, 100) << what << ": the log must hold the motion";
}

}  // namespace rotsync::test
