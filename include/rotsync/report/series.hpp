#pragma once
/// \file series.hpp
/// Time series of a simulation: one row per cycle (or per `every` cycles). Columns (units in
/// the names):
/// t_s, s_ref_mm, <axis>_ref_(mm|deg) ×5, <axis>_cmd_(mm|deg) ×5, tip_x_mm, tip_y_mm,
/// tip_z_mm (WCS, FK of the commands), contour_error_mm (signed), distance_mm; with
/// `actual` (a servo model ran) also <axis>_act_(mm|deg) ×5, tip_act_x_mm, tip_act_y_mm,
/// tip_act_z_mm (FK of the actual axes), contour_error_act_mm, distance_act_mm; last,
/// `line`: the NC line of the path segment nearest to the tool tip (0 if not from a file).
///
/// Formats (docs/series.md):
/// - csv: one header line, then one line per row, fixed digits per column.
/// - npz: numpy's archive of arrays: one stored (uncompressed) `<column>.npy` entry per
///   column, little-endian float64, read by `numpy.load` (and `pandas.DataFrame(dict(...))`)
///   with no custom code. Written with constant memory: rows go to a temporary file in
///   blocks, the archive is assembled column by column at `commit`.
/// - none: nothing is written.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync::report {

enum class SeriesFormat { Csv, Npz, None };

/// "csv", "npz" or "none". \return InvalidArgument naming the allowed values.
[[nodiscard]] Result<SeriesFormat> parse_series_format(std::string_view text);
[[nodiscard]] std::string_view to_string(SeriesFormat f) noexcept;

/// What a command writes of each run's time series.
struct SeriesOptions {
  SeriesFormat format = SeriesFormat::Csv;
  std::size_t every = 1;  ///< keep every n-th cycle (the first cycle is always kept), >= 1
};

/// The column names for a machine's axis names; `actual` adds the servo columns.
[[nodiscard]] std::vector<std::string> series_columns(const kinematics::Machine& m,
                                                      bool actual = false);

/// CSV header line (with '\n') for a machine's axis names; `actual` adds the servo columns.
[[nodiscard]] std::string series_header(const kinematics::Machine& m, bool actual = false);

/// Append one CSV row (with '\n') to `out`; `actual` adds the servo columns.
/// Numbers: t_s %.6f, s_ref_mm %.9g, axes and tips %.9f (rotary axes in degrees), errors
/// and distances %.9e (printf conventions; std::to_chars, correctly rounded).
void append_series_row(std::string& out, const Sample& s, bool actual = false);

/// printf's "%.{precision}f" of `x` (precision 0..9), correctly rounded, written at `p`
/// (room for 330 characters); returns the end. The number formatter of every CSV row
/// rotsync writes (std::to_chars, exact integer arithmetic below 1e9).
char* format_fixed(char* p, double x, int precision);

/// The summary.json key that names a series file: "series_csv" for a .csv, "series_npz"
/// for a .npz, "" for no file.
[[nodiscard]] std::string_view series_key(std::string_view file_name) noexcept;

/// The stem of `file` for naming the outputs of a run after it (`simulate_<stem>_mcs.csv`):
/// every byte that is not valid UTF-8 becomes '_', so that the name summary.json holds (JSON
/// is UTF-8) is the name on disk.
[[nodiscard]] std::string output_stem(const std::filesystem::path& file);

/// Streams rows into a file that appears only at `commit` (report/atomic_file.hpp).
/// Thread-compatible: one writer per thread.
class SeriesWriter {
 public:
  /// A CSV writer for `file` (every cycle). `actual`: write the actual-axis columns too (set
  /// it when SimConfig::servo is set).
  [[nodiscard]] static Result<SeriesWriter> open(const std::filesystem::path& file,
                                                 const kinematics::Machine& m, bool actual = false);
  /// A writer of `dir`/`stem`.csv or .npz (or nothing, for SeriesFormat::None).
  [[nodiscard]] static Result<SeriesWriter> open(const std::filesystem::path& dir,
                                                 std::string_view stem,
                                                 const kinematics::Machine& m, bool actual,
                                                 const SeriesOptions& options);
  SeriesWriter(SeriesWriter&&) noexcept;
  SeriesWriter& operator=(SeriesWriter&&) noexcept;
  ~SeriesWriter();

  void add(const Sample& s);
  /// The same for each sample of a block, in order (the simulator's block sink).
  void add_block(std::span<const Sample> samples);
  /// Finish the file and rename it into place. \return Io naming the file.
  [[nodiscard]] Result<void> commit();
  /// The file's name relative to its directory; "" when nothing is written.
  [[nodiscard]] const std::string& file_name() const noexcept;

  struct Impl;

 private:
  explicit SeriesWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// A command's output set completed: the series of each job (`job.series`, a
/// std::optional<SeriesWriter> that is set) committed in job order, `summary` written as
/// summary.json, then `dir` committed.
template <class Jobs>
[[nodiscard]] Result<void> commit_outputs(OutputDir& dir, Jobs& jobs, const std::string& summary) {
  for (auto& job : jobs) ROTSYNC_TRY(job.series->commit());
  ROTSYNC_TRY(write_file_atomic(dir.path() / "summary.json", summary));
  return dir.commit();
}

}  // namespace rotsync::report
