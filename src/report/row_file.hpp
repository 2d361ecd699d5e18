#pragma once
// The streaming part every per-cycle series writer shares (SeriesWriter, LinuxcncLogWriter):
// keep every n-th row; rows are collected as values in blocks of NpzWriter::k_block, and each
// full block goes to a second thread that formats it as CSV text (64 KiB writes) or hands it
// to NpzWriter, so that the simulating thread only copies values; the file appears only at
// commit. Private to report/.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/report/series.hpp"

namespace rotsync::report::detail {

/// Columns a row may have (SeriesWriter's with the servo columns).
inline constexpr std::size_t k_max_row_columns = 28;
/// A %.9f of the largest double has 309 integer digits: 330 characters bound any field.
inline constexpr std::size_t k_max_field = 330;
inline constexpr std::size_t k_max_row = k_max_row_columns * (k_max_field + 1) + 1;

/// How a CSV column prints its value (printf conventions, correctly rounded).
enum class ColumnFormat : std::uint8_t {
  Fixed6,       ///< %.6f
  Fixed9,       ///< %.9f
  General9,     ///< %.9g
  Scientific9,  ///< %.9e
  Integer,      ///< the value as an integer (an NC line number)
};

/// The text of each column's last value: a column whose value repeats (an axis that does not
/// move, the line of a long block) is copied, not formatted again.
struct FieldCache {
  static constexpr std::size_t k_text = 32;  ///< longer fields are formatted every time
  struct Field {
    std::uint64_t bits = 0;
    std::uint8_t size = 0;  ///< 0: nothing cached
    char text[k_text];
  };
  Field field[k_max_row_columns];
};

/// One CSV row of `n` values at `p` (room for k_max_row characters plus FieldCache::k_text),
/// comma-separated, with '\n'; returns the end.
char* format_values(char* p, const double* v, const ColumnFormat* formats, std::size_t n,
                    FieldCache& cache);

class RowFile {
 public:
  /// `dir`/`stem`.csv or .npz as `options` says (nothing for SeriesFormat::None), with the
  /// CSV header line `header` and `formats`, or the .npz entries `columns` (as many, at most
  /// k_max_row_columns). \return InvalidArgument for every < 1, Io naming the file.
  [[nodiscard]] static Result<RowFile> open(const std::filesystem::path& dir, std::string_view stem,
                                            const SeriesOptions& options, const std::string& header,
                                            std::vector<std::string> columns,
                                            std::vector<ColumnFormat> formats);
  /// The same for a file named in full (its format given).
  [[nodiscard]] static Result<RowFile> open_file(const std::filesystem::path& file,
                                                 SeriesFormat format, std::size_t every,
                                                 const std::string& header,
                                                 std::vector<std::string> columns,
                                                 std::vector<ColumnFormat> formats);
  RowFile();
  RowFile(RowFile&&) noexcept;
  RowFile& operator=(RowFile&&) noexcept;
  ~RowFile();

  /// Keep the row if it is the first or an every-th one: `values(v)` writes its values in
  /// column order at `v`.
  template <class Values>
  void add(Values&& values) {
    if (row_ == nullptr) return;  // nothing is written
    if (skip_ != 0) {
      --skip_;
      return;
    }
    skip_ = every_ - 1;
    values(row_);
    row_ += columns_;
    if (row_ == block_end_) hand_over();
  }
  /// Finish the file and rename it into place. \return Io naming the file.
  [[nodiscard]] Result<void> commit();
  /// The file's name relative to its directory; "" when nothing is written.
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

  struct Sink;  ///< the file, its blocks and its thread (series_rows.cpp)

 private:
  void hand_over();  ///< the block is full: to the sink, and a free one back
  std::unique_ptr<Sink> sink_;
  double* row_ = nullptr;  ///< where the next row's values go; null: nothing is written
  double* block_end_ = nullptr;
  std::size_t columns_ = 0, every_ = 1, skip_ = 0;
  std::string name_;
};

}  // namespace rotsync::report::detail
