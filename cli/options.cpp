#include "options.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "rotsync/kinematics/catalog.hpp"
#include "rotsync/kinematics/machine_file.hpp"

#include <fstream>
#include <sstream>

namespace rotsync::cli {

int report_error(const Error& e) {
  std::fprintf(stderr, "%s\n",
               e.where.file.empty() ? ("rotsync: " + e.to_string()).c_str() : e.to_string().c_str());
  return exit_status(e.code);
}

Result<double> parse_number(const std::string& option, const std::string& text,
                            const std::string& allowed) {
  std::size_t b = text.find_first_not_of(" \t");
  std::size_t e = text.find_last_not_of(" \t");
  const std::string t = b == std::string::npos ? std::string() : text.substr(b, e - b + 1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size() || !std::isfinite(v)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("{}: '{}' is not a number; allowed: {}", option, t, allowed));
  }
  return v;
}

Result<std::vector<double>> parse_number_list(const std::string& option, const std::string& text,
                                              const std::string& allowed) {
  std::vector<double> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    auto v = parse_number(option, text.substr(start, comma - start), allowed);
    if (!v) return Unexpected{v.error()};
    out.push_back(*v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void SmoothingOptions::add_to(CLI::App& app) {
  app.add_option("--fir", fir,
                 "Moving-average (FIR) time constants, s, comma-separated, in series; each "
                 "is rounded to a whole number of cycles")
      ->capture_default_str();
  app.add_option("--cycle", cycle, "Interpolation cycle, s (0 < cycle <= 0.1, <= every filter)")
      ->capture_default_str();
}

Result<smoothing::FilterConfig> SmoothingOptions::filter() const {
  auto t = parse_number_list("--fir", fir, "time constants in (0, 10] s, comma-separated");
  if (!t) return Unexpected{t.error()};
  auto c = parse_number("--cycle", cycle, "a cycle in (0, 0.1] s");
  if (!c) return Unexpected{c.error()};
  if (!(*c > 0.0 && *c <= 0.1)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--cycle must be in (0, 0.1] s (got {})", *c));
  }
  for (double v : *t) {
    if (!(v > 0.0) || v > 10.0) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("--fir: each time constant must be in (0, 10] s (got {})", v));
    }
    if (v < *c * (1.0 - 1e-9)) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("--fir: time constant {} s is shorter than --cycle {} s; each "
                              "time constant must be >= the cycle",
                              v, *c));
    }
  }
  smoothing::FilterConfig cfg = smoothing::moving_average_chain(*t, *c);
  ROTSYNC_TRY(smoothing::validate(cfg));
  return cfg;
}

void MachineOptions::add_to(CLI::App& app) {
  app.add_option("--machine", machine,
                 "Machine: a built-in name (see 'rotsync machines') or a machine file "
                 "FILE.toml (docs/machines.md)")
      ->capture_default_str();
}

Result<kinematics::Machine> MachineOptions::resolve() const {
  const bool is_file = machine.size() > 5 && machine.compare(machine.size() - 5, 5, ".toml") == 0;
  if (!is_file && machine.find('/') == std::string::npos) {
    return kinematics::builtin_machine(machine);
  }
  std::ifstream in(machine, std::ios::binary);
  if (!in) {
    return fail(ErrorCode::Io, fmt::format("--machine: cannot read machine file '{}'", machine));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return fail(ErrorCode::Io, fmt::format("--machine: error reading machine file '{}'", machine));
  }
  return kinematics::parse_machine_toml(text.str(), machine);
}

Result<std::vector<smoothing::Scheme>> parse_schemes(const std::string& text) {
  if (text == "both") return std::vector{smoothing::Scheme::Mcs, smoothing::Scheme::Wcs};
  if (auto s = smoothing::parse_scheme(text)) return std::vector{*s};
  return fail(ErrorCode::InvalidArgument,
              fmt::format("--scheme must be mcs, wcs or both (got '{}')", text));
}

}  // namespace rotsync::cli
