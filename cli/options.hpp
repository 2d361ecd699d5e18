#pragma once
// Option helpers shared by the commands: number lists with clear messages, exit codes.
#include <CLI/CLI.hpp>
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/run/controller.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync::cli {

/// What a chosen subcommand does once options are parsed; returns the exit status.
using Action = std::function<int()>;

/// Subcommand `name` of `parent`: `declare(sub, options)` gives its description and declares
/// its options; once it is chosen and parsed, its action is `run(options)` (the options
/// shared by the two, filled by parsing).
template <class O>
CLI::App* add_command(CLI::App& parent, Action& action, const std::string& name,
                      int (*run)(const O&), void (*declare)(CLI::App&, O&)) {
  auto o = std::make_shared<O>();
  CLI::App* sub = parent.add_subcommand(name);
  declare(*sub, *o);
  sub->callback([o, run, &action] { action = [o, run] { return run(*o); }; });
  return sub;
}

/// Exit statuses: 0 ok, 1 usage, 2 bad input, 3 numerical failure.
inline constexpr int k_exit_ok = 0;
inline constexpr int k_exit_usage = 1;
inline constexpr int k_exit_input = 2;
inline constexpr int k_exit_numerical = 3;

/// A library error in the CLI's words: the field it names (Error::field, e.g. "feed_mm_min")
/// becomes the flag that set it (--feed), and so do the settings its advice names ("lenient
/// reading ignores it": --lenient); in `more` too. Terms the CLI does not know stay as they are.
[[nodiscard]] Error in_cli_terms(Error e);
/// A library warning about `field` (e.g. "peak_deg ... clamped") in the CLI's words, likewise.
[[nodiscard]] std::string in_cli_terms(std::string warning, std::string field);

/// The message with control characters and bytes that are not UTF-8 written as \xNN, so that
/// binary input quoted in a message cannot garble the terminal.
[[nodiscard]] std::string printable(const std::string& s);

/// Print "rotsync: error: ..." (or "file:line:col: error: ...") in the CLI's terms and
/// return its exit status.
int report_error(const Error& e);

/// `e` with the option that gave the value in front of its message ("--flag: message"): the
/// library speaks in its own terms, the CLI says which of its options it was.
[[nodiscard]] Error with_option(const std::string& option, Error e);

/// CLI11 checks of option values, in the library's words. CLI11 puts "--flag: " in front of
/// the message and main() turns a refused value into exit 2. They check what no library
/// validate() checks (the form of a number, the range of a CLI-only setting); where a library
/// range applies, the library checks it, or the bounds come from the library's constant.
/// A finite number: 'abc', 'nan', '1e400' are refused with parse_finite's message (the
/// range, if any, is the library's: it checks the value next).
[[nodiscard]] CLI::Validator finite_number();
/// A finite number in [lo, hi] (`unit` after the bounds in the message, e.g. "mm").
[[nodiscard]] CLI::Validator number_in(double lo, double hi, const std::string& unit = "");
/// A whole number in [lo, hi]; "1e3" is taken as 1000 (a transform: give it with
/// ->transform() to int or size_t options, which CLI11 converts afterwards).
[[nodiscard]] CLI::Validator whole_number(double lo, double hi);
/// A whole number an int holds (the library checks the range).
[[nodiscard]] CLI::Validator whole_number();
/// A whole number >= 0 (for size_t options; the library checks the range).
[[nodiscard]] CLI::Validator counting_number();
/// `--name TYPE` holding a finite number (finite_number()), its default shown in the help;
/// a std::optional<double> has none to show (not giving it is its default).
template <class T>
CLI::Option* add_number(CLI::App& app, const std::string& name, T& value, const std::string& help,
                        const std::string& type) {
  CLI::Option* o = app.add_option(name, value, help)->type_name(type)->check(finite_number());
  if constexpr (std::is_floating_point_v<T>) o->capture_default_str();
  return o;
}
/// `--name TYPE` holding a whole number (whole_number() for an int, counting_number() for an
/// unsigned one), its default shown in the help; a std::optional<int> has none to show.
template <class T>
CLI::Option* add_whole(CLI::App& app, const std::string& name, T& value, const std::string& help,
                       const std::string& type) {
  CLI::Option* o = app.add_option(name, value, help)->type_name(type);
  if constexpr (std::is_integral_v<T>) {
    return o->transform(std::is_signed_v<T> ? whole_number() : counting_number())
        ->capture_default_str();
  } else {
    static_assert(std::is_same_v<T, std::optional<int>>, "add_whole takes an integer option");
    return o->transform(whole_number());
  }
}
/// `--name TYPE` holding a word or a path (its value checked by the library), its default
/// shown in the help.
inline CLI::Option* add_text(CLI::App& app, const std::string& name, std::string& value,
                             const std::string& help, const std::string& type) {
  return app.add_option(name, value, help)->type_name(type)->capture_default_str();
}
/// `--name TYPE` holding one of `words` (CLI11 refuses any other), its default shown.
inline CLI::Option* add_choice(CLI::App& app, const std::string& name, std::string& value,
                               const std::string& help, const std::string& type,
                               std::vector<std::string> words) {
  return add_text(app, name, value, help, type)->check(CLI::IsMember(std::move(words)));
}
/// --out DIR: the output directory, its default shown.
inline CLI::Option* add_output_dir(CLI::App& app, std::string& out) {
  return add_text(app, "--out", out, "Output directory", "DIR");
}
/// A comma-separated list option (std::vector<T>): `--feed 3000,9180`; a repeated flag
/// appends; one list per flag (the next word is not taken as a value).
CLI::Option* as_list(CLI::Option* o);
/// A number as the help writes it: 1e9, 1e-7, 0.001, 256 (not 1e+09, 1e-07).
[[nodiscard]] std::string number_text(double v);
/// deg -> rad for an option whose range the help states in degrees to 4 digits (the
/// library's, run/controller.hpp).
using run::deg_to_rad_stated;
/// Numbers joined by ',' as the user would write them ("0.1,0.064").
[[nodiscard]] std::string join_numbers(const std::vector<double>& v);

/// Parse a comma-separated list of numbers; the error names the option and the range.
[[nodiscard]] Result<std::vector<double>> parse_number_list(const std::string& option,
                                                            const std::string& text,
                                                            const std::string& allowed);
/// Parse one number.
[[nodiscard]] Result<double> parse_number(const std::string& option, const std::string& text,
                                          const std::string& allowed);

/// "a, b or c": the names a choice may take, as its error lists them.
[[nodiscard]] std::string one_of(const std::vector<std::string>& names);
/// The one of `choices` whose to_string is `text`; else the error "OPTION must be a, b or c
/// (got 'text')".
template <class E>
[[nodiscard]] Result<E> parse_choice(const std::string& option, const std::string& text,
                                     std::initializer_list<E> choices) {
  std::vector<std::string> names;
  for (E c : choices) {
    if (text == to_string(c)) return c;
    names.emplace_back(to_string(c));
  }
  return Unexpected{Error{ErrorCode::InvalidArgument,
                          option + " must be " + one_of(names) + " (got '" + text + "')"}};
}

/// Controller-model options common to every simulating command:
///   --fir T1,T2,...        moving averages (shorthand for --accdec fir:T1,T2,...)
///   --cycle S              interpolation cycle
///   --max-cycles N         refuse longer runs (default 1e8)
///   --accdec SPEC          acc/dec chain, stages joined by '+':
///                          fir:T1,T2 | exp:T | bell:T | const-acc:A  (T s, A mm/s²)
///                          | before:acc=A,jerk=J (S-curve before interpolation)
///   --axis-accdec AX=SPEC  per-axis chain (repeatable), AX a machine axis letter
///   --servo LIST           servo of every axis: kv=1/s,ff=0..1[,aff=0..1,kp=1/s,ti=s,td=s]
///   --axis-servo AX=LIST   per-axis servo override (repeatable)
struct SmoothingOptions {
  std::vector<double> fir = {0.1, 0.064};  ///< s
  double cycle = 0.001;                    ///< s
  std::string accdec;
  std::vector<std::string> axis_accdec;
  std::string servo;
  std::vector<std::string> axis_servo;
  double max_cycles = 1e8;
  double tolerance_mm = 0.01;         ///< planned scheme: tip blend tolerance
  double rotary_tolerance_deg = 0.1;  ///< planned scheme: rotary/orientation tolerance
  CLI::Option* fir_opt = nullptr;
  void add_to(CLI::App& app);
  /// Only --accdec, --axis-accdec, --servo, --axis-servo, --max-cycles (a command with its
  /// own --fir/--cycle, e.g. sweep).
  void add_controller_to(CLI::App& app);
  /// The shared chain they describe (--accdec, else --fir), validated.
  [[nodiscard]] Result<smoothing::FilterConfig> filter() const;
  /// Chains and servos for a machine (axis letters from its axis names), validated.
  [[nodiscard]] Result<SimConfig> sim_config(const kinematics::Machine& m) const;
  /// One-line description for reports, e.g. "fir:0.1,0.064; C=exp:0.03; servo kv=30".
  [[nodiscard]] std::string describe() const;
  /// The options as the library's request (run::resolve_sim_config resolves it).
  [[nodiscard]] run::ControllerSpec spec() const;
  /// An error of resolving spec() in the CLI's words: a setting's error led by its option
  /// ("--axis-accdec C=exp:0: ..."), the others as in_cli_terms.
  [[nodiscard]] Error in_cli_terms_of(Error e) const;
};

/// --machine NAME|FILE: a built-in name, or a path ending in .toml (or containing '/') to a
/// machine description file.
struct MachineOptions {
  std::string machine = "paper-bc";
  void add_to(CLI::App& app);
  [[nodiscard]] Result<kinematics::Machine> resolve() const;
};

/// --branch --pole-tol: how tool orientations are solved by inverse kinematics (the branch a
/// control prefers, the pole tolerance).
struct IkChoiceOptions {
  std::string branch = "continuity";
  double pole_tol = 1e-7;  ///< deg
  void add_to(CLI::App& app);
  /// IK options from --branch and --pole-tol (travel checked), validated.
  [[nodiscard]] Result<kinematics::IkOptions> ik() const;
};

/// Schemes from --scheme mcs|wcs|both.
[[nodiscard]] Result<std::vector<smoothing::Scheme>> parse_schemes(const std::string& text);

}  // namespace rotsync::cli
