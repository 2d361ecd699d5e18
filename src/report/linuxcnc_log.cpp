#include "rotsync/report/linuxcnc_log.hpp"

#include <algorithm>
#include <array>

#include "row_file.hpp"

namespace rotsync::report {
namespace {

constexpr std::size_t k_columns = 18;
static_assert(k_columns <= detail::k_max_row_columns);

/// The row's values in column order.
std::array<double, k_columns> row_values(const sim::LinuxcncSample& s) {
  std::array<double, k_columns> v{};
  v[0] = s.t_s;
  for (std::size_t j = 0; j < 5; ++j) {
    v[1 + j] = s.joint[j];
    v[6 + j] = s.coarse[j];
  }
  const std::array<std::size_t, 5> world{0, 1, 2, 4, 5};
  for (std::size_t j = 0; j < 5; ++j) v[11 + j] = s.world[world[j]];
  v[16] = s.vel;
  v[17] = s.line;
  return v;
}

/// t %.6f, the positions and the velocity %.9f, the line an integer.
const std::vector<detail::ColumnFormat>& formats() {
  static const std::vector<detail::ColumnFormat> f = [] {
    std::vector<detail::ColumnFormat> v(k_columns, detail::ColumnFormat::Fixed9);
    v.front() = detail::ColumnFormat::Fixed6;
    v.back() = detail::ColumnFormat::Integer;
    return v;
  }();
  return f;
}

}  // namespace

const std::vector<std::string>& linuxcnc_log_columns() {
  static const std::vector<std::string> c = {"t",  "X",  "Y",  "Z",  "B",   "C",
                                             "Xc", "Yc", "Zc", "Bc", "Cc",  "wx",
                                             "wy", "wz", "wb", "wc", "vel", "line"};
  return c;
}

std::string linuxcnc_log_header() {
  std::string h;
  for (const std::string& c : linuxcnc_log_columns()) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

void append_linuxcnc_log_row(std::string& out, const sim::LinuxcncSample& s) {
  const auto v = row_values(s);
  std::array<char, detail::k_max_row + detail::FieldCache::k_text> buf;
  detail::FieldCache cache;
  char* end = detail::format_values(buf.data(), v.data(), formats().data(), k_columns, cache);
  out.append(buf.data(), static_cast<std::size_t>(end - buf.data()));
}

struct LinuxcncLogWriter::Impl {
  detail::RowFile rows;
};

LinuxcncLogWriter::LinuxcncLogWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LinuxcncLogWriter::LinuxcncLogWriter(LinuxcncLogWriter&&) noexcept = default;
LinuxcncLogWriter& LinuxcncLogWriter::operator=(LinuxcncLogWriter&&) noexcept = default;
LinuxcncLogWriter::~LinuxcncLogWriter() = default;

Result<LinuxcncLogWriter> LinuxcncLogWriter::open(const std::filesystem::path& dir,
                                                  std::string_view stem,
                                                  const SeriesOptions& options) {
  auto rows = detail::RowFile::open(dir, stem, options, linuxcnc_log_header(),
                                    linuxcnc_log_columns(), formats());
  if (!rows) return Unexpected{rows.error()};
  return LinuxcncLogWriter(std::make_unique<Impl>(Impl{std::move(*rows)}));
}

void LinuxcncLogWriter::add(const sim::LinuxcncSample& s) {
  impl_->rows.add([&](double* v) {
    const auto r = row_values(s);
    std::copy(r.begin(), r.end(), v);
  });
}

Result<void> LinuxcncLogWriter::commit() { return impl_->rows.commit(); }

const std::string& LinuxcncLogWriter::file_name() const noexcept { return impl_->rows.name(); }

}  // namespace rotsync::report
