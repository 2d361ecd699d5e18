// rotsync command-line tool: parses options, calls the library, writes files.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "commands/commands.hpp"
#include "rotsync/io/read_file.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/version.hpp"

namespace {

extern "C" void on_signal(int sig) {
  rotsync::report::remove_pending_temporaries();
  _exit(128 + sig);
}

/// Edit distance (insertions, deletions, substitutions), for "did you mean".
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

/// The closest of `names` to `word` if it is a likely typo (distance <= 2), else "".
std::string closest(const std::string& word, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = 3;
  for (const auto& n : names) {
    const std::size_t d = distance(word, n);
    if (d < best_d) best_d = d, best = n;
  }
  return best;
}

/// Suggestions for the words a parse did not expect: options of the chosen command (or of
/// the tool), and command names.
std::string did_you_mean(const CLI::App& app, const std::vector<std::string>& extras) {
  const CLI::App* cmd = &app;
  for (const CLI::App* s : app.get_subcommands()) cmd = s;
  std::vector<std::string> names;
  for (const CLI::Option* o : cmd->get_options()) {
    for (const auto& l : o->get_lnames()) names.push_back("--" + l);
  }
  std::vector<std::string> commands;
  for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(s->get_name());
  }
  std::string out;
  for (const auto& e : extras) {
    const std::string word = e.substr(0, e.find('='));
    const std::string hint = closest(word, word.rfind("--", 0) == 0 ? names : commands);
    if (!hint.empty()) out += "Did you mean '" + hint + "' (for '" + word + "')?\n";
  }
  return out;
}

std::string version_text() {
  return fmt::format("rotsync {} (C++20, {} {}.{}, CLI11 {}, {} build{})", rotsync::k_version,
#if defined(__clang__)
                     "clang", __clang_major__, __clang_minor__,
#elif defined(__GNUC__)
                     "gcc", __GNUC__, __GNUC_MINOR__,
#else
                     "compiler", 0, 0,
#endif
                     CLI11_VERSION,
#ifdef NDEBUG
                     "release",
#else
                     "debug",
#endif
                     rotsync::report::plots_available() ? ", PLplot figures" : ", no PLplot");
}

/// The commands by name. Declaring a command's options is most of a start's cost
/// (docs/benchmarks.md), so only the command the line names is declared.
struct Command {
  const char* name;
  void (*add)(CLI::App&, rotsync::cli::Action&);
};
constexpr Command k_commands[] = {{"reversal", rotsync::cli::add_reversal_command},
                                  {"identify", rotsync::cli::add_identify_command},
                                  {"machines", rotsync::cli::add_machines_command},
                                  {"singularity", rotsync::cli::add_singularity_command},
                                  {"analyze", rotsync::cli::add_analyze_command},
                                  {"sweep", rotsync::cli::add_sweep_command},
                                  {"tradeoff", rotsync::cli::add_tradeoff_command},
                                  {"report", rotsync::cli::add_report_command},
                                  {"surface", rotsync::cli::add_surface_command},
                                  {"plot", rotsync::cli::add_plot_command},
                                  {"generate", rotsync::cli::add_generate_command},
                                  {"simulate", rotsync::cli::add_simulate_command},
                                  {"compensate", rotsync::cli::add_compensate_command}};

/// Whether `c` is declared for this command line: the one command it starts with; none for
/// `--version` alone; every one otherwise (the tool's help, its usage, "did you mean").
bool declared(const Command& c, int argc, char** argv) {
  const std::string first = argc > 1 ? argv[1] : "";
  if (argc == 2 && first == "--version") return false;
  const bool named = std::any_of(std::begin(k_commands), std::end(k_commands),
                                 [&](const Command& k) { return first == k.name; });
  return !named || first == c.name;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);
  // A mapped NC program truncated while it is read: its unfinished outputs go too.
  rotsync::io::on_input_truncated(rotsync::report::remove_pending_temporaries);

  CLI::App app{
      "rotsync: virtual test bench for the dynamic synchronisation error of rotary "
      "and linear axes on five-axis machine tools",
      "rotsync"};  // usage names the tool, not the path it was started by
  // A function: the text loads the figure libraries (plots_available), for --version only.
  app.set_version_flag("--version", std::function<std::string()>(version_text));
  app.require_subcommand(0, 1);
  rotsync::cli::Action action;
  for (const Command& c : k_commands) {
    if (declared(c, argc, argv)) c.add(app, action);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ValidationError& e) {  // a bad value: bad input, one line naming the flag
    std::fprintf(stderr, "rotsync: error: %s\n", rotsync::cli::printable(e.what()).c_str());
    return rotsync::cli::k_exit_input;
  } catch (const CLI::ConversionError& e) {
    std::fprintf(stderr, "rotsync: error: %s\n", rotsync::cli::printable(e.what()).c_str());
    return rotsync::cli::k_exit_input;
  } catch (const CLI::ParseError& e) {
    std::string hint;
    if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
      hint = did_you_mean(app, app.remaining(true));
    }
    std::fprintf(stderr, "rotsync: error: %s\n%sRun 'rotsync --help' for usage.\n", e.what(),
                 hint.c_str());
    return rotsync::cli::k_exit_usage;
  }
  if (!action) {  // no command: usage on stderr, exit 1 (as other tools do)
    std::fputs(app.help().c_str(), stderr);
    return rotsync::cli::k_exit_usage;
  }
  return action();
}
