#pragma once
/// \file series.hpp
/// Time series CSV of a simulation: one row per cycle. Columns (units in the names):
/// t_s, s_ref_mm, <axis>_ref_(mm|deg) ×5, <axis>_cmd_(mm|deg) ×5, tip_x_mm, tip_y_mm,
/// tip_z_mm (WCS, FK of the commands), contour_error_mm (signed), distance_mm.

#include <filesystem>
#include <string>

#include "rotsync/kinematics/machine.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/simulation.hpp"

namespace rotsync::report {

/// Header line (with '\n') for a machine's axis names.
[[nodiscard]] std::string series_header(const kinematics::Machine& m);

/// Append one row (with '\n') to `out`.
void append_series_row(std::string& out, const Sample& s);

/// Streams rows to an AtomicFile in large chunks.
class SeriesWriter {
 public:
  [[nodiscard]] static Result<SeriesWriter> open(const std::filesystem::path& file,
                                                 const kinematics::Machine& m);
  void add(const Sample& s);
  [[nodiscard]] Result<void> commit();

 private:
  AtomicFile file_;
  std::string buf_;
};

}  // namespace rotsync::report
