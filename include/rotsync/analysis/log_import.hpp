#pragma once
/// \file log_import.hpp
/// Logged axis data (encoder or controller logs) read through a column mapping, converted to
/// the WCS by forward kinematics and compared with the nominal path: the measured
/// counterpart of `simulate` (Fig. 4 of the paper). This is an edge module: it reads files.
///
/// A log is a text table, comma-, semicolon- or whitespace-separated, with an optional header
/// line (detected: a first line with a non-numeric field is a header); lines starting with
/// '#' and blank lines are skipped. Each mapped value is converted as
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
  std::string column;     ///< header name, or "#N" for the N-th field (1-based)
  LogUnit unit = LogUnit::Mm;
  double sign = 1.0;      ///< +1 or -1
  double scale = 1.0;     ///< extra factor (encoder calibration)
  double offset = 0.0;    ///< added after scaling, internal unit (mm, rad, s)
};

/// Which columns are time, the five machine axes (Axes5 order) and, optionally, the program
/// line; or a fixed sampling period instead of a time column.
struct LogMapping {
  std::optional<ColumnMap> time;      ///< time column; unset: use `period_s`
  double period_s = 0.0;              ///< sampling period when there is no time column, s
  std::array<ColumnMap, 5> axes{};    ///< X, Y, Z, R1, R2
  std::optional<ColumnMap> line;      ///< program line column (optional)
};

/// Preset for LinuxCNC halsampler/sampler logs converted to CSV (header `t,X,Y,Z,B,C,...,line`,
/// s / mm / deg): columns named like the machine's axes.
[[nodiscard]] LogMapping linuxcnc_preset(const kinematics::Machine& m);

/// Preset for rotsync's own time series CSV (report/series.hpp): `t_s`, `<axis>_cmd_mm|deg`.
[[nodiscard]] LogMapping csv_preset(const kinematics::Machine& m);

/// A preset by name ("linuxcnc" or "csv"); the error names `--preset` and the choices.
[[nodiscard]] Result<LogMapping> log_preset(const std::string& name, const kinematics::Machine& m);

/// Apply a mapping specification on top of `base`:
/// comma-separated `KEY=[-]COLUMN[:UNIT][:scale=K][:offset=V]`, KEY one of `t`, `X`, `Y`,
/// `Z`, the machine's rotary names, `line`; UNIT s|ms|us (t), mm|um (linear), deg|rad
/// (rotary); a leading '-' on COLUMN flips the sign; offset V is in UNIT. Errors name
/// `--columns` and the allowed values.
[[nodiscard]] Result<LogMapping> apply_column_spec(LogMapping base, const std::string& spec,
                                                   const kinematics::Machine& m);

/// Field separator of a log.
enum class Delimiter { Auto, Comma, Semicolon, Whitespace };

/// One row of a log, converted to internal units.
struct LogRecord {
  double t_s = 0.0;
  Axes5 axes;
  int program_line = 0;  ///< from the line column, 0 if none
  int file_line = 0;     ///< 1-based line in the file
};

/// Read a whole log. Errors are ErrorCode::Parse located at FILE:LINE:COLUMN (the column is
/// the 1-based character where the offending field starts, or the end of the line for a
/// missing field): unknown column names, missing or extra fields, non-numeric values,
/// non-increasing time; ErrorCode::Io when the file cannot be read.
[[nodiscard]] Result<std::vector<LogRecord>> read_log(const std::filesystem::path& file,
                                                      const LogMapping& mapping,
                                                      Delimiter delimiter = Delimiter::Auto);

/// Same, from text (`name` is used in error positions).
[[nodiscard]] Result<std::vector<LogRecord>> parse_log(const std::string& text,
                                                       const std::string& name,
                                                       const LogMapping& mapping,
                                                       Delimiter delimiter = Delimiter::Auto);

/// Time of motion start: the time of the last record before the first one whose axes differ
/// from the first record's by more than `tol` (mm or rad). The simulation's t = 0.
[[nodiscard]] double motion_start_s(const std::vector<LogRecord>& log, double tol = 1e-9);

/// Settings of `analyze_log`.
struct LogAnalysisConfig {
  std::optional<Vec3> error_dir;   ///< signed error along this WCS direction (else distance)
  double t0_s = 0.0;               ///< subtracted from the log's times (see motion_start_s)
  double search_margin_mm = 5.0;   ///< closest-point search window around the previous match
};

/// Convert every record to the WCS (FK of the logged axes) and compare with `nominal`: the
/// sink gets one Sample per record (ref = cmd = logged axes, s_ref = s_near). Statistics as
/// `simulate`. \return NotFinite for a non-finite tip, naming the file line.
[[nodiscard]] Result<SimStats> analyze_log(const std::vector<LogRecord>& log, const Path& nominal,
                                           const kinematics::Machine& m,
                                           const LogAnalysisConfig& cfg,
                                           const SampleSink& sink = {});

}  // namespace rotsync::analysis
