#include "options.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <cstdio>
#include <string_view>
#include <utility>

#include "rotsync/parse.hpp"
#include "rotsync/run/controller.hpp"
#include "rotsync/run/machine.hpp"

namespace rotsync::cli {

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        auto v = parse_finite(text);
        return v ? std::string() : v.error().message + "; allowed: a finite number";
      },
      "", "finite number");
}

std::string number_text(double v) {
  std::string s = fmt::format("{:g}", v);
  if (const auto e = s.find("e+"); e != std::string::npos) s.erase(e + 1, 1);
  if (const auto e = s.find("e0"); e != std::string::npos) s.erase(e + 1, 1);
  if (const auto e = s.find("e-0"); e != std::string::npos) s.erase(e + 2, 1);
  return s;
}

namespace {

CLI::Validator whole(double lo, double hi, std::string range) {
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        auto v = parse_finite(text);
        if (!v || *v != std::floor(*v) || !(*v >= lo && *v <= hi)) {
          return fmt::format("must be a whole number{} (got '{}')", range, quote(text));
        }
        text = fmt::format("{:.0f}", *v);  // "1e3" -> "1000" for CLI11's integer conversion
        return {};
      },
      "", "whole number" + range);
}

}  // namespace

CLI::Validator number_in(double lo, double hi, const std::string& unit) {
  const std::string range =
      fmt::format("[{}, {}]{}", number_text(lo), number_text(hi), unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        auto v = parse_finite(text);
        if (!v) return v.error().message;
        if (!(*v >= lo && *v <= hi))
          return fmt::format("must be in {} (got {})", range, quote(text));
        return {};
      },
      "", "number in " + range);
}

CLI::Validator whole_number(double lo, double hi) {
  return whole(lo, hi, fmt::format(" in [{}, {}]", number_text(lo), number_text(hi)));
}

CLI::Validator whole_number() { return whole(-2e9, 2e9, ""); }

CLI::Validator counting_number() { return whole(0, 1e15, " >= 0"); }

CLI::Option* as_list(CLI::Option* o) { return o->delimiter(',')->allow_extra_args(false); }

std::string join_numbers(const std::vector<double>& v) {
  return fmt::format("{}", fmt::join(v, ","));
}

std::string one_of(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

Result<double> parse_number(const std::string& option, const std::string& text,
                            const std::string& allowed) {
  auto v = parse_finite(text);
  if (!v) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("{}: {}; allowed: {}", option, v.error().message, allowed));
  }
  return *v;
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
  fir_opt = as_list(app.add_option("--fir", fir,
                                   "Moving-average (FIR) time constants, s, comma-separated, in "
                                   "series; each is rounded to a whole number of cycles (= "
                                   "--accdec fir:...); each in [cycle, 10] s"))
                ->type_name("LIST")
                ->check(finite_number())
                ->default_str(join_numbers(fir));
  add_number(app, "--cycle", cycle,
             "Interpolation cycle, s, in [1e-6, 0.1] (<= every filter; at most 1e6 filter taps)",
             "S");
  add_controller_to(app);
}

void SmoothingOptions::add_controller_to(CLI::App& app) {
  app.add_option("--accdec", accdec,
                 "Acc/dec after interpolation, stages joined by '+': fir:T1,T2 (moving "
                 "averages), exp:T (first-order lag), bell:T (raised-cosine FIR), const-acc:A "
                 "(moving average of T = feed/A, A in mm/s^2), before:acc=A,jerk=J (S-curve "
                 "feed profile before interpolation, mm/s^2, mm/s^3, within the axes' limits); "
                 "T in s. Replaces --fir")
      ->type_name("SPEC");
  app.add_option("--axis-accdec", axis_accdec,
                 "Per-axis chain AXIS=SPEC (repeatable), e.g. C=exp:0.03; AXIS is an axis "
                 "letter, 'linear' (X,Y,Z) or 'rotary' (both rotary axes; the WCS scheme needs "
                 "one chain per group); other axes use --accdec/--fir")
      ->type_name("AXIS=SPEC");
  app.add_option("--servo", servo,
                 "Servo loop of every axis: kv=GAIN (1/s), ff=VELOCITY_FF (0..1), optional PI "
                 "velocity loop kp=GAIN (1/s), ti=INTEGRAL_TIME (s), td=DRIVE_TIME_CONSTANT (s), "
                 "aff=ACCEL_FF (0..1, needs kp); kv, kp in [0.01, 1e4|1e5], ti in [1e-5, 10], "
                 "td in [1e-6, 1]; e.g. kv=30,ff=0.9")
      ->type_name("LIST");
  app.add_option("--axis-servo", axis_servo,
                 "Per-axis servo override AXIS=LIST (repeatable), e.g. C=kv=20")
      ->type_name("AXIS=LIST");
  app.add_option("--max-cycles", max_cycles,
                 "Refuse a run longer than this many cycles (1 .. 1e12), e.g. from a tiny feed "
                 "or a long dwell")
      ->type_name("N")
      ->check(finite_number())
      ->default_str(number_text(max_cycles));
  add_number(app, "--tolerance", tolerance_mm,
             "Planned scheme: tip blend tolerance at the path's corners, mm, in [0, 10] (0 = "
             "exact path)",
             "MM");
  add_number(app, "--rotary-tolerance", rotary_tolerance_deg,
             "Planned scheme: rotary-axis (tool orientation) blend tolerance at rotary kinks, "
             "deg, in [0, 11.46] (0 = exact path)",
             "DEG");
}

run::ControllerSpec SmoothingOptions::spec() const {
  return {fir,        cycle,      accdec,       axis_accdec,         servo,
          axis_servo, max_cycles, tolerance_mm, rotary_tolerance_deg};
}

Error SmoothingOptions::in_cli_terms_of(Error e) const {
  // The settings whose errors lead with the option that gave them (the message is the
  // parser's, about the option's text); an entry of a repeated option with its text.
  constexpr std::pair<std::string_view, std::string_view> k_setting[] = {
      {"accdec", "--accdec"},
      {"fir_s", "--fir"},
      {"servo", "--servo"},
      {"axis_accdec", "--axis-accdec"},
      {"axis_servo", "--axis-servo"},
      {"tolerance_mm", "--tolerance"},
      {"rotary_tolerance_deg", "--rotary-tolerance"},
  };
  auto entry = [&](std::string_view list, const std::vector<std::string>& given,
                   std::string_view flag) -> std::string {
    const std::string_view f = e.field;
    if (!f.starts_with(list) || f.size() < list.size() + 3 || f[list.size()] != '[') return {};
    const std::size_t k = std::stoul(std::string(f.substr(list.size() + 1)));
    return k < given.size() ? fmt::format("{} {}", flag, given[k]) : std::string();
  };
  std::string lead = entry("axis_accdec", axis_accdec, "--axis-accdec");
  if (lead.empty()) lead = entry("axis_servo", axis_servo, "--axis-servo");
  for (const auto& [field, flag] : k_setting) {
    if (lead.empty() && e.field == field) lead = flag;
  }
  if (lead.empty()) return in_cli_terms(std::move(e));
  e.field.clear();
  e = in_cli_terms(std::move(e));
  e.message = fmt::format("{}: {}", lead, e.message);
  return e;
}

Result<smoothing::FilterConfig> SmoothingOptions::filter() const {
  if (!accdec.empty() && fir_opt != nullptr && fir_opt->count() > 0) {
    return fail(ErrorCode::InvalidArgument,
                "--fir and --accdec both given: use one (--fir T1,T2 = --accdec fir:T1,T2)");
  }
  auto cfg = run::resolve_filter(spec());
  if (!cfg) return Unexpected{in_cli_terms_of(cfg.error())};
  return cfg;
}

Result<SimConfig> SmoothingOptions::sim_config(const kinematics::Machine& m) const {
  ROTSYNC_TRY(filter());  // --fir and --accdec both given
  auto sim = run::resolve_sim_config(spec(), m);
  if (!sim) return Unexpected{in_cli_terms_of(sim.error())};
  return sim;
}

std::string SmoothingOptions::describe() const { return run::describe(spec()); }

void IkChoiceOptions::add_to(CLI::App& app) {
  add_text(app, "--branch", branch, "IK branch: continuity, sym+, sym-, shortest", "NAME");
  app.add_option("--pole-tol", pole_tol,
                 fmt::format("Tool within this angle of the primary axis counts as at the pole, "
                             "deg, in [0, {:.4g}]",
                             rad_to_deg(kinematics::k_max_pole_tol_rad)))
      ->type_name("DEG")
      ->check(finite_number())
      ->default_str(number_text(pole_tol));
}

Result<kinematics::IkOptions> IkChoiceOptions::ik() const {
  auto ik = run::resolve_ik(branch, pole_tol);
  if (!ik) return Unexpected{in_cli_terms(ik.error())};
  return ik;
}

void MachineOptions::add_to(CLI::App& app) {
  add_text(app, "--machine", machine,
           "Machine: a built-in name (see 'rotsync machines') or a machine file FILE.toml "
           "(docs/machines.md)",
           "NAME|FILE");
}

Result<kinematics::Machine> MachineOptions::resolve() const {
  auto m = run::load_machine(machine);
  if (!m && m.error().where.file.empty()) {  // a file's errors are located in it
    Error e = m.error();
    e.field.clear();
    return Unexpected{with_option("--machine", std::move(e))};
  }
  return m;
}

Result<std::vector<smoothing::Scheme>> parse_schemes(const std::string& text) {
  if (text == "both") return std::vector{smoothing::Scheme::Mcs, smoothing::Scheme::Wcs};
  if (text == "all") {
    return std::vector{smoothing::Scheme::Mcs, smoothing::Scheme::Wcs, smoothing::Scheme::Planned};
  }
  if (auto s = smoothing::parse_scheme(text)) return std::vector{*s};
  return fail(
      ErrorCode::InvalidArgument,
      fmt::format("--scheme must be mcs, wcs, planned, both (mcs, wcs) or all (got '{}')", text));
}

}  // namespace rotsync::cli
