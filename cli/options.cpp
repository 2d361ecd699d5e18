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

namespace {

/// The message with control characters and bytes that are not UTF-8 written as \xNN, so that
/// binary input quoted in a message cannot garble the terminal.
std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= s.size() && !(c < 0x20 && c != '\t') && c != 0x7f;
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(s[i + k]) >> 6) == 0x2;
    if (ok) {
      out.append(s, i, len);
      i += len;
    } else {
      out += fmt::format("\\x{:02X}", static_cast<unsigned>(c));
      ++i;
    }
  }
  return out;
}

}  // namespace

int report_error(const Error& e) {
  const std::string text = e.where.file.empty() ? "rotsync: " + e.to_string() : e.to_string();
  std::fprintf(stderr, "%s\n", printable(text).c_str());
  return exit_status(e.code);
}

Error with_option(const std::string& option, Error e) {
  e.message = option + ": " + e.message;
  return e;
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
  fir_opt = app.add_option("--fir", fir,
                           "Moving-average (FIR) time constants, s, comma-separated, in series; "
                           "each is rounded to a whole number of cycles (= --accdec fir:...)")
                ->capture_default_str();
  app.add_option("--cycle", cycle, "Interpolation cycle, s (0 < cycle <= 0.1, <= every filter)")
      ->capture_default_str();
  app.add_option("--accdec", accdec,
                 "Acc/dec after interpolation, stages joined by '+': fir:T1,T2 (moving "
                 "averages), exp:T (first-order lag), bell:T (raised-cosine FIR), const-acc:A "
                 "(moving average of T = feed/A, A in mm/s^2), before:acc=A,jerk=J (S-curve "
                 "feed profile before interpolation, mm/s^2, mm/s^3, within the axes' limits); "
                 "T in s. Replaces --fir");
  app.add_option("--axis-accdec", axis_accdec,
                 "Per-axis chain AXIS=SPEC (repeatable), e.g. C=exp:0.03; AXIS is an axis "
                 "letter, 'linear' (X,Y,Z) or 'rotary' (both rotary axes; the WCS scheme needs "
                 "one chain per group); other axes use --accdec/--fir");
  app.add_option("--servo", servo,
                 "Servo loop of every axis: kv=GAIN (1/s), ff=VELOCITY_FF (0..1), optional PI "
                 "velocity loop kp=GAIN (1/s), ti=INTEGRAL_TIME (s), td=DRIVE_TIME_CONSTANT (s), "
                 "aff=ACCEL_FF (0..1, needs kp); e.g. kv=30,ff=0.9");
  app.add_option("--axis-servo", axis_servo,
                 "Per-axis servo override AXIS=LIST (repeatable), e.g. C=kv=20");
  app.add_option("--max-cycles", max_cycles,
                 "Refuse a run longer than this many cycles (1 .. 1e12), e.g. from a tiny feed "
                 "or a long dwell")
      ->capture_default_str();
}

Result<std::vector<smoothing::Stage>> parse_accdec(const std::string& option,
                                                   const std::string& text) {
  using smoothing::Stage;
  using smoothing::StageKind;
  const std::string allowed =
      "stages joined by '+': fir:T1,T2,... | exp:T | bell:T | const-acc:A (T in (0, 10] s, A "
      "in (0, 1e8] mm/s^2)";
  std::vector<Stage> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t plus = text.find('+', start);
    const std::string part = text.substr(start, plus - start);
    const std::size_t colon = part.find(':');
    if (colon == std::string::npos) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("{}: '{}' has no ':'; allowed: {}", option, part, allowed));
    }
    const std::string kind = part.substr(0, colon);
    auto values = parse_number_list(option, part.substr(colon + 1), allowed);
    if (!values) return Unexpected{values.error()};
    if (kind == "fir" || kind == "exp" || kind == "bell") {
      const StageKind k = kind == "fir" ? StageKind::MovingAverage
                          : kind == "exp" ? StageKind::Exponential
                                          : StageKind::Bell;
      for (double t : *values) {
        if (!(t > 0.0) || t > 10.0) {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("{}: {} time constant must be in (0, 10] s (got {})", option,
                                  kind, t));
        }
        out.push_back(Stage{k, t});
      }
    } else if (kind == "const-acc") {
      for (double a : *values) {
        if (!(a > 0.0) || a > 1e8) {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("{}: const-acc acceleration must be in (0, 1e8] mm/s^2 (got {})",
                                  option, a));
        }
        out.push_back(Stage{StageKind::ConstAccel, 0.0, a});
      }
    } else {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("{}: unknown acc/dec family '{}'; allowed: {}", option, kind, allowed));
    }
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  return out;
}

Result<void> parse_servo(const std::string& option, const std::string& text,
                         servo::AxisServo& a) {
  const std::string allowed =
      "comma-separated key=value with keys kv (1/s), ff (0..1), aff (0..1), kp (1/s), ti (s), "
      "td (s)";
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string kv = text.substr(start, comma - start);
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("{}: '{}' is not key=value; allowed: {}", option, kv, allowed));
    }
    const std::string key = kv.substr(0, eq);
    auto v = parse_number(option, kv.substr(eq + 1), allowed);
    if (!v) return Unexpected{v.error()};
    auto loop = [&]() -> servo::VelocityLoop& {
      if (!a.velocity_loop) a.velocity_loop = servo::VelocityLoop{};
      return *a.velocity_loop;
    };
    if (key == "kv") a.kv_per_s = *v;
    else if (key == "ff") a.velocity_ff = *v;
    else if (key == "aff") a.accel_ff = *v;
    else if (key == "kp") loop().kp_per_s = *v;
    else if (key == "ti") loop().ti_s = *v;
    else if (key == "td") loop().drive_s = *v;
    else {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("{}: unknown key '{}'; allowed: {}", option, key, allowed));
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return {};
}

namespace {

/// Split "before:acc=A,jerk=J+fir:0.01" into the before-interpolation settings and the rest.
Result<std::pair<std::optional<smoothing::FeedProfileConfig>, std::string>> split_before(
    const std::string& option, const std::string& spec) {
  std::optional<smoothing::FeedProfileConfig> before;
  std::string rest;
  std::size_t start = 0;
  while (true) {
    const std::size_t plus = spec.find('+', start);
    const std::string part = spec.substr(start, plus - start);
    if (part.rfind("before:", 0) == 0) {
      if (before) {
        return fail(ErrorCode::InvalidArgument, option + ": 'before:' given twice");
      }
      smoothing::FeedProfileConfig c;
      const std::string allowed = "before:acc=A,jerk=J[,axis-limits=0|1] (A mm/s^2, J mm/s^3)";
      std::size_t s = 7;
      while (true) {
        const std::size_t comma = part.find(',', s);
        const std::string kv = part.substr(s, comma - s);
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos) {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("{}: '{}' is not key=value; allowed: {}", option, kv, allowed));
        }
        auto v = parse_number(option, kv.substr(eq + 1), allowed);
        if (!v) return Unexpected{v.error()};
        const std::string key = kv.substr(0, eq);
        if (key == "acc") c.accel_mm_s2 = *v;
        else if (key == "jerk") c.jerk_mm_s3 = *v;
        else if (key == "axis-limits") c.axis_limits = *v != 0.0;
        else {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("{}: unknown key '{}'; allowed: {}", option, key, allowed));
        }
        if (comma == std::string::npos) break;
        s = comma + 1;
      }
      if (auto v = smoothing::validate(c); !v) {
        return fail(ErrorCode::InvalidArgument, option + ": " + v.error().message);
      }
      before = c;
    } else {
      rest += (rest.empty() ? "" : "+") + part;
    }
    if (plus == std::string::npos) break;
    start = plus + 1;
  }
  return std::pair{before, rest};
}

}  // namespace

Result<smoothing::FilterConfig> SmoothingOptions::filter() const {
  auto c = parse_number("--cycle", cycle, "a cycle in (0, 0.1] s");
  if (!c) return Unexpected{c.error()};
  if (!(*c > 0.0 && *c <= 0.1)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--cycle must be in (0, 0.1] s (got {})", *c));
  }
  if (!accdec.empty()) {
    if (fir_opt != nullptr && fir_opt->count() > 0) {
      return fail(ErrorCode::InvalidArgument,
                  "--fir and --accdec both given: use one (--fir T1,T2 = --accdec fir:T1,T2)");
    }
    auto split = split_before("--accdec", accdec);
    if (!split) return Unexpected{split.error()};
    smoothing::FilterConfig cfg;
    cfg.cycle_s = *c;
    if (split->second.empty()) {
      cfg.stages = {smoothing::Stage{smoothing::StageKind::MovingAverage, *c}};  // identity
    } else {
      auto st = parse_accdec("--accdec", split->second);
      if (!st) return Unexpected{st.error()};
      cfg.stages = *st;
    }
    if (auto v = smoothing::validate(cfg); !v) {
      return fail(ErrorCode::InvalidArgument, "--accdec: " + v.error().message);
    }
    return cfg;
  }
  auto t = parse_number_list("--fir", fir, "time constants in (0, 10] s, comma-separated");
  if (!t) return Unexpected{t.error()};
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

namespace {

/// "C=exp:0.03" -> axis indices and the text after '='. Besides the machine's axis letters,
/// "linear" names X, Y, Z and "rotary" both rotary axes.
Result<std::pair<std::vector<std::size_t>, std::string>> split_axis(
    const std::string& option, const std::string& text, const kinematics::Machine& m) {
  const auto names = m.axis_names();
  const std::size_t eq = text.find('=');
  std::string list;
  for (const auto& n : names) list += n + ", ";
  list += "linear, rotary";
  if (eq == std::string::npos) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("{}: '{}' must be AXIS=..., AXIS one of {}", option, text, list));
  }
  const std::string ax = text.substr(0, eq);
  const std::string rest = text.substr(eq + 1);
  if (ax == "linear") return std::pair{std::vector<std::size_t>{0, 1, 2}, rest};
  if (ax == "rotary") return std::pair{std::vector<std::size_t>{3, 4}, rest};
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == ax) return std::pair{std::vector<std::size_t>{i}, rest};
  }
  return fail(ErrorCode::InvalidArgument,
              fmt::format("{}: axis '{}' is not an axis of machine {}; allowed: {}", option, ax,
                          m.name, list));
}

}  // namespace

Result<SimConfig> SmoothingOptions::sim_config(const kinematics::Machine& m) const {
  SimConfig sim;
  auto f = filter();
  if (!f) return Unexpected{f.error()};
  sim.filter = *f;
  auto mc = parse_number("--max-cycles", max_cycles, "a number of cycles in [1, 1e12]");
  if (!mc) return Unexpected{mc.error()};
  if (!(*mc >= 1.0 && *mc <= 1e12)) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--max-cycles must be in [1, 1e12] (got {})", max_cycles));
  }
  sim.max_cycles = *mc;
  if (!accdec.empty()) {
    auto split = split_before("--accdec", accdec);
    if (!split) return Unexpected{split.error()};
    sim.before = split->first;
  }
  for (const std::string& a : axis_accdec) {
    auto ax = split_axis("--axis-accdec", a, m);
    if (!ax) return Unexpected{ax.error()};
    auto st = parse_accdec("--axis-accdec " + a.substr(0, a.find('=')), ax->second);
    if (!st) return Unexpected{st.error()};
    smoothing::FilterConfig c;
    c.cycle_s = sim.filter.cycle_s;
    c.stages = *st;
    if (auto v = smoothing::validate(c); !v) {
      return fail(ErrorCode::InvalidArgument, "--axis-accdec " + a + ": " + v.error().message);
    }
    for (std::size_t i : ax->first) sim.axis_filter[i] = c;
  }
  if (!servo.empty() || !axis_servo.empty()) {
    sim.servo = servo::ServoConfig{};
    if (!servo.empty()) {
      servo::AxisServo all;
      if (auto r = parse_servo("--servo", servo, all); !r) return Unexpected{r.error()};
      sim.servo->axes.fill(all);
    }
    for (const std::string& a : axis_servo) {
      auto ax = split_axis("--axis-servo", a, m);
      if (!ax) return Unexpected{ax.error()};
      for (std::size_t i : ax->first) {
        if (auto r = parse_servo("--axis-servo", ax->second, sim.servo->axes[i]); !r) {
          return Unexpected{r.error()};
        }
      }
    }
    if (auto v = servo::validate(*sim.servo); !v) {
      return fail(ErrorCode::InvalidArgument,
                  (servo.empty() ? "--axis-servo: " : "--servo: ") + v.error().message);
    }
  }
  return sim;
}

std::string SmoothingOptions::describe() const {
  std::string d = accdec.empty() ? "fir:" + fir : accdec;
  for (const auto& a : axis_accdec) d += "; " + a;
  if (!servo.empty()) d += "; servo " + servo;
  for (const auto& a : axis_servo) d += "; servo " + a;
  return d;
}

void IkChoiceOptions::add_to(CLI::App& app) {
  app.add_option("--branch", branch, "IK branch: continuity, sym+, sym-, shortest")
      ->capture_default_str();
  app.add_option("--pole-tol", pole_tol,
                 "Tool within this angle of the primary axis counts as at the pole, deg")
      ->capture_default_str();
}

Result<kinematics::IkOptions> IkChoiceOptions::ik() const {
  auto tol = parse_number("--pole-tol", pole_tol, "an angle in (0, 10] deg");
  if (!tol) return Unexpected{tol.error()};
  if (!(*tol > 0.0) || *tol > 10.0) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("--pole-tol must be in (0, 10] deg (got {})", pole_tol));
  }
  auto b = kinematics::parse_branch(branch);
  if (!b) return Unexpected{b.error()};
  kinematics::IkOptions ik;
  ik.branch = *b;
  ik.pole_tol_rad = deg_to_rad(*tol);
  return ik;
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
