#include "rotsync/io/read_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>
#include <utility>

#include "rotsync/path_storage.hpp"

namespace rotsync::io {
namespace {

/// Closes a descriptor on every path out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string bytes_text(std::uint64_t n) {
  const auto x = static_cast<double>(n);
  if (n >= (std::uint64_t{1} << 30))
    return fmt::format("{} bytes ({:.3g} GiB)", n, x / 1073741824.0);
  if (n >= (std::uint64_t{1} << 20)) return fmt::format("{} bytes ({:.3g} MiB)", n, x / 1048576.0);
  return fmt::format("{} bytes", n);
}

}  // namespace

std::string not_regular_reason(unsigned mode) {
  if (S_ISREG(mode)) return {};
  if (S_ISDIR(mode)) return "is a directory, not a file";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(mode)) return "is a character device, not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

namespace {

// --- The SIGBUS guard of mapped inputs ---------------------------------------------------
// A page of a mapped file beyond its end (the file truncated after it was mapped) raises
// SIGBUS when read. The live mappings are kept in fixed slots the handler reads without
// locks; an address in none of them goes to the disposition there was before.

constexpr int k_map_slots = 16;
constexpr std::size_t k_name_bytes = 1024;

struct LiveMap {
  std::atomic<bool> used{false};
  std::atomic<std::uintptr_t> lo{0}, hi{0};  ///< [lo, hi): the mapping; 0: none yet
  char name[k_name_bytes] = {};
};

LiveMap g_maps[k_map_slots];
std::atomic<void (*)() noexcept> g_cleanup{nullptr};
struct sigaction g_previous {};
std::once_flag g_guard_once;
bool g_guard_ok = false;

void write_all(const char* p, std::size_t n) noexcept {
  while (n > 0) {
    const ssize_t w = ::write(2, p, n);
    if (w <= 0) return;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

extern "C" void on_sigbus(int sig, siginfo_t* info, void* context) {
  const auto a = reinterpret_cast<std::uintptr_t>(info ? info->si_addr : nullptr);
  for (const LiveMap& m : g_maps) {
    const std::uintptr_t lo = m.lo.load(std::memory_order_acquire);
    if (lo == 0 || a < lo || a >= m.hi.load(std::memory_order_acquire)) continue;
    static constexpr char k_head[] = "rotsync: error: cannot read '";
    static constexpr char k_tail[] = "': it was truncated while being read\n";
    write_all(k_head, sizeof k_head - 1);
    write_all(m.name, ::strnlen(m.name, k_name_bytes));
    write_all(k_tail, sizeof k_tail - 1);
    if (auto* cleanup = g_cleanup.load()) cleanup();
    ::_exit(exit_status(ErrorCode::Io));
  }
  // Not a mapped input's: as without this handler.
  if ((g_previous.sa_flags & SA_SIGINFO) && g_previous.sa_sigaction) {
    g_previous.sa_sigaction(sig, info, context);
  } else if (g_previous.sa_handler != SIG_DFL && g_previous.sa_handler != SIG_IGN) {
    g_previous.sa_handler(sig);
  } else {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}

bool install_guard() {
  std::call_once(g_guard_once, [] {
    struct sigaction sa {};
    sa.sa_sigaction = on_sigbus;
    sa.sa_flags = SA_SIGINFO | SA_NODEFER;
    sigemptyset(&sa.sa_mask);
    g_guard_ok = ::sigaction(SIGBUS, &sa, &g_previous) == 0;
  });
  return g_guard_ok;
}

/// A free slot for the mapping [p, p + n) of `file`, or -1 (then the file is read instead).
int claim_slot(const void* p, std::size_t n, const std::filesystem::path& file) {
  if (!install_guard()) return -1;
  for (int i = 0; i < k_map_slots; ++i) {
    LiveMap& m = g_maps[i];
    bool expected = false;
    if (!m.used.compare_exchange_strong(expected, true)) continue;
    const std::string& name = file.native();
    const std::size_t k = std::min(name.size(), k_name_bytes - 1);
    std::memcpy(m.name, name.data(), k);
    m.name[k] = '\0';
    m.hi.store(reinterpret_cast<std::uintptr_t>(p) + n, std::memory_order_release);
    m.lo.store(reinterpret_cast<std::uintptr_t>(p), std::memory_order_release);
    return i;
  }
  return -1;
}

void release_slot(int i) {
  LiveMap& m = g_maps[i];
  m.lo.store(0, std::memory_order_release);
  m.hi.store(0, std::memory_order_release);
  m.used.store(false, std::memory_order_release);
}

}  // namespace

/// How read_file.cpp fills a FileBytes: with bytes read, or with a mapping.
struct FileBytesAccess {
  static void own(FileBytes& b, std::unique_ptr<char[]> data, std::size_t size) {
    b.owned_ = std::move(data);
    b.data_ = b.owned_.get();
    b.size_ = size;
  }
  static void map(FileBytes& b, const void* p, std::size_t size, int slot) {
    b.owned_.reset();
    b.data_ = static_cast<const char*>(p);
    b.size_ = size;
    b.slot_ = slot;
  }
};

FileBytes& FileBytes::operator=(FileBytes&& o) noexcept {
  if (this != &o) {
    unmap();
    owned_ = std::move(o.owned_);
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
    slot_ = std::exchange(o.slot_, -1);
  }
  return *this;
}

FileBytes::~FileBytes() { unmap(); }

void FileBytes::unmap() noexcept {
  if (slot_ >= 0) {
    ::munmap(const_cast<char*>(data_), size_);
    release_slot(slot_);  // after the unmapping: no fault in it can come later
    slot_ = -1;
  }
}

void on_input_truncated(void (*cleanup)() noexcept) noexcept { g_cleanup.store(cleanup); }

namespace {

/// Storage of a `FileBytes` as the reading loop grows it (uncleared, preserving the bytes).
struct BytesBuffer {
  std::unique_ptr<char[]> bytes;
  std::size_t n = 0, capacity = 0;
  void resize(std::size_t size) {
    if (size > capacity) {
      std::unique_ptr<char[]> grown(new char[size]);
      if (n > 0) std::memcpy(grown.get(), bytes.get(), n);
      bytes = std::move(grown);
      capacity = size;
      advise_huge_pages(bytes.get(), capacity);
    }
    n = size;
  }
  [[nodiscard]] std::size_t size() const { return n; }
  [[nodiscard]] char* data() const { return bytes.get(); }
};

Unexpected refusal(const std::filesystem::path& file, std::string_view what,
                   const std::string& why) {
  return fail(ErrorCode::Io, fmt::format("cannot read {}'{}': {}", what, file.string(), why));
}

/// `file` opened for reading, a regular file of at most `cap` bytes (its size from fstat).
Result<std::uint64_t> open_regular(const std::filesystem::path& file, std::uint64_t cap,
                                   std::string_view what, Fd& f) {
  const auto refuse = [&](const std::string& why) { return refusal(file, what, why); };
  // O_NONBLOCK: opening a FIFO without a writer would wait for one; it is refused below.
  f.fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (f.fd < 0) return refuse(std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) return refuse(std::strerror(errno));
  if (const std::string why = not_regular_reason(st.st_mode); !why.empty()) return refuse(why);
  const auto size = static_cast<std::uint64_t>(std::max<off_t>(st.st_size, 0));
  if (size > cap) {
    return refuse(
        fmt::format("is {}, more than the limit of {}", bytes_text(size), bytes_text(cap)));
  }
  return size;
}

/// Read the regular file `file` (at most `cap` bytes), opened in `f` with the size fstat gave,
/// into `text` (a std::string or a BytesBuffer: `resize` keeping its bytes, `size`, `data`).
template <class Text>
Result<void> read_opened(const std::filesystem::path& file, std::uint64_t cap,
                         std::string_view what, const Fd& f, std::uint64_t size, Text& text) {
  const auto refuse = [&](const std::string& why) { return refusal(file, what, why); };
  // Room for the growth check below too: reading a file of the size fstat gave then ends
  // without moving the text (a copy of all of it, and as many fresh pages again).
  text.resize(static_cast<std::size_t>(std::min<std::uint64_t>(cap + 1, size + 4096)));
  text.resize(static_cast<std::size_t>(size));
  std::size_t got = 0;
  constexpr std::size_t k_chunk = std::size_t{1} << 20;
  while (true) {
    if (got == text.size()) {
      // At the size fstat gave: the file may have grown since; read on, within the cap.
      if (text.size() >= cap + 1) {
        return refuse(fmt::format("grew beyond the limit of {} while being read", bytes_text(cap)));
      }
      text.resize(static_cast<std::size_t>(
          std::min<std::uint64_t>(cap + 1, static_cast<std::uint64_t>(text.size()) + 4096)));
    }
    const std::size_t want = std::min(k_chunk, text.size() - got);
    const ssize_t n = ::read(f.fd, text.data() + got, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      return refuse(std::strerror(errno));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  text.resize(got);
  return {};
}

/// Read the regular file `file` (at most `cap` bytes) into `text`, as read_opened.
template <class Text>
Result<void> read_into(const std::filesystem::path& file, std::uint64_t cap, std::string_view what,
                       Text& text) {
  Fd f;
  auto size = open_regular(file, cap, what, f);
  if (!size) return Unexpected{size.error()};
  return read_opened(file, cap, what, f, *size, text);
}

}  // namespace

Result<std::string> read_regular_file(const std::filesystem::path& file, std::uint64_t cap,
                                      std::string_view what) {
  std::string text;
  ROTSYNC_TRY(read_into(file, cap, what, text));
  return text;
}

Result<FileBytes> read_regular_file_bytes(const std::filesystem::path& file, std::uint64_t cap,
                                          std::string_view what) {
  Fd f;
  auto size = open_regular(file, cap, what, f);
  if (!size) return Unexpected{size.error()};
  FileBytes out;
  if (*size >= k_map_min_bytes) {
    // Mapped, its pages entered at once (MAP_POPULATE: one pass, not a fault per page).
    const auto n = static_cast<std::size_t>(*size);
    void* p = ::mmap(nullptr, n, PROT_READ, MAP_PRIVATE | MAP_POPULATE, f.fd, 0);
    if (p != MAP_FAILED) {
      const int slot = claim_slot(p, n, file);
      if (slot >= 0) {
        FileBytesAccess::map(out, p, n, slot);
        return out;
      }
      ::munmap(p, n);
    }
    // (No mapping: read as a small file.)
  }
  BytesBuffer buf;
  ROTSYNC_TRY(read_opened(file, cap, what, f, *size, buf));
  FileBytesAccess::own(out, std::move(buf.bytes), buf.n);
  return out;
}

}  // namespace rotsync::io
