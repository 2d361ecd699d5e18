#pragma once
// The one helper of every test that runs the rotsync CLI (or another program): a scratch
// directory per test, the CLI's exit status, standard output and error, and file reading.
// ROTSYNC_CLI_PATH is defined by tests/CMakeLists.txt.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

namespace rotsync::test {

namespace fs = std::filesystem;

/// The whole file as bytes ("" if it cannot be read).
inline std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// `s` quoted for /bin/sh.
inline std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

/// The CLI's path, quoted for the shell.
inline std::string cli() { return shell_quote(ROTSYNC_CLI_PATH); }

/// Run a shell command line; its exit status, or -1 if it was killed by a signal.
inline int run_shell(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/// A new empty directory under the system's temporary directory, unique per process and
/// object, removed with everything in it when the object goes.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    static std::atomic<int> counter{0};
    path_ = fs::temp_directory_path() / ("rotsync_test_" + name + "_" + std::to_string(::getpid()) +
                                         "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  /// `path() / name` as a string, for command lines.
  std::string str(const std::string& name = "") const {
    return (name.empty() ? path_ : path_ / name).string();
  }
  /// Write `text` to `path() / name` (bytes as given); the file's path.
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream f(p, std::ios::binary);
    f << text;
    return p;
  }

 private:
  fs::path path_;
};

/// A TempDir named after the running GoogleTest test (include <gtest/gtest.h> first).
#define ROTSYNC_TEST_DIR()                                                           \
  ::rotsync::test::TempDir(std::string(::testing::UnitTest::GetInstance()            \
                                           ->current_test_info()->test_suite_name()) + \
                           "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name())

struct CliRun {
  int status = -1;  ///< exit status (-1 if killed by a signal)
  std::string out, err;
};

/// Run `rotsync ARGS` (ARGS: a shell command line, so quote paths with spaces) and collect
/// its exit status and outputs. With `cwd`, the CLI runs in that directory, so that its
/// messages name files as given (relative).
inline CliRun run_cli(const std::string& args, const fs::path& cwd = {}) {
  const TempDir io("cli_io");
  std::string cmd;
  if (!cwd.empty()) cmd = "cd " + shell_quote(cwd.string()) + " && ";
  cmd += cli() + " " + args + " >" + shell_quote(io.str("out")) + " 2>" + shell_quote(io.str("err"));
  CliRun r;
  r.status = run_shell(cmd);
  r.out = slurp(io / "out");
  r.err = slurp(io / "err");
  return r;
}

/// Regular files under `dir` (recursively); 0 if it does not exist.
inline int files_in(const fs::path& dir) {
  if (!fs::exists(dir)) return 0;
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  return n;
}

}  // namespace rotsync::test
