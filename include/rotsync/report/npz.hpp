#pragma once
/// \file npz.hpp
/// numpy's .npz archives of float64 columns: a zip (stored entries) holding one
/// `<name>.npy` (format 1.0, '<f8', 1-D) per column. `numpy.load(file)["t_s"]` reads a
/// column; `pandas.DataFrame(dict(numpy.load(file)))` the table.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/plots.hpp"

namespace rotsync::report {

/// Streams rows of a fixed set of columns with constant memory: rows are buffered in blocks
/// and spilled to an unlinked temporary file beside the target, each column's CRC-32 kept as
/// it goes; `commit` writes the archive (stored zip entries, minizip's layout byte for byte)
/// column by column with no seeks, copying the spilled blocks in the kernel, and renames it
/// into place. Thread-compatible: one writer per thread.
class NpzWriter {
 public:
  [[nodiscard]] static Result<NpzWriter> open(const std::filesystem::path& file,
                                              std::vector<std::string> columns);
  NpzWriter(NpzWriter&& o) noexcept;
  NpzWriter& operator=(NpzWriter&& o) noexcept;
  NpzWriter(const NpzWriter&) = delete;
  NpzWriter& operator=(const NpzWriter&) = delete;
  ~NpzWriter();

  /// One value per column, in the order of `columns`.
  void add_row(const double* values);
  /// `n` rows, row after row (`values[r * columns + c]`).
  void add_rows(const double* values, std::size_t n);
  [[nodiscard]] Result<void> commit();
  [[nodiscard]] std::size_t rows() const noexcept { return rows_; }
  static constexpr std::size_t k_block = 4096;  ///< rows per block

  /// Entries of at least this many bytes get zip64 sizes, local headers at or past this
  /// offset a zip64 offset (as minizip writes them); lowered only by tests.
  std::uint64_t zip64_limit = 0xffffffffULL;

 private:
  NpzWriter() = default;
  void spill();
  AtomicFile file_;
  std::vector<std::string> names_;
  std::vector<double> block_;       ///< column-major: block_[c * k_block + i]
  std::vector<std::uint32_t> crc_;  ///< CRC-32 of each column's spilled values
  std::size_t in_block_ = 0, full_blocks_ = 0, rows_ = 0;
  int spill_ = -1;  ///< the spill file's descriptor
  bool failed_ = false;
};

/// Read an .npz of 1-D float64 (or float32, int64, int32) arrays into a table, columns in
/// archive order. \return Io/Parse naming the file and entry.
[[nodiscard]] Result<Table> read_npz(const std::filesystem::path& file);

}  // namespace rotsync::report
