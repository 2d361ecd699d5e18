#pragma once
/// \file read_file.hpp
/// The one way the library reads an input file: a regular file whose size (from `fstat`,
/// before anything is allocated) is within a cap, read in bounded chunks. A directory, a
/// device, a FIFO or a socket is refused with the reason, and so is a file larger than the
/// cap (a 2 GB sparse file, /dev/zero), or one that grows beyond it while being read.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "rotsync/error.hpp"

namespace rotsync::io {

/// Largest input file by default (NC programs, logs, result series): 1 GiB.
inline constexpr std::uint64_t k_max_input_bytes = std::uint64_t{1} << 30;
/// Largest configuration file (machine TOML, INI, tool table, JSON specs): 64 MiB.
inline constexpr std::uint64_t k_max_config_bytes = std::uint64_t{64} << 20;

/// The whole of the regular file `file`, at most `cap` bytes. \return ErrorCode::Io
/// "cannot read <what>'<file>': <reason>" (`what`, e.g. "log ", names the kind of file);
/// the reason is the system's ("No such file or directory"), "is a directory", "is a FIFO
/// (named pipe), not a regular file", or "is 2147483648 bytes, more than the limit of ...".
[[nodiscard]] Result<std::string> read_regular_file(const std::filesystem::path& file,
                                                    std::uint64_t cap = k_max_input_bytes,
                                                    std::string_view what = {});

/// A file's bytes (`read_regular_file_bytes`): a large file's mapped from the system's file
/// cache (no fresh storage to clear, no copy), a small one's read into storage that was not
/// cleared first. Move-only; the view lives as long as the object.
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(FileBytes&& o) noexcept { *this = std::move(o); }
  FileBytes& operator=(FileBytes&& o) noexcept;
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes();
  [[nodiscard]] std::string_view view() const { return {data_, size_}; }
  /// Whether the bytes are the file's mapping (else a copy read into memory).
  [[nodiscard]] bool mapped() const { return slot_ >= 0; }

 private:
  friend struct FileBytesAccess;
  void unmap() noexcept;
  std::unique_ptr<char[]> owned_;  ///< the bytes read (not mapped)
  const char* data_ = nullptr;     ///< owned_, or the mapping
  std::size_t size_ = 0;
  int slot_ = -1;  ///< its entry among the live mappings (the SIGBUS guard), -1: not mapped
};

/// Files from this size on are mapped rather than read (`FileBytes`).
inline constexpr std::uint64_t k_map_min_bytes = std::uint64_t{1} << 20;

/// `read_regular_file` for a large input read once (an NC program): the same checks and
/// errors; the bytes mapped (from k_map_min_bytes on: a fresh process pays for every page of
/// fresh storage it first writes, a third of reading a large program), else read straight
/// into fresh storage (no clearing of it first, no copy, huge pages asked for).
/// A mapped file that is truncated while its bytes are read makes the system raise SIGBUS:
/// the process then writes "rotsync: error: cannot read '<file>': it was truncated while
/// being read" to standard error, calls the `on_input_truncated` function and exits with
/// exit_status(ErrorCode::Io). A file that grows while mapped is read at its size when opened.
[[nodiscard]] Result<FileBytes> read_regular_file_bytes(const std::filesystem::path& file,
                                                        std::uint64_t cap = k_max_input_bytes,
                                                        std::string_view what = {});

/// The function called, from the SIGBUS handler, before the process exits on a truncated
/// mapped input (e.g. removing the temporaries of unfinished outputs): async-signal-safe.
void on_input_truncated(void (*cleanup)() noexcept) noexcept;

/// Why `mode` (an st_mode) is not a regular file ("is a directory", ...); empty if it is.
[[nodiscard]] std::string not_regular_reason(unsigned mode);

}  // namespace rotsync::io
