#include "rotsync/report/scan.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string_view>

#include "rotsync/io/read_file.hpp"
#include "rotsync/limits.hpp"
#include "rotsync/named.hpp"

namespace rotsync::report {
namespace {

constexpr double k_max_abs = 1e9;  // squares in the line fits would overflow beyond

struct Field {
  std::string_view text;  // trimmed; empty for a blank field
  int column = 0;         // 1-based column of the field's first character
};

enum class Kind { Number, Blank, NotNumber };

struct Value {
  Kind kind = Kind::Blank;
  double v = 0.0;
};

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s, int& col) {
  while (!s.empty() && is_space(s.front())) {
    s.remove_prefix(1);
    ++col;
  }
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

Value classify(std::string_view s, bool decimal_comma) {
  if (s.empty()) return {Kind::Blank, 0.0};
  for (const char* na : {"n/a", "#n/a", "na", "null", "-", "--"}) {
    if (iequals(s, na)) return {Kind::Blank, 0.0};
  }
  std::string buf;
  if (decimal_comma && s.find(',') != std::string_view::npos) {
    buf.assign(s);
    std::replace(buf.begin(), buf.end(), ',', '.');
    s = buf;
  }
  if (s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || p != s.data() + s.size()) return {Kind::NotNumber, 0.0};
  if (ec == std::errc::result_out_of_range)
    return {Kind::Number, std::signbit(v) ? -HUGE_VAL : HUGE_VAL};
  if (ec != std::errc()) return {Kind::NotNumber, 0.0};
  if (!std::isfinite(v)) return {Kind::Blank, 0.0};  // nan, inf: no reading
  return {Kind::Number, v};
}

/// Fields of a line. A delimiter separates exactly (empty fields are blanks); whitespace
/// merges runs. Any: the first pass, before the separator is known.
std::vector<Field> split(std::string_view line, ScanSeparator sep, bool decimal_comma) {
  std::vector<Field> out;
  char delim = 0;
  switch (sep) {
    case ScanSeparator::Comma:
      delim = ',';
      break;
    case ScanSeparator::Semicolon:
      delim = ';';
      break;
    case ScanSeparator::Tab:
      delim = '\t';
      break;
    default:
      break;
  }
  if (delim != 0) {
    std::size_t i = 0;
    while (true) {
      const std::size_t j = std::min(line.find(delim, i), line.size());
      int col = static_cast<int>(i) + 1;
      const std::string_view t = trim(line.substr(i, j - i), col);
      out.push_back({t, col});
      if (j >= line.size()) break;
      i = j + 1;
    }
    return out;
  }
  auto is_sep = [&](char c) {
    if (sep == ScanSeparator::Whitespace) return is_space(c);
    return is_space(c) || c == ';' || (c == ',' && !decimal_comma);
  };
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_sep(line[i])) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && !is_sep(line[j])) ++j;
    out.push_back({line.substr(i, j - i), static_cast<int>(i) + 1});
    i = j;
  }
  return out;
}

/// A data line: every field a number or no reading, at least one number.
bool is_data(const std::vector<Field>& f, bool decimal_comma) {
  bool any = false;
  for (const Field& k : f) {
    const Value v = classify(k.text, decimal_comma);
    if (v.kind == Kind::NotNumber) return false;
    any = any || v.kind == Kind::Number;
  }
  return any;
}

struct Line {
  std::string_view text;
  int number;
};

struct Row {
  double x, y, z;
  int line;
  bool valid;  // false: dropped, y kept (if finite) to count it in its profile
  bool invalid_marker;
};

}  // namespace

std::vector<double> default_invalid_markers() {
  return {-99999.9999, 99999.9999, -999999.0, 999999.0};
}

namespace {

constexpr Named<ScanFormat> k_formats[] = {{ScanFormat::Points, "points"},
                                           {ScanFormat::Rows, "rows"},
                                           {ScanFormat::Xz, "xz"},
                                           {ScanFormat::Column, "column"},
                                           {ScanFormat::Auto, "auto"}};
constexpr Named<ScanSeparator> k_separators[] = {{ScanSeparator::Auto, "auto"},
                                                 {ScanSeparator::Comma, "comma"},
                                                 {ScanSeparator::Semicolon, "semicolon"},
                                                 {ScanSeparator::Tab, "tab"},
                                                 {ScanSeparator::Whitespace, "whitespace"}};

}  // namespace

const char* to_string(ScanFormat f) noexcept { return name_of(k_formats, f).data(); }

const char* to_string(ScanSeparator s) noexcept { return name_of(k_separators, s).data(); }

namespace {

Result<void> validate(const ScanOptions& opt) {
  if (!(opt.dx_mm > 0.0 && opt.dx_mm <= k_max_scan_mm)) {
    return fail_field(
        ErrorCode::InvalidArgument, "dx_mm",
        fmt::format("scan pitch must be in (0, {:g}] mm (got {})", k_max_scan_mm, opt.dx_mm));
  }
  if (!std::isfinite(opt.x0_mm) || !std::isfinite(opt.z_unit_mm) || !(opt.z_unit_mm > 0.0)) {
    return fail(ErrorCode::InvalidArgument, "scan x0 must be finite and the z unit > 0");
  }
  ROTSYNC_TRY(check_range("y_tolerance_mm", opt.y_tolerance_mm, 0.0, k_max_scan_mm,
                          fmt::format("scan y tolerance must be in [0, {:g}] mm (got {})",
                                      k_max_scan_mm, opt.y_tolerance_mm)));
  if (!opt.skip_rows) return {};
  return check_range(
      "skip_rows", *opt.skip_rows, 0, k_max_skip_rows,
      fmt::format("rows to skip must be in [0, {}] (got {})", k_max_skip_rows, *opt.skip_rows));
}

/// The text's lines (without their '\r\n'), numbered from 1.
std::vector<Line> split_lines(const std::string& text) {
  std::vector<Line> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string_view l(text.data() + pos, nl - pos);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    lines.push_back({l, static_cast<int>(lines.size()) + 1});
    pos = nl + 1;
  }
  return lines;
}

bool blank_or_comment(std::string_view l) {
  std::size_t i = 0;
  while (i < l.size() && (is_space(l[i]) || l[i] == ',' || l[i] == ';')) ++i;
  return i == l.size() || l[i] == '#';
}

/// The header: skip_rows lines, or every line before the first data line (counted in
/// `d.header_lines`). \return the index of the line after it; `dc_guess` the decimal comma
/// of the first data line.
std::size_t skip_header(const std::vector<Line>& lines, const ScanOptions& opt, ScanData& d,
                        bool& dc_guess) {
  dc_guess = opt.decimal_comma.value_or(false);
  if (opt.skip_rows) {
    const std::size_t first =
        std::min<std::size_t>(static_cast<std::size_t>(*opt.skip_rows), lines.size());
    d.header_lines = static_cast<int>(first);
    return first;
  }
  std::size_t first = 0;
  for (; first < lines.size(); ++first) {
    const std::string_view l = lines[first].text;
    if (blank_or_comment(l)) continue;
    // A semicolon line with commas reads with a decimal comma unless told otherwise.
    const bool dc = opt.decimal_comma.value_or(l.find(';') != std::string_view::npos &&
                                               l.find(',') != std::string_view::npos);
    if (is_data(split(l, opt.separator, dc), dc)) {
      dc_guess = dc;
      break;
    }
    ++d.header_lines;
  }
  return first;
}

/// Separator, decimal mark and format from the first data line `l0`; \return how the lines
/// are split (auto whitespace also takes commas and semicolons between fields: mixed files).
Result<ScanSeparator> data_layout(std::string_view l0, const ScanOptions& opt, bool dc_guess,
                                  ScanData& d) {
  d.separator = opt.separator;
  if (d.separator == ScanSeparator::Auto) {
    if (l0.find(';') != std::string_view::npos)
      d.separator = ScanSeparator::Semicolon;
    else if (l0.find(',') != std::string_view::npos)
      d.separator = ScanSeparator::Comma;
    else if (l0.find('\t') != std::string_view::npos)
      d.separator = ScanSeparator::Tab;
    else
      d.separator = ScanSeparator::Whitespace;
  }
  d.decimal_comma =
      opt.decimal_comma.value_or(opt.skip_rows ? d.separator == ScanSeparator::Semicolon &&
                                                     l0.find(',') != std::string_view::npos
                                               : dc_guess);
  if (d.decimal_comma && d.separator == ScanSeparator::Comma) {
    return fail(ErrorCode::InvalidArgument,
                "a decimal comma needs another separator than the comma");
  }
  const ScanSeparator split_as =
      opt.separator == ScanSeparator::Auto && d.separator == ScanSeparator::Whitespace
          ? ScanSeparator::Auto
          : d.separator;
  std::vector<Field> f0 = split(l0, split_as, d.decimal_comma);
  while (f0.size() > 1 && f0.back().text.empty()) f0.pop_back();
  d.format = opt.format;
  if (d.format == ScanFormat::Auto) {
    d.format = f0.size() >= 4   ? ScanFormat::Rows
               : f0.size() == 3 ? ScanFormat::Points
               : f0.size() == 2 ? ScanFormat::Xz
                                : ScanFormat::Column;
  }
  return split_as;
}

/// What a field holds: a number, an invalid-reading marker or no reading.
enum State { Number = 0, Marker = 1, NoReading = 2 };

/// The fields of one data line classified (values of the numbers in `v`).
Result<void> classify_fields(const std::vector<Field>& f, const Line& L, const std::string& name,
                             const ScanOptions& opt, bool decimal_comma, std::vector<double>& v,
                             std::vector<int>& state) {
  auto is_marker = [&](double x) {
    return std::any_of(opt.invalid.begin(), opt.invalid.end(), [&](double m) {
      return std::abs(x - m) <= 1e-9 * std::max(1.0, std::abs(m));
    });
  };
  v.assign(f.size(), 0.0);
  state.assign(f.size(), Number);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const Value c = classify(f[k].text, decimal_comma);
    if (c.kind == Kind::NotNumber) {
      return fail(ErrorCode::Parse, fmt::format("'{}' is not a number", f[k].text),
                  SourcePos{name, L.number, f[k].column});
    }
    if (c.kind == Kind::Blank) {
      state[k] = NoReading;
    } else if (is_marker(c.v)) {
      state[k] = Marker;
    } else if (std::abs(c.v) > k_max_abs) {
      return fail(ErrorCode::Parse, fmt::format("'{}' is out of range (|value| <= 1e9)", f[k].text),
                  SourcePos{name, L.number, f[k].column});
    } else {
      v[k] = c.v;
    }
  }
  return {};
}

/// A profile into `d`, within the limit of profiles (`per` says what one is, for the message).
Result<void> add_profile(analysis::Profile&& p, ScanData& d, const std::string& name, int line,
                         const char* per) {
  d.points += p.x_mm.size();
  if (p.x_mm.empty()) return {};
  if (static_cast<double>(d.profiles.size()) + 1.0 > k_max_scan_profiles) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("the scan has more than {:g} profiles ({}), the limit",
                            k_max_scan_profiles, per),
                SourcePos{name, line, 1});
  }
  d.profiles.push_back(std::move(p));
  return {};
}

/// A line of the rows format: one profile, x from the field's index.
Result<void> add_rows_line(const std::vector<double>& v, const std::vector<int>& state,
                           const Line& L, const std::string& name, const ScanOptions& opt,
                           ScanData& d) {
  analysis::Profile p;
  p.y_mm = static_cast<double>(d.rows - 1);  // the row's index among the data rows
  p.source_line = L.number;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (state[k] == Marker) ++p.invalid_points;
    if (state[k] == NoReading) ++p.blank_points;
    if (state[k] != Number) continue;
    p.x_mm.push_back(opt.x0_mm + static_cast<double>(k) * opt.dx_mm);
    p.z_mm.push_back(v[k] * opt.z_unit_mm);
  }
  d.invalid_points += p.invalid_points;
  d.blank_points += p.blank_points;
  return add_profile(std::move(p), d, name, L.number, "one per line");
}

/// A line of the points, x z or column format: one row (a dropped row counts in the profile
/// of its y if the y itself is valid; a marker in any field makes it an invalid-marker row,
/// else a NaN/blank one).
Row point_row(const std::vector<double>& v, const std::vector<int>& state, const Line& L,
              const ScanOptions& opt, ScanFormat format, std::size_t& column_index) {
  const std::size_t n = format == ScanFormat::Column ? 1 : v.size();
  const bool marker = std::any_of(state.begin(), state.begin() + static_cast<std::ptrdiff_t>(n),
                                  [](int s) { return s == Marker; });
  const bool ok = std::all_of(state.begin(), state.begin() + static_cast<std::ptrdiff_t>(n),
                              [](int s) { return s == Number; });
  const int s = ok ? Number : marker ? Marker : NoReading;
  double x = v[0], y = 0.0, z = v.back();
  if (format == ScanFormat::Points) {
    y = state[1] == Number ? v[1] : std::numeric_limits<double>::quiet_NaN();
    z = v[2];
  } else if (format == ScanFormat::Column) {
    x = opt.x0_mm + static_cast<double>(column_index++) * opt.dx_mm;
    z = v[0];
  }
  return Row{x, y, z * opt.z_unit_mm, L.number, s == Number, s == Marker};
}

/// The rows grouped by y (single linkage within the tolerance), in increasing y, each group a
/// profile in increasing x; rows of a NaN y are counted in the totals only.
Result<void> group_by_y(const std::vector<Row>& rows, const ScanOptions& opt,
                        const std::string& name, ScanData& d) {
  for (const Row& r : rows) {
    if (r.valid) continue;
    (r.invalid_marker ? d.invalid_points : d.blank_points) += 1;
  }
  std::vector<std::size_t> idx;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!std::isnan(rows[i].y)) idx.push_back(i);
  }
  std::stable_sort(idx.begin(), idx.end(),
                   [&](std::size_t a, std::size_t b) { return rows[a].y < rows[b].y; });
  for (std::size_t a = 0; a < idx.size();) {
    std::size_t b = a + 1;
    while (b < idx.size() && rows[idx[b]].y - rows[idx[b - 1]].y <= opt.y_tolerance_mm) ++b;
    std::vector<std::size_t> g(idx.begin() + static_cast<std::ptrdiff_t>(a),
                               idx.begin() + static_cast<std::ptrdiff_t>(b));
    std::stable_sort(g.begin(), g.end(),
                     [&](std::size_t i, std::size_t j) { return rows[i].x < rows[j].x; });
    analysis::Profile p;
    double ysum = 0.0;
    std::size_t yn = 0;
    p.source_line = rows[g.front()].line;
    for (std::size_t i : g) {
      const Row& r = rows[i];
      p.source_line = std::min(p.source_line, r.line);
      if (!r.valid) {
        (r.invalid_marker ? p.invalid_points : p.blank_points) += 1;
        continue;
      }
      p.x_mm.push_back(r.x);
      p.z_mm.push_back(r.z);
      ysum += r.y;
      ++yn;
    }
    p.y_mm = yn ? ysum / static_cast<double>(yn) : rows[g.front()].y;
    ROTSYNC_TRY(add_profile(std::move(p), d, name, rows[g.front()].line,
                            "one per y within the y tolerance"));
    a = b;
  }
  return {};
}

}  // namespace

Result<ScanData> parse_scan_data(const std::string& text, const std::string& name,
                                 const ScanOptions& opt) {
  ROTSYNC_TRY(validate(opt));
  const std::vector<Line> lines = split_lines(text);
  ScanData d;
  bool dc_guess = false;
  std::size_t data_first = skip_header(lines, opt, d, dc_guess);
  while (data_first < lines.size() && blank_or_comment(lines[data_first].text)) ++data_first;
  if (data_first >= lines.size()) {
    return fail(ErrorCode::Parse,
                text.empty()
                    ? std::string("the scan is empty")
                    : fmt::format("the scan has no data rows ({} header lines)", d.header_lines),
                SourcePos{name, std::max<int>(static_cast<int>(lines.size()), 1), 0});
  }
  auto split_as = data_layout(lines[data_first].text, opt, dc_guess, d);
  if (!split_as) return Unexpected{split_as.error()};
  const std::size_t want = d.format == ScanFormat::Points   ? 3
                           : d.format == ScanFormat::Xz     ? 2
                           : d.format == ScanFormat::Column ? 1
                                                            : 0;
  const char* layout = d.format == ScanFormat::Points ? "x y z"
                       : d.format == ScanFormat::Xz   ? "x z"
                                                      : "z";
  std::vector<Row> rows;
  std::size_t column_index = 0;
  std::vector<double> v;
  std::vector<int> state;
  for (std::size_t li = data_first; li < lines.size(); ++li) {
    const Line& L = lines[li];
    if (blank_or_comment(L.text)) continue;
    std::vector<Field> f = split(L.text, *split_as, d.decimal_comma);
    // Trailing separators: empty fields beyond the layout's (any, for rows) are no fields.
    while (f.size() > std::max<std::size_t>(want, 1) && f.back().text.empty()) f.pop_back();
    ++d.rows;
    if (want != 0 && f.size() != want) {
      return fail(
          ErrorCode::Parse,
          fmt::format("{} field{}, expected {} ({}; layout {})", f.size(), f.size() == 1 ? "" : "s",
                      want, layout, to_string(d.format)),
          SourcePos{name, L.number,
                    f.size() < want ? static_cast<int>(L.text.size()) + 1 : f[want].column});
    }
    ROTSYNC_TRY(classify_fields(f, L, name, opt, d.decimal_comma, v, state));
    if (d.format == ScanFormat::Rows) {
      ROTSYNC_TRY(add_rows_line(v, state, L, name, opt, d));
    } else {
      rows.push_back(point_row(v, state, L, opt, d.format, column_index));
    }
  }
  if (d.format != ScanFormat::Rows) ROTSYNC_TRY(group_by_y(rows, opt, name, d));
  if (d.profiles.empty()) {
    return fail(
        ErrorCode::Parse,
        fmt::format(
            "the scan has no valid point ({} rows; {} invalid-marker and {} NaN/blank values)",
            d.rows, d.invalid_points, d.blank_points),
        SourcePos{name, lines[data_first].number, 0});
  }
  return d;
}

Result<ScanData> read_scan_data(const std::filesystem::path& file, const ScanOptions& opt) {
  auto text = io::read_regular_file(file, io::k_max_input_bytes, "scan ");
  if (!text) return Unexpected{text.error()};
  return parse_scan_data(*text, file.string(), opt);
}

Result<std::vector<analysis::Profile>> parse_scan(const std::string& text, const std::string& name,
                                                  const ScanOptions& opt) {
  auto d = parse_scan_data(text, name, opt);
  if (!d) return Unexpected{d.error()};
  return std::move(d->profiles);
}

Result<std::vector<analysis::Profile>> read_scan(const std::filesystem::path& file,
                                                 const ScanOptions& opt) {
  auto d = read_scan_data(file, opt);
  if (!d) return Unexpected{d.error()};
  return std::move(d->profiles);
}

}  // namespace rotsync::report
