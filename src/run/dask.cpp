#include "rotsync/run/dask.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "spawn_detail.hpp"

namespace rotsync::run {
namespace {

// The driver: reads the commands (a JSON array of argv arrays) on stdin, prints one JSON
// object per command on stdout, {"out": ...} or {"error": ...}; exits 3 without
// `distributed`, 4 when the scheduler cannot be reached, 5 when a command failed. The job
// function is defined here (in __main__), so Dask sends it by value.
constexpr const char* k_driver = R"PY(
import json, os, subprocess, sys
def say(**kw):
    sys.stdout.write(json.dumps(kw) + "\n"); sys.stdout.flush()
try:
    import distributed
except ImportError as e:
    say(error="%s cannot import Dask's distributed (Debian: python3-distributed; ROTSYNC_PYTHON names the Python): %s" % (sys.executable, e))
    sys.exit(3)
def job(cmd, cwd):
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd if os.path.isdir(cwd) else None)
    return r.returncode, r.stdout, r.stderr
address, cwd = sys.argv[1], sys.argv[2]
commands = json.load(sys.stdin)
try:
    client = distributed.Client(address, timeout="5s")
except Exception as e:
    say(error="cannot reach the Dask scheduler at %s: %s" % (address, e))
    sys.exit(4)
futures = [client.submit(job, c, cwd, pure=False) for c in commands]
for k, f in enumerate(futures):
    rc, out, err = f.result()
    if rc != 0:
        say(error="job %d (%s) failed on its worker (exit status %d): %s" % (k, " ".join(commands[k]), rc, err.strip()))
        sys.exit(5)
    say(out=out)
client.close()
)PY";

}  // namespace

Result<std::vector<std::string>> run_on_dask(const std::string& address,
                                             const std::vector<std::vector<std::string>>& commands,
                                             const std::filesystem::path& cwd) {
  const char* env = std::getenv("ROTSYNC_PYTHON");
  const std::string python = env && *env ? env : "python3";
  auto child = detail::spawn_with_pipes({python, "-c", k_driver, address, cwd.string()}, true);
  if (!child) {
    return fail(ErrorCode::Unsupported,
                fmt::format("Dask scheduler {}: cannot start '{}' (a Python with Dask's "
                            "python3-distributed is needed; ROTSYNC_PYTHON names it): {}",
                            address, python, child.error().message));
  }
  const nlohmann::json cmds = commands;
  auto sent = detail::write_all(child->input, cmds.dump());
  ::close(child->input);
  child->input = -1;
  std::string text = detail::read_all(child->output);
  ::close(child->output);
  child->output = -1;
  const int status = detail::wait_for(child->pid);
  std::vector<std::string> outs;
  std::string error;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const auto line = nlohmann::json::parse(text.substr(start, end - start), nullptr, false);
    start = end + 1;
    if (!line.is_object()) continue;
    if (line.contains("error")) error = line["error"].get<std::string>();
    if (line.contains("out")) outs.push_back(line["out"].get<std::string>());
  }
  if (!error.empty()) {
    return fail(ErrorCode::Unsupported, fmt::format("Dask scheduler {}: {}", address, error));
  }
  if (status != 0 || !sent || outs.size() != commands.size()) {
    return fail(ErrorCode::Io, fmt::format("Dask scheduler {}: the Dask driver (python3) failed "
                                           "(exit status {}) after {} of {} jobs",
                                           address, status, outs.size(), commands.size()));
  }
  return outs;
}

std::vector<std::string> this_command_line(const std::vector<std::string>& drop) {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::vector<std::string> args;
  for (std::string a; std::getline(in, a, '\0');) args.push_back(a);
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!args.empty() && !ec) args[0] = self.string();
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    bool with_value = false, joined = false;
    for (const auto& d : drop) {
      with_value = with_value || args[i] == d;
      joined = joined || args[i].starts_with(d + "=");
    }
    if (with_value) {
      ++i;  // and its value
    } else if (!joined) {
      out.push_back(args[i]);
    }
  }
  return out;
}

}  // namespace rotsync::run
