#pragma once
/// \file series.hpp
/// Time series CSV of a simulation: one row per cycle. Columns (units in the names):
/// t_s, s_ref_mm, <axis>_ref_(mm|deg) ×5, <axis>_cmd_(mm|deg) ×5, tip_x_mm, tip_y_mm,
/// tip_z_mm (WCS, FK of the commands), contour_error_mm (signed), distance_mm; with
/// `actual` (a servo model ran) also <axis>_act_(mm|deg) ×5, tip_act_x_mm, tip_act_y_mm,
/// tip_act_z_mm (FK of the actual axes), contour_error_act_mm, distance_act_mm.

#include <filesystem>
#include <string>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/sim/simulation.hpp"

namespace rotsync::report {

/// Header line (with '\n') for a machine's axis names; `actual` adds the servo columns.
[[nodiscard]] std::string series_header(const kinematics::Machine& m, bool actual = false);

/// Append one row (with '\n') to `out`; `actual` adds the servo columns.
void append_series_row(std::string& out, const Sample& s, bool actual = false);

/// Streams rows to an AtomicFile in large chunks.
class SeriesWriter {
 public:
  /// `actual`: write the actual-axis columns too (set it when SimConfig::servo is set).
  [[nodiscard]] static Result<SeriesWriter> open(const std::filesystem::path& file,
                                                 const kinematics::Machine& m,
                                                 bool actual = false);
  void add(const Sample& s);
  [[nodiscard]] Result<void> commit();

 private:
  AtomicFile file_;
  std::string buf_;
  bool actual_ = false;
};

}  // namespace rotsync::report
