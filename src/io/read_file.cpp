#include "rotsync/io/read_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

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

/// Storage of a `FileBytes` as the reading loop grows it (uncleared, preserving the bytes).
struct BytesBuffer {
  FileBytes& out;
  std::size_t capacity = 0;
  void resize(std::size_t n) {
    if (n > capacity) {
      std::unique_ptr<char[]> grown(new char[n]);
      if (out.size > 0) std::memcpy(grown.get(), out.data.get(), out.size);
      out.data = std::move(grown);
      capacity = n;
      advise_huge_pages(out.data.get(), capacity);
    }
    out.size = n;
  }
  [[nodiscard]] std::size_t size() const { return out.size; }
  [[nodiscard]] char* data() const { return out.data.get(); }
};

/// Read the regular file `file` (at most `cap` bytes) into `text` (a std::string or a
/// BytesBuffer: `resize` keeping its bytes, `size`, `data`).
template <class Text>
Result<void> read_into(const std::filesystem::path& file, std::uint64_t cap, std::string_view what,
                       Text& text) {
  auto refuse = [&](const std::string& why) {
    return fail(ErrorCode::Io, fmt::format("cannot read {}'{}': {}", what, file.string(), why));
  };
  // O_NONBLOCK: opening a FIFO without a writer would wait for one; it is refused below.
  Fd f{::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY)};
  if (f.fd < 0) return refuse(std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) return refuse(std::strerror(errno));
  if (const std::string why = not_regular_reason(st.st_mode); !why.empty()) return refuse(why);
  const auto size = static_cast<std::uint64_t>(std::max<off_t>(st.st_size, 0));
  if (size > cap) {
    return refuse(
        fmt::format("is {}, more than the limit of {}", bytes_text(size), bytes_text(cap)));
  }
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

}  // namespace

Result<std::string> read_regular_file(const std::filesystem::path& file, std::uint64_t cap,
                                      std::string_view what) {
  std::string text;
  ROTSYNC_TRY(read_into(file, cap, what, text));
  return text;
}

Result<FileBytes> read_regular_file_bytes(const std::filesystem::path& file, std::uint64_t cap,
                                          std::string_view what) {
  FileBytes out;
  BytesBuffer buf{out};
  ROTSYNC_TRY(read_into(file, cap, what, buf));
  return out;
}

}  // namespace rotsync::io
