#pragma once
/// \file log_import.hpp
/// Logged axis data (encoder or controller logs) read through a column mapping, converted to
/// the WCS by forward kinematics and compared with the nominal path: the measured
/// counterpart of `simulate` (Fig. 4 of the paper). This is an edge module: it reads files.
///
/// A log is a text table, comma-, semicolon- or whitespace-separated (tab included), with an
/// optional header line; lines starting with '#' and blank lines are skipped, and so is a
/// UTF-8 byte-order mark. A preamble before the header (lines such as `Trace: Session 1`) is
/// skipped: the header is the first line that holds every mapped column name (with columns
/// mapped by number, the first line whose fields are all numbers starts the data), unless
/// `skip_rows` says how many lines to skip. Unless the separator is a comma, a comma inside a
/// number is its decimal mark (`0,125;10,5`). Each mapped value is converted as
///   internal = sign · scale · raw · unit + offset
/// with `unit` the factor to mm, rad or s, and `offset` in the internal unit (mm, rad, s).

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rotsync/error.hpp"
#include "rotsync/kinematics/machine.hpp"
#include "rotsync/path.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync::analysis {

/// Unit of a logged column.
enum class LogUnit { S, Ms, Us, Mm, Um, Deg, Rad };

/// Factor from the unit to the internal unit (s, mm, rad).
[[nodiscard]] double unit_factor(LogUnit u) noexcept;

/// One mapped column: where it is and how to convert it.
struct ColumnMap {
  std::string column;  ///< header name, or "#N" for the N-th field (1-based)
  LogUnit unit = LogUnit::Mm;
  double sign = 1.0;    ///< +1 or -1
  double scale = 1.0;   ///< extra factor (encoder calibration)
  double offset = 0.0;  ///< added after scaling, internal unit (mm, rad, s)
};

/// Longest sampling period of a log without a time column, s.
inline constexpr double k_max_log_period_s = 10.0;
/// Most lines `LogMapping::skip_rows` may skip.
inline constexpr int k_max_log_skip_rows = 1000000;
/// Largest |value| of a logged or constant axis position once in internal units (mm, rad):
/// 1e9, as NC words (beyond it a value is a unit or scale mistake).
inline constexpr double k_max_log_value = 1e9;
/// Farthest a tool tip may lie from the machine's origin, per coordinate, in `analyze_log`, mm:
/// above what axes within k_max_log_value reach on a machine within its length limits, and
/// near enough that distances to the path are computed without overflow.
inline constexpr double k_max_log_tip_mm = 1e12;

/// Which columns are time, the five machine axes (Axes5 order) and, optionally, the program
/// line; or a fixed sampling period instead of a time column.
struct LogMapping {
  std::optional<ColumnMap> time;  ///< time column; unset: use `period_s`
  /// Sampling period when there is no time column, s, in (0, k_max_log_period_s].
  double period_s = 0.0;
  std::array<ColumnMap, 5> axes{};  ///< X, Y, Z, R1, R2
  std::optional<ColumnMap> line;    ///< program line column (optional)
  /// Axes that were not logged: their value on every row, internal unit (mm, rad). An axis
  /// given here needs no column (its mapping is ignored).
  std::array<std::optional<double>, 5> constant{};
  /// Lines at the top of the file to skip before the header or first data row, in
  /// [0, k_max_log_skip_rows]; unset: a preamble is detected as described above.
  std::optional<int> skip_rows;
};

/// Check a mapping's settings (errors name the field, `Error::field`): without a time column
/// `period_s` in (0, k_max_log_period_s] s; `skip_rows` in [0, k_max_log_skip_rows].
/// `parse_log` and `read_log` check it too.
[[nodiscard]] Result<void> validate(const LogMapping& map);

/// Apply `KEY=VALUE,...` constants (KEY an axis name of `m`, VALUE in mm for linear and
/// degrees for rotary axes) to `map.constant`. Errors name the item and the allowed keys.
[[nodiscard]] Result<LogMapping> apply_constant_spec(LogMapping map, const std::string& spec,
                                                     const kinematics::Machine& m);

/// Preset for LinuxCNC halsampler/sampler logs converted to CSV (header `t,X,Y,Z,B,C,...,line`,
/// s / mm / deg): columns named like the machine's axes.
[[nodiscard]] LogMapping linuxcnc_preset(const kinematics::Machine& m);

/// Preset for rotsync's own time series CSV (report/series.hpp): `t_s`, `<axis>_cmd_mm|deg`.
[[nodiscard]] LogMapping csv_preset(const kinematics::Machine& m);

/// A preset by name ("linuxcnc" or "csv"); the error names the preset and the choices.
[[nodiscard]] Result<LogMapping> log_preset(const std::string& name, const kinematics::Machine& m);

/// Apply a mapping specification on top of `base`:
/// comma-separated `KEY=[-]COLUMN[:UNIT][:scale=K][:offset=V]`, KEY one of `t`, `X`, `Y`,
/// `Z`, the machine's rotary names, `line`; UNIT s|ms|us (t), mm|um (linear), deg|rad
/// (rotary); a leading '-' on COLUMN flips the sign; offset V is in UNIT. Errors name the
/// offending item and the allowed values.
[[nodiscard]] Result<LogMapping> apply_column_spec(LogMapping base, const std::string& spec,
                                                   const kinematics::Machine& m);

/// Field separator of a log.
enum class Delimiter { Auto, Comma, Semicolon, Whitespace };

/// A trace layout recognised from its header (docs/traces.md): the export it is, the
/// mapping of its columns, and what was assumed in reading it.
struct LogLayout {
  std::string format;  ///< e.g. "Siemens SINUMERIK trace", "LinuxCNC halscope log"
  LogMapping mapping;
  std::vector<std::string> notes;  ///< assumptions: actual or set-point columns, units, period
};

/// Recognise the layout of a trace from its header: the known exports (Siemens SINUMERIK
/// trace, Fanuc SERVO GUIDE, Heidenhain TNCscope / oscilloscope, LinuxCNC halscope and
/// halsampler, rotsync's own CSV) and any header that names a time column and one position
/// column per machine axis (the axis name as a word, the unit in brackets). Axes in
/// `constant` need no column. Where both actual and set-point positions are logged, the
/// actual ones are taken. Without a time column the sampling period is that of the file's
/// preamble (halscope's `# Sampling period is N ns`, a `Sampling: 1 ms` line) or, for a
/// headerless halsampler file, LinuxCNC's 1 ms servo thread (a note says so).
/// \return ErrorCode::Parse, located at the header line, listing the header's columns with
///         a ready column mapping to edit (`?` where no column was recognised) and, for a
///         missing axis, the constant axes to give instead.
[[nodiscard]] Result<LogLayout> detect_log_layout(
    const std::string& text, const std::string& name, const kinematics::Machine& m,
    const std::array<std::optional<double>, 5>& constant = {});

/// One row of a log, converted to internal units.
struct LogRecord {
  double t_s = 0.0;
  Axes5 axes;
  int program_line = 0;  ///< from the line column, 0 if none
  int file_line = 0;     ///< 1-based line in the file
};

/// A whole log from its text (`name`, the file, is used in error positions; the file is read
/// by `run::read_log`). Errors are ErrorCode::Parse located at NAME:LINE:COLUMN (the column is
/// the 1-based character where the offending field starts, or the end of the line for a
/// missing field): unknown column names, missing or extra fields, non-numeric values,
/// non-increasing time.
[[nodiscard]] Result<std::vector<LogRecord>> parse_log(const std::string& text,
                                                       const std::string& name,
                                                       const LogMapping& mapping,
                                                       Delimiter delimiter = Delimiter::Auto);

/// The layout of a log by preset name: "auto" recognises it from its text (`detect_log_layout`
/// of `text`, named `name`; the other presets do not look at it),
/// falling back, when `mapped` (the caller maps columns or the period itself), to the
/// "linuxcnc" preset where it is not recognised; "linuxcnc" and "csv" are `log_preset`'s.
/// The error of an unknown preset has `field` "preset".
[[nodiscard]] Result<LogLayout> log_layout(const std::string& preset, const std::string& text,
                                           const std::string& name, const kinematics::Machine& m,
                                           const std::array<std::optional<double>, 5>& constant,
                                           bool mapped);

/// Logged positions outside the machine's travel: for each such axis one warning naming the
/// axis, the largest value, the travel and the likely unit (values 1000 times too large: µm
/// read as mm; angles beyond the travel but within it as degrees when read in rad, ...).
/// Empty when every value lies within the travel (or the machine has no limits).
[[nodiscard]] std::vector<std::string> travel_warnings(const std::vector<LogRecord>& log,
                                                       const kinematics::Machine& m);

/// Time of motion start: the time of the last record before the first one whose axes differ
/// from the first record's by more than `tol` (mm or rad). The simulation's t = 0.
[[nodiscard]] double motion_start_s(const std::vector<LogRecord>& log, double tol = 1e-9);

/// Settings of `analyze_log`.
struct LogAnalysisConfig {
  std::optional<Vec3> error_dir;  ///< signed error along this WCS direction (else distance)
  double t0_s = 0.0;              ///< subtracted from the log's times (see motion_start_s)
  double search_margin_mm = 5.0;  ///< closest-point search window around the previous match
  /// Keep only the rows of feed moves of the nominal path: with a program-line column, the
  /// rows whose line is a feed block of the path; without one, the rows from t0 on and from
  /// the arrival at the path's start (the row nearest to it in the first run of rows within
  /// 0.1 mm of it, if any row comes that near), whose
  /// nearest path segment is a feed move. Other rows are skipped (not in the statistics, not
  /// sent to the sink).
  bool feed_moves_only = false;
};

/// Convert every record to the WCS (FK of the logged axes) and compare with `nominal`: the
/// sink gets one Sample per record (ref = cmd = logged axes, s_ref = s_near). Statistics as
/// `simulate`, with `cycles` the rows kept. \return NotFinite for a non-finite tip, and
/// InvalidArgument for a tip coordinate beyond k_max_log_tip_mm, naming the file line.
[[nodiscard]] Result<SimStats> analyze_log(const std::vector<LogRecord>& log, const Path& nominal,
                                           const kinematics::Machine& m,
                                           const LogAnalysisConfig& cfg,
                                           const SampleSink& sink = {});

}  // namespace rotsync::analysis
