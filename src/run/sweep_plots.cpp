// The heat maps of a sweep drawn by several processes at once: PLplot draws one figure at a
// time per process (global state, not thread-safe), so shares go to copies of this process
// (fork, no exec) made after the runs, once PLplot and its fonts are loaded
// (report::warm_up_plots, while the runs go): a copy starts drawing at once, with none of a
// fresh process's start (loading PLplot's ~40 libraries and fontconfig's configuration was
// most of what a helper process used to cost: docs/scale.md), and ends with _exit, its first
// error sent back on a pipe.
#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/syscall.h>
#include <sys/types.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <optional>
#include <vector>

#include "rotsync/report/plots.hpp"
#include "rotsync/run/sweep.hpp"
#include "spawn_detail.hpp"

namespace rotsync::run {
namespace {

/// pidfd_open's flag for a thread rather than a process (linux/pidfd.h from Linux 6.9 on).
constexpr unsigned k_pidfd_thread = O_EXCL;

/// The ids of this process's other threads (Linux: /proc/self/task); nullopt if unknown.
std::optional<std::vector<pid_t>> other_threads() {
  const auto self = static_cast<pid_t>(::syscall(SYS_gettid));
  std::vector<pid_t> ids;
  std::error_code ec;
  for (std::filesystem::directory_iterator it("/proc/self/task", ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    pid_t id = 0;
    const auto [rest, bad] = std::from_chars(name.data(), name.data() + name.size(), id);
    if (bad != std::errc() || rest != name.data() + name.size()) return std::nullopt;
    if (id != self) ids.push_back(id);
  }
  if (ec) return std::nullopt;
  return ids;
}

/// Whether this thread is, or becomes within `limit`, the only one of the process: waits for
/// each other thread to end (pango's "[pango] FcInit", "FcFontSetMatch" and "FcFontSetSort",
/// which the warm-up starts and which end on their own once their result is handed over), on a
/// pidfd of the thread (pidfd_open with PIDFD_THREAD, Linux 6.9: readable once it has ended).
/// False if one is still there at `limit`, or the kernel cannot wait for a thread.
bool alone_within(std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  for (int round = 0; round < 8; ++round) {  // again, in case one started another
    const auto others = other_threads();
    if (!others) return false;
    if (others->empty()) return true;
    for (const pid_t id : *others) {
      const int fd = static_cast<int>(::syscall(SYS_pidfd_open, id, k_pidfd_thread));
      if (fd < 0) {
        if (errno == ESRCH) continue;  // ended already
        return false;
      }
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      pollfd p{fd, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
      ::close(fd);
      if (ready != 1) return false;
    }
  }
  return false;
}

/// Maps p, p + n, p + 2n, ... (process p's share of n); the first error.
Result<void> draw_share(const std::vector<report::SweepHeatMap>& maps,
                        const std::filesystem::path& dir, std::size_t p, std::size_t n) {
  for (std::size_t k = p; k < maps.size(); k += n) {
    ROTSYNC_TRY(report::write_heatmap(maps[k].map, dir / maps[k].file_base));
  }
  return {};
}

struct Copy {
  pid_t pid = -1;
  int errors = -1;  ///< the read end of the pipe it sends its error on
};

/// A copy of this process that draws share p of n, sends its first error ("CODE MESSAGE") and
/// ends. Only from a process with one thread: the copy has only the calling thread, and a lock
/// another thread held would stay held in it.
Result<Copy> fork_share(const std::vector<report::SweepHeatMap>& maps,
                        const std::filesystem::path& dir, std::size_t p, std::size_t n) {
  int fds[2];
  if (::pipe(fds) != 0) {
    return fail(ErrorCode::Io,
                fmt::format("cannot make a pipe for a heat-map process: {}", std::strerror(errno)));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    return fail(ErrorCode::Io,
                fmt::format("cannot start a heat-map process (fork): {}", std::strerror(e)));
  }
  if (pid == 0) {  // the copy: no destructors, no atexit (the parent's objects are the parent's)
    ::close(fds[0]);
    const auto drawn = draw_share(maps, dir, p, n);
    if (!drawn) {
      const Error& e = drawn.error();
      (void)detail::write_all(fds[1], fmt::format("{} {}", static_cast<int>(e.code), e.message));
    }
    ::_exit(drawn ? 0 : 1);
  }
  ::close(fds[1]);
  return Copy{pid, fds[0]};
}

/// Wait for a copy: the error it sent, or one naming its exit status if it ended otherwise.
std::optional<Error> finish(const Copy& c) {
  const std::string sent = detail::read_all(c.errors);
  ::close(c.errors);
  const int status = detail::wait_for(c.pid);
  int code = 0;
  const auto [rest, ec] = std::from_chars(sent.data(), sent.data() + sent.size(), code);
  if (!sent.empty() && ec == std::errc() && rest < sent.data() + sent.size()) {
    return Error{static_cast<ErrorCode>(code), std::string(rest + 1, sent.data() + sent.size())};
  }
  if (status != 0) {
    return Error{ErrorCode::Io,
                 fmt::format("a heat-map process failed (exit status {}{})", status,
                             status > 128 ? fmt::format(": signal {}", status - 128) : "")};
  }
  return std::nullopt;
}

}  // namespace

Result<void> draw_heatmaps(const std::vector<report::SweepHeatMap>& maps,
                           const std::filesystem::path& dir, unsigned processes) {
  std::size_t n =
      std::min<std::size_t>(std::max(1u, processes), std::max<std::size_t>(1, maps.size()));
  // Not forked while another thread is left (it may hold a lock the copy would need).
  if (n > 1 && !alone_within(std::chrono::seconds(2))) n = 1;
  if (n == 1) {
    return draw_share(maps, dir, 0, 1);
  }
  std::vector<Copy> copies;
  std::optional<Error> first;
  for (std::size_t p = 1; p < n && !first; ++p) {
    auto c = fork_share(maps, dir, p, n);
    if (c)
      copies.push_back(*c);
    else
      first = c.error();
  }
  Result<void> own = first ? Result<void>{} : draw_share(maps, dir, 0, n);
  for (const Copy& c : copies) {  // every copy is waited for
    auto e = finish(c);
    if (e && !first) first = std::move(e);
  }
  ROTSYNC_TRY(own);
  if (first) return Unexpected{std::move(*first)};
  return {};
}

}  // namespace rotsync::run
