#pragma once
// The streaming part every per-cycle series writer shares (SeriesWriter, LinuxcncLogWriter):
// keep every n-th row; CSV rows formatted in place into one buffer written in 64 KiB chunks,
// or .npz rows handed to NpzWriter; the file appears only at commit. Private to report/.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/npz.hpp"
#include "rotsync/report/series.hpp"

namespace rotsync::report::detail {

/// Columns a row may have (SeriesWriter's with the servo columns).
inline constexpr std::size_t k_max_row_columns = 28;
/// A %.9f of the largest double has 309 integer digits: 330 characters bound any field.
inline constexpr std::size_t k_max_field = 330;
inline constexpr std::size_t k_max_row = k_max_row_columns * (k_max_field + 1) + 1;

class RowFile {
 public:
  /// `dir`/`stem`.csv or .npz as `options` says (nothing for SeriesFormat::None), with the
  /// CSV header line `header` or the .npz entries `columns` (at most k_max_row_columns).
  /// \return InvalidArgument for every < 1, Io naming the file.
  [[nodiscard]] static Result<RowFile> open(const std::filesystem::path& dir, std::string_view stem,
                                            const SeriesOptions& options, const std::string& header,
                                            std::vector<std::string> columns);
  /// The same for a file named in full (its format given).
  [[nodiscard]] static Result<RowFile> open_file(const std::filesystem::path& file,
                                                 SeriesFormat format, std::size_t every,
                                                 const std::string& header,
                                                 std::vector<std::string> columns);

  /// Keep the row if it is the first or an every-th one: `format(p)` writes its CSV text at
  /// `p` (room for k_max_row characters) and returns the end; `values(v)` its values in
  /// column order (room for k_max_row_columns).
  template <class Format, class Values>
  void add(Format&& format, Values&& values) {
    if (count_++ % every_ != 0) return;
    if (csv_) {
      used_ = static_cast<std::size_t>(format(buf_.data() + used_) - buf_.data());
      if (used_ >= k_flush) flush();
    } else if (npz_) {
      double v[k_max_row_columns];
      values(v);
      npz_->add_row(v);
    }
  }
  /// Finish the file and rename it into place. \return Io naming the file.
  [[nodiscard]] Result<void> commit();
  /// The file's name relative to its directory; "" when nothing is written.
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

 private:
  static constexpr std::size_t k_flush = std::size_t{1} << 16;  // 64 KiB writes
  void flush();
  std::string name_;
  std::size_t every_ = 1, count_ = 0;
  std::optional<AtomicFile> csv_;
  std::string buf_;
  std::size_t used_ = 0;
  std::optional<NpzWriter> npz_;
};

}  // namespace rotsync::report::detail
