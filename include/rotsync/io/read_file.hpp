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

/// A file's bytes in storage that was not cleared first (`read_regular_file_bytes`).
struct FileBytes {
  std::unique_ptr<char[]> data;
  std::size_t size = 0;
  [[nodiscard]] std::string_view view() const { return {data.get(), size}; }
};

/// `read_regular_file` for a large input read once (an NC program): the same checks and
/// errors, the bytes read straight into fresh storage (no clearing of it first, no copy,
/// huge pages asked for: a fresh process pays for every page it first writes).
[[nodiscard]] Result<FileBytes> read_regular_file_bytes(const std::filesystem::path& file,
                                                        std::uint64_t cap = k_max_input_bytes,
                                                        std::string_view what = {});

/// Why `mode` (an st_mode) is not a regular file ("is a directory", ...); empty if it is.
[[nodiscard]] std::string not_regular_reason(unsigned mode);

}  // namespace rotsync::io
