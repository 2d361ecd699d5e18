// The heat maps of a sweep drawn by several processes at once: PLplot draws one figure at a
// time per process (global state, not thread-safe), so shares go to helper processes, fresh
// runs of a rotsync binary (posix_spawn: an exec, not a fork of a process that has threads),
// started before the runs so that they load their fonts meanwhile, each sent its share on
// its standard input.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>
#include <iterator>
#include <optional>

#include "rotsync/io/read_file.hpp"
#include "rotsync/report/plots.hpp"
#include "rotsync/run/sweep.hpp"

extern char** environ;

namespace rotsync::run {

namespace {

Error io_error(const std::string& what) {
  return Error{ErrorCode::Io, fmt::format("heat-map helper: {}: {}", what, std::strerror(errno))};
}

/// Write all of `text` to `fd`; EPIPE (the helper died) as an error, not a SIGPIPE.
Result<void> write_all(int fd, const std::string& text) {
  sigset_t pipe_set, old;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old);
  std::size_t done = 0;
  std::optional<Error> e;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      e = io_error("cannot send its heat maps");
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  if (e && errno == EPIPE) {
    const timespec zero{0, 0};
    sigtimedwait(&pipe_set, nullptr, &zero);  // the pending SIGPIPE, consumed
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (e) return Unexpected{std::move(*e)};
  return {};
}

}  // namespace

HeatMapHelpers HeatMapHelpers::start(unsigned processes, const std::filesystem::path& helper) {
  HeatMapHelpers h;
  h.helper_ = helper;
  if (helper.empty()) return h;
  for (unsigned p = 1; p < processes; ++p) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) break;  // fewer helpers: this process draws the rest
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], 0);  // dup2 clears O_CLOEXEC on 0
    std::string exe = helper.string(), verb = "draw-heatmaps", arg = "-";
    char* argv[] = {exe.data(), verb.data(), arg.data(), nullptr};
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[0]);
    if (rc != 0) {
      ::close(fds[1]);
      h.start_error_ = Error{ErrorCode::Io, fmt::format("cannot start the heat-map helper '{}': {}",
                                                        exe, std::strerror(rc))};
      break;
    }
    h.children_.push_back({pid, fds[1]});
  }
  return h;
}

HeatMapHelpers::HeatMapHelpers(HeatMapHelpers&& o) noexcept
    : helper_(std::move(o.helper_)),
      children_(std::move(o.children_)),
      start_error_(std::move(o.start_error_)) {
  o.children_.clear();
}

HeatMapHelpers::~HeatMapHelpers() { (void)finish(); }

Result<void> HeatMapHelpers::finish() {
  std::optional<Error> first;
  for (Child& c : children_) {  // every helper is waited for; one sent nothing draws nothing
    if (c.input >= 0) ::close(c.input);
    c.input = -1;
    int status = 0;
    while (waitpid(c.pid, &status, 0) < 0) {
      if (errno != EINTR) {
        if (!first) first = io_error(helper_.string());
        break;
      }
    }
    if (!first && !(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
      first = Error{ErrorCode::Io, WIFEXITED(status)
                                       ? fmt::format("heat-map helper '{}' failed (exit status {})",
                                                     helper_.string(), WEXITSTATUS(status))
                                       : fmt::format("heat-map helper '{}' killed by signal {}",
                                                     helper_.string(), WTERMSIG(status))};
    }
  }
  children_.clear();
  if (first) return Unexpected{std::move(*first)};
  return {};
}

Result<void> HeatMapHelpers::draw(const std::vector<report::SweepHeatMap>& maps,
                                  const std::filesystem::path& dir) {
  if (start_error_) return Unexpected{*start_error_};
  // Map k to process k % n; process 0 is this one.
  const std::size_t n = std::min(children_.size() + 1, std::max<std::size_t>(1, maps.size()));
  std::vector<std::vector<report::SweepHeatMap>> shares(n);
  for (std::size_t k = 0; k < maps.size(); ++k) {
    report::SweepHeatMap h = maps[k];
    h.file_base = (dir / h.file_base).string();
    shares[k % n].push_back(std::move(h));
  }
  std::optional<Error> first;
  for (std::size_t p = 1; p < n && !first; ++p) {
    Child& c = children_[p - 1];
    if (auto w = write_all(c.input, report::heatmaps_json(shares[p])); !w) first = w.error();
    ::close(c.input);
    c.input = -1;
  }
  for (std::size_t k = 0; k < shares[0].size() && !first; ++k) {
    if (auto w = report::write_heatmap(shares[0][k].map, shares[0][k].file_base); !w)
      first = w.error();
  }
  // A helper's exit status says more than the broken pipe it left.
  if (auto done = finish(); !done) return done;
  if (first) return Unexpected{std::move(*first)};
  return {};
}

Result<std::size_t> draw_heatmap_file(const std::filesystem::path& file) {
  std::string text;
  if (file == "-") {
    report::warm_up_plots();  // the fonts, while the sweep that started us runs
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
    if (text.empty()) return std::size_t{0};  // the sweep failed: nothing to draw
  } else {
    auto t = io::read_regular_file(file);
    if (!t) return Unexpected{t.error()};
    text = std::move(*t);
  }
  auto maps = report::heatmaps_from_json(text, file == "-" ? "standard input" : file.string());
  if (!maps) return Unexpected{maps.error()};
  for (const auto& h : *maps) ROTSYNC_TRY(report::write_heatmap(h.map, h.file_base));
  return maps->size();
}

}  // namespace rotsync::run
