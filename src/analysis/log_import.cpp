#include "rotsync/analysis/log_import.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <sstream>

#include "rotsync/limits.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::analysis {
namespace {

constexpr const char* k_columns_help =
    "KEY=[-]COLUMN[:UNIT][:scale=K][:offset=V], comma-separated; KEY t, X, Y, Z, the rotary "
    "axes or line; UNIT s|ms|us, mm|um, deg|rad";

std::optional<LogUnit> parse_unit(std::string_view s) {
  if (s == "s") return LogUnit::S;
  if (s == "ms") return LogUnit::Ms;
  if (s == "us") return LogUnit::Us;
  if (s == "mm") return LogUnit::Mm;
  if (s == "um") return LogUnit::Um;
  if (s == "deg") return LogUnit::Deg;
  if (s == "rad") return LogUnit::Rad;
  return std::nullopt;
}

bool is_time_unit(LogUnit u) { return u == LogUnit::S || u == LogUnit::Ms || u == LogUnit::Us; }
bool is_linear_unit(LogUnit u) { return u == LogUnit::Mm || u == LogUnit::Um; }
bool is_angle_unit(LogUnit u) { return u == LogUnit::Deg || u == LogUnit::Rad; }

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

struct Field {
  std::string_view text;
  int column = 1;  // 1-based character position
};

std::vector<Field> split(std::string_view line, Delimiter d) {
  std::vector<Field> out;
  // Whitespace with tabs: the tabs separate (a header's names may hold spaces, as
  // TNCscope's `Actual pos X [mm]`); trailing blanks are no field.
  const std::size_t end = line.find_last_not_of(" \t");
  const bool tabs = d == Delimiter::Whitespace && end != std::string_view::npos &&
                    line.substr(0, end + 1).find('\t') != std::string_view::npos;
  if (tabs) line = line.substr(0, end + 1);
  if (d == Delimiter::Whitespace && !tabs) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i >= line.size()) break;
      std::size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      out.push_back({line.substr(i, j - i), static_cast<int>(i) + 1});
      i = j;
    }
    return out;
  }
  const char sep = tabs ? '\t' : d == Delimiter::Comma ? ',' : ';';
  std::size_t start = 0;
  while (true) {
    const std::size_t k = line.find(sep, start);
    std::string_view f =
        line.substr(start, k == std::string_view::npos ? std::string_view::npos : k - start);
    std::size_t b = 0;
    while (b < f.size() && (f[b] == ' ' || f[b] == '\t')) ++b;
    std::size_t e = f.size();
    while (e > b && (f[e - 1] == ' ' || f[e - 1] == '\t')) --e;
    out.push_back({f.substr(b, e - b), static_cast<int>(start + b) + 1});
    if (k == std::string_view::npos) break;
    start = k + 1;
  }
  return out;
}

ColumnMap col(std::string name, LogUnit u) { return ColumnMap{std::move(name), u}; }

/// The N-th field (1-based) as a column.
ColumnMap col_at(std::size_t n, LogUnit u) { return ColumnMap{fmt::format("#{}", n), u}; }

}  // namespace

double unit_factor(LogUnit u) noexcept {
  switch (u) {
    case LogUnit::S:
      return 1.0;
    case LogUnit::Ms:
      return 1e-3;
    case LogUnit::Us:
      return 1e-6;
    case LogUnit::Mm:
      return 1.0;
    case LogUnit::Um:
      return 1e-3;
    case LogUnit::Deg:
      return k_pi / 180.0;
    case LogUnit::Rad:
      return 1.0;
  }
  return 1.0;
}

LogMapping linuxcnc_preset(const kinematics::Machine& m) {
  const auto n = m.axis_names();
  LogMapping map;
  map.time = col("t", LogUnit::S);
  for (std::size_t i = 0; i < 5; ++i) map.axes[i] = col(n[i], i < 3 ? LogUnit::Mm : LogUnit::Deg);
  map.line = col("line", LogUnit::S);
  return map;
}

LogMapping csv_preset(const kinematics::Machine& m) {
  const auto n = m.axis_names();
  LogMapping map;
  map.time = col("t_s", LogUnit::S);
  for (std::size_t i = 0; i < 5; ++i) {
    map.axes[i] = col(n[i] + (i < 3 ? "_cmd_mm" : "_cmd_deg"), i < 3 ? LogUnit::Mm : LogUnit::Deg);
  }
  return map;
}

Result<LogMapping> log_preset(const std::string& name, const kinematics::Machine& m) {
  if (name == "linuxcnc") return linuxcnc_preset(m);
  if (name == "csv") return csv_preset(m);
  return fail(ErrorCode::InvalidArgument,
              fmt::format("unknown log preset '{}'; allowed: linuxcnc, csv", quote(name)));
}

Result<void> validate(const LogMapping& map) {
  if (!map.time && !(map.period_s > 0.0 && map.period_s <= k_max_log_period_s)) {
    return fail_field(
        ErrorCode::InvalidArgument, "period_s",
        fmt::format("period_s must be in (0, {:g}] s without a time column (got {:g})",
                    k_max_log_period_s, map.period_s));
  }
  if (!map.skip_rows) return {};
  return check_range(
      "skip_rows", *map.skip_rows, 0, k_max_log_skip_rows,
      fmt::format("skip_rows must be in [0, {}] (got {})", k_max_log_skip_rows, *map.skip_rows));
}

namespace {
/// The non-empty items of a comma-separated spec ("X=2,,Y=3": "X=2", "Y=3").
std::vector<std::string> spec_items(const std::string& spec) {
  std::vector<std::string> items;
  for (const std::string_view piece : rotsync::split(spec, ',')) {
    if (!piece.empty()) items.emplace_back(piece);
  }
  return items;
}
}  // namespace

Result<LogMapping> apply_column_spec(LogMapping map, const std::string& spec,
                                     const kinematics::Machine& m) {
  const auto names = m.axis_names();
  for (const std::string& item : spec_items(spec)) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("'{}' is not KEY=COLUMN; allowed: {}", quote(item), k_columns_help));
    }
    const std::string key = item.substr(0, eq);
    std::vector<std::string> parts;
    {
      std::string rest = item.substr(eq + 1);
      std::size_t s = 0;
      while (true) {
        const std::size_t c = rest.find(':', s);
        parts.push_back(rest.substr(s, c == std::string::npos ? std::string::npos : c - s));
        if (c == std::string::npos) break;
        s = c + 1;
      }
    }
    ColumnMap* target = nullptr;
    enum { Time, Linear, Angle, Line } kind{};
    if (key == "t") {
      if (!map.time) map.time = col("t", LogUnit::S);
      target = &*map.time;
      kind = Time;
    } else if (key == "line") {
      if (!map.line) map.line = col("line", LogUnit::S);
      target = &*map.line;
      kind = Line;
    } else {
      for (std::size_t i = 0; i < 5; ++i) {
        if (key == names[i]) {
          target = &map.axes[i];
          kind = i < 3 ? Linear : Angle;
        }
      }
    }
    if (!target) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("unknown key '{}'; allowed: t, {}, {}, {}, {}, {}, line", key,
                              names[0], names[1], names[2], names[3], names[4]));
    }
    std::string column = parts[0];
    double sign = 1.0;
    if (!column.empty() && column[0] == '-') {
      sign = -1.0;
      column.erase(0, 1);
    }
    if (column.empty() ||
        (column[0] == '#' && (!to_double(column.substr(1)) || *to_double(column.substr(1)) < 1))) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("'{}': COLUMN must be a header name or #N (N >= 1)", quote(item)));
    }
    ColumnMap cm = *target;
    cm.column = column;
    cm.sign = sign;
    cm.scale = 1.0;
    cm.offset = 0.0;
    double offset_in_unit = 0.0;
    for (std::size_t p = 1; p < parts.size(); ++p) {
      const std::string& a = parts[p];
      if (a.rfind("scale=", 0) == 0 || a.rfind("offset=", 0) == 0) {
        const bool is_scale = a[0] == 's';
        auto v = to_double(std::string_view(a).substr(is_scale ? 6 : 7));
        if (!v || (is_scale && *v == 0.0)) {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("'{}': {} must be a finite number{}", item,
                                  is_scale ? "scale" : "offset", is_scale ? " other than 0" : ""));
        }
        (is_scale ? cm.scale : offset_in_unit) = *v;
        continue;
      }
      auto u = parse_unit(a);
      const bool ok =
          u && ((kind == Time && is_time_unit(*u)) || (kind == Linear && is_linear_unit(*u)) ||
                (kind == Angle && is_angle_unit(*u)));
      if (!ok || kind == Line) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("'{}': unit '{}' not allowed for {}; allowed: {}", item, a, key,
                                kind == Time     ? "s, ms, us"
                                : kind == Linear ? "mm, um"
                                : kind == Angle  ? "deg, rad"
                                                 : "none (line numbers have no unit)"));
      }
      cm.unit = *u;
    }
    cm.offset = offset_in_unit * unit_factor(cm.unit);
    *target = cm;
  }
  return map;
}

Result<LogMapping> apply_constant_spec(LogMapping map, const std::string& spec,
                                       const kinematics::Machine& m) {
  const auto names = m.axis_names();
  for (const std::string& item : spec_items(spec)) {
    const std::size_t eq = item.find('=');
    std::size_t axis = 5;
    if (eq != std::string::npos) {
      for (std::size_t i = 0; i < 5; ++i) {
        if (item.compare(0, eq, names[i]) == 0 && names[i].size() == eq) axis = i;
      }
    }
    const auto v =
        eq == std::string::npos ? std::nullopt : to_double(std::string_view(item).substr(eq + 1));
    const double value = !v ? 0.0 : axis < 3 ? *v : deg_to_rad(*v);
    if (axis == 5 || !v || !(std::abs(value) <= k_max_log_value)) {
      return fail(
          ErrorCode::InvalidArgument,
          fmt::format("'{}' is not AXIS=VALUE with AXIS one of {}, {}, {}, {}, {} and VALUE a "
                      "finite number (mm for linear, deg for rotary axes; |value| <= {:g} mm "
                      "or rad)",
                      item, names[0], names[1], names[2], names[3], names[4], k_max_log_value));
    }
    map.constant[axis] = value;
  }
  return map;
}

namespace {

/// A number of a log field; `decimal_comma` accepts one ',' as the decimal mark.
std::optional<double> log_number(std::string_view s, bool decimal_comma) {
  if (!decimal_comma || s.find(',') == std::string_view::npos) return to_double(s);
  char buf[64];
  if (s.size() >= sizeof buf) return std::nullopt;
  for (std::size_t i = 0; i < s.size(); ++i) buf[i] = s[i] == ',' ? '.' : s[i];
  return to_double(std::string_view(buf, s.size()));
}

Delimiter detect_delimiter(std::string_view line) {
  const bool semi = line.find(';') != std::string_view::npos;
  const bool comma = line.find(',') != std::string_view::npos;
  const bool tab = line.find('\t') != std::string_view::npos;
  if (semi) return Delimiter::Semicolon;
  if (comma && tab) return Delimiter::Whitespace;  // tab-separated with decimal commas
  if (comma) return Delimiter::Comma;
  return Delimiter::Whitespace;
}

}  // namespace

namespace {

/// The state of one parse: the mapped columns, their field indices once the header (or the
/// first data line) has resolved them, and the preamble line seen last before it.
class LogParser {
 public:
  LogParser(const LogMapping& map, const std::string& name, Delimiter delim)
      : map_(map), name_(name), delim_(delim) {
    // Resolved field index of every mapped column: time, 5 axes, line. Constant axes have none.
    maps_ = {map.time ? &*map.time : nullptr,
             &map.axes[0],
             &map.axes[1],
             &map.axes[2],
             &map.axes[3],
             &map.axes[4],
             map.line ? &*map.line : nullptr};
    for (std::size_t i = 0; i < 5; ++i) {
      if (map.constant[i]) maps_[i + 1] = nullptr;
    }
    for (std::size_t k = 0; k < 6; ++k) by_name_ = by_name_ || named(k);
    idx_.fill(-1);
  }

  /// One line (not blank, not a comment, not skipped) into `out`, or taken as the header or
  /// a preamble line.
  Result<void> line(std::string_view line, int lineno, std::vector<LogRecord>& out) {
    const Delimiter d = delim_ == Delimiter::Auto ? detect_delimiter(line) : delim_;
    const bool decimal_comma = d != Delimiter::Comma;
    const std::vector<Field> f = split(line, d);
    if (!resolved_) {
      auto header = resolve(line, lineno, f, d, decimal_comma);
      if (!header) return Unexpected{header.error()};
      if (*header) return {};
    }
    auto r = record(line, lineno, f, decimal_comma, out.size());
    if (!r) return Unexpected{r.error()};
    out.push_back(*r);
    return {};
  }

  /// The error of a log without data rows (`lines` read).
  Unexpected no_rows(bool empty, int lines) const {
    if (cand_line_ > 0 && by_name_) {
      if (const auto k = missing_in_candidate()) {
        return fail(ErrorCode::Parse,
                    fmt::format("missing column '{}' (no line names all mapped columns; line {} "
                                "has: {})",
                                maps_[*k]->column, cand_line_, cand_fields_),
                    where(cand_line_, 1));
      }
    }
    return fail(ErrorCode::Parse, empty ? "the log is empty" : "the log has no data rows",
                where(std::max(lines, 1), 0));
  }

 private:
  SourcePos where(int line, int column) const { return SourcePos{name_, line, column}; }
  /// Whether required column k (time, axes) is mapped by header name.
  bool named(std::size_t k) const { return maps_[k] && maps_[k]->column[0] != '#'; }

  /// The first required column mapped by name that the preamble candidate does not name.
  std::optional<std::size_t> missing_in_candidate() const {
    for (std::size_t k = 0; k < 6; ++k) {
      if (named(k) && std::find(cand_names_.begin(), cand_names_.end(), maps_[k]->column) ==
                          cand_names_.end()) {
        return k;
      }
    }
    return std::nullopt;
  }

  /// Before the columns are resolved: a preamble line (kept as the candidate header), the
  /// header, or the first data line (of a log without one). \return true if the line is no
  /// data line.
  Result<bool> resolve(std::string_view line, int lineno, const std::vector<Field>& f, Delimiter d,
                       bool decimal_comma) {
    bool header = false;
    for (const Field& x : f) header = header || !log_number(x.text, decimal_comma);
    std::string have;
    for (const Field& x : f) {
      if (!have.empty()) have += ' ';
      have += x.text;
    }
    if (!map_.skip_rows && header) {
      // A header holds every column mapped by name; a line that does not is a preamble.
      bool all = by_name_;
      for (std::size_t k = 0; k < 6 && all; ++k) {
        if (!named(k)) continue;
        all = std::any_of(f.begin(), f.end(),
                          [&](const Field& x) { return x.text == maps_[k]->column; });
      }
      if (!all) {
        cand_line_ = lineno;
        cand_fields_ = have;
        cand_names_.clear();
        for (const Field& x : f) cand_names_.emplace_back(x.text);
        return true;
      }
    }
    if (!header && by_name_ && cand_line_ > 0) {
      // Data started without a line naming the mapped columns: report the likeliest header.
      if (const auto k = missing_in_candidate()) {
        return fail(
            ErrorCode::Parse,
            fmt::format("missing column '{}' (header has: {})", maps_[*k]->column, cand_fields_),
            where(cand_line_, 1));
      }
    }
    resolved_ = true;
    delim_ = d;
    expected_fields_ = f.size();
    for (std::size_t k = 0; k < maps_.size(); ++k) {
      ROTSYNC_TRY(resolve_column(k, line, lineno, f, header, have));
    }
    return header;
  }

  /// Field index of mapped column k from its number or, in the header, its name.
  Result<void> resolve_column(std::size_t k, std::string_view line, int lineno,
                              const std::vector<Field>& f, bool header, const std::string& have) {
    const ColumnMap* c = maps_[k];
    if (!c) return {};
    if (c->column[0] == '#') {
      idx_[k] = static_cast<int>(*to_double(c->column.substr(1))) - 1;
      if (idx_[k] >= static_cast<int>(f.size())) {
        return fail(
            ErrorCode::Parse,
            fmt::format("column {} is mapped but lines have {} fields", c->column, f.size()),
            where(lineno, static_cast<int>(line.size()) + 1));
      }
      return {};
    }
    if (!header) {
      if (k == 6) return {};  // the program line column is optional
      return fail(
          ErrorCode::Parse,
          fmt::format("the log has no header line, so column '{}' must be given as #N", c->column),
          where(lineno, 1));
    }
    for (std::size_t j = 0; j < f.size(); ++j) {
      if (f[j].text == c->column) idx_[k] = static_cast<int>(j);
    }
    if (idx_[k] < 0 && k != 6) {  // the program line column is optional
      return fail(ErrorCode::Parse,
                  fmt::format("missing column '{}' (header has: {})", c->column, have),
                  where(lineno, 1));
    }
    return {};
  }

  /// A data line's record (the `n`-th), its time increasing.
  Result<LogRecord> record(std::string_view line, int lineno, const std::vector<Field>& f,
                           bool decimal_comma, std::size_t n) {
    if (f.size() != expected_fields_) {
      const int c = f.size() < expected_fields_ ? static_cast<int>(line.size()) + 1
                                                : f[expected_fields_].column;
      return fail(ErrorCode::Parse,
                  fmt::format("{} fields, expected {} ({} field)", f.size(), expected_fields_,
                              f.size() < expected_fields_ ? "missing" : "extra"),
                  where(lineno, c));
    }
    std::array<double, 7> v{};
    for (std::size_t k = 0; k < maps_.size(); ++k) {
      if (!maps_[k] || idx_[k] < 0) continue;
      const Field& x = f[static_cast<std::size_t>(idx_[k])];
      auto dv = log_number(x.text, decimal_comma);
      if (dv && k == 6 && !(std::abs(*dv) < 2e9)) dv.reset();  // a program line is an int
      if (!dv) {
        return fail(ErrorCode::Parse,
                    x.text.empty() ? fmt::format("missing value (column '{}')", maps_[k]->column)
                                   : fmt::format("'{}' is not a number (column '{}')",
                                                 quote(x.text), maps_[k]->column),
                    where(lineno, x.column));
      }
      v[k] = k == 6 ? *dv
                    : maps_[k]->sign * maps_[k]->scale * *dv * unit_factor(maps_[k]->unit) +
                          maps_[k]->offset;
      if (k >= 1 && k <= 5 && !(std::abs(v[k]) <= k_max_log_value)) {
        return fail(
            ErrorCode::Parse,
            fmt::format("'{}' is out of range (column '{}': |value| <= {:g} {} after its "
                        "unit, scale and offset)",
                        quote(x.text), maps_[k]->column, k_max_log_value, k <= 3 ? "mm" : "rad"),
            where(lineno, x.column));
      }
    }
    LogRecord r;
    r.file_line = lineno;
    r.t_s = map_.time ? v[0] : static_cast<double>(n) * map_.period_s;
    for (std::size_t i = 0; i < 5; ++i) r.axes[i] = map_.constant[i] ? *map_.constant[i] : v[i + 1];
    r.program_line = idx_[6] >= 0 ? static_cast<int>(v[6]) : 0;
    if (map_.time && !(r.t_s > prev_t_)) {
      return fail(ErrorCode::Parse,
                  fmt::format("time {} s does not increase (line {} has {} s)", r.t_s, prev_t_line_,
                              prev_t_),
                  where(lineno, f[static_cast<std::size_t>(idx_[0])].column));
    }
    prev_t_ = r.t_s;
    prev_t_line_ = lineno;
    return r;
  }

  const LogMapping& map_;
  const std::string& name_;
  Delimiter delim_;
  std::array<const ColumnMap*, 7> maps_{};
  std::array<int, 7> idx_{};
  bool by_name_ = false;  ///< some required column is mapped by header name
  bool resolved_ = false;
  std::size_t expected_fields_ = 0;
  double prev_t_ = -std::numeric_limits<double>::infinity();
  int prev_t_line_ = 0;
  // Preamble detection: the last non-numeric line seen before the header (for errors).
  int cand_line_ = 0;
  std::string cand_fields_;
  std::vector<std::string> cand_names_;
};

}  // namespace

Result<std::vector<LogRecord>> parse_log(const std::string& text_in, const std::string& name,
                                         const LogMapping& map, Delimiter delim) {
  std::string_view text(text_in);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 BOM
  ROTSYNC_TRY(validate(map));
  LogParser parser(map, name, delim);
  std::vector<LogRecord> out;
  std::size_t pos = 0;
  int lineno = 0;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++lineno;
    if (map.skip_rows && lineno <= *map.skip_rows) continue;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') continue;
    ROTSYNC_TRY(parser.line(line, lineno, out));
  }
  if (out.empty()) return parser.no_rows(text.empty(), lineno);
  return out;
}

// --- layout detection (docs/traces.md) ---------------------------------------------------

namespace {

std::string lower_ascii(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// A unit as written in a header ("mm", "[µm]" content, "0.001mm", "°", "sec").
std::optional<LogUnit> unit_word(std::string_view raw) {
  // Lower case without blanks; µ (the micro sign or the Greek mu) as u.
  std::string u;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const auto ch = static_cast<unsigned char>(raw[i]);
    const auto next = i + 1 < raw.size() ? static_cast<unsigned char>(raw[i + 1]) : 0U;
    if (ch == ' ') continue;
    if ((ch == 0xC2 && next == 0xB5) || (ch == 0xCE && next == 0xBC)) {
      u += 'u';
      ++i;
      continue;
    }
    u += static_cast<char>(std::tolower(ch));
  }
  if (u == "s" || u == "sec") return LogUnit::S;
  if (u == "ms" || u == "msec") return LogUnit::Ms;
  if (u == "us" || u == "usec") return LogUnit::Us;
  if (u == "mm") return LogUnit::Mm;
  if (u == "um" || u == "0.001mm" || u == "1e-3mm") return LogUnit::Um;
  if (u == "deg" || u == "\xC2\xB0" || u == "grad" || u == "degree" || u == "degrees")
    return LogUnit::Deg;
  if (u == "rad") return LogUnit::Rad;
  return std::nullopt;
}

/// What a header field names.
struct HeaderColumn {
  std::string name;
  enum Role { Other, Time, Position, Line } role = Other;
  int axis = -1;  ///< Axes5 index of a position
  std::optional<LogUnit> unit;
  int actual = 0;  ///< +1 actual position, -1 set-point, 0 not said
  std::vector<std::string> words;
};

bool has_word(const std::vector<std::string>& w, std::initializer_list<const char*> any) {
  for (const std::string& x : w) {
    for (const char* a : any) {
      if (x == a) return true;
    }
  }
  return false;
}

bool has_part(const std::vector<std::string>& w, std::initializer_list<const char*> any) {
  for (const std::string& x : w) {
    for (const char* a : any) {
      if (x.find(a) != std::string::npos) return true;
    }
  }
  return false;
}

/// Classify one header field: its unit (in [..] or (..), or a trailing `_mm`-style word),
/// its axis (a word that is an axis name, a Siemens machine axis `X1`, LinuxCNC's
/// `joint.N.` / `axis.x.`) and whether it is a time, a position (actual or set-point) or
/// the program line.
HeaderColumn classify(std::string_view field, const std::array<std::string, 5>& axes) {
  HeaderColumn c;
  c.name = std::string(field);
  std::string rest;
  std::vector<std::string> groups;
  for (std::size_t i = 0; i < field.size();) {
    const char open = field[i];
    const char close = open == '[' ? ']' : open == '(' ? ')' : '\0';
    const std::size_t end = close ? field.find(close, i + 1) : std::string_view::npos;
    if (end != std::string_view::npos) {
      groups.emplace_back(field.substr(i + 1, end - i - 1));
      rest += ' ';
      i = end + 1;
    } else {
      rest += field[i++];
    }
  }
  std::string word;
  for (char ch : lower_ascii(rest) + " ") {
    if (std::isalnum(static_cast<unsigned char>(ch))) {
      word += ch;
    } else if (!word.empty()) {
      c.words.push_back(word);
      word.clear();
    }
  }
  for (const std::string& g : groups) {
    if (auto u = unit_word(g)) {
      c.unit = u;
    } else {
      const std::string lg = lower_ascii(g);
      if (!lg.empty()) c.words.push_back(lg);  // e.g. POSF(X): the axis
    }
  }
  if (!c.unit && c.words.size() > 1) {
    if (auto u = unit_word(c.words.back())) c.unit = u, c.words.pop_back();  // time_ms, X_cmd_mm
  }
  const std::vector<std::string>& w = c.words;
  for (std::size_t k = 0; k < w.size() && c.axis < 0; ++k) {
    if (w[k] == "joint" && k + 1 < w.size() && w[k + 1].size() == 1 && w[k + 1][0] >= '0' &&
        w[k + 1][0] <= '4') {
      c.axis = w[k + 1][0] - '0';
      continue;
    }
    for (int a = 0; a < 5; ++a) {
      const std::string n = lower_ascii(axes[static_cast<std::size_t>(a)]);
      const bool machine_axis = w[k].size() >= 2 && w[k].compare(0, n.size(), n) == 0 &&
                                std::all_of(w[k].begin() + 1, w[k].end(), [](char d) {
                                  return std::isdigit(static_cast<unsigned char>(d)) != 0;
                                });
      if (w[k] == n || machine_axis) c.axis = a;
    }
  }
  if (has_part(w, {"ist", "actual", "actl", "feedback", "posf", "mess"}) ||
      has_word(w, {"act", "fb"})) {
    c.actual = 1;
  } else if (has_part(w, {"soll", "nominal", "noml", "command", "setpoint"}) ||
             has_word(w, {"nom", "cmd", "set", "ref", "target"})) {
    c.actual = -1;
  }
  const bool not_position =
      has_part(
          w, {"vel",  "speed",     "geschw",    "drehzahl", "current", "strom",  "torque", "moment",
              "tcmd", "schlepp",   "following", "error",    "accel",   "beschl", "jerk",   "ruck",
              "diff", "deviation", "abweich",   "load",     "power",   "temp"}) ||
      has_word(w, {"v", "spd", "acc", "err", "lag"});
  if (c.axis >= 0 && !not_position) {
    c.role = HeaderColumn::Position;
  } else if (c.axis < 0 && (has_word(w, {"t", "time", "zeit", "timestamp", "zeitstempel"}))) {
    c.role = HeaderColumn::Time;
  } else if (c.axis < 0 && has_word(w, {"line", "zeile"})) {
    c.role = HeaderColumn::Line;
  }
  return c;
}

/// A sampling period stated in a preamble or comment line: `# Sampling period is 1000000
/// ns` (halscope), `Sampling: 1 ms`, `Abtastzeit: 2 ms`, `Sample time 0.5 ms`.
std::optional<double> stated_period_s(std::string_view line) {
  const std::string l = lower_ascii(line);
  if (l.find("sampl") == std::string::npos && l.find("abtast") == std::string::npos &&
      l.find("period") == std::string::npos && l.find("interval") == std::string::npos) {
    return std::nullopt;
  }
  for (std::size_t i = 0; i < l.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(l[i])) ||
        (i > 0 && std::isalnum(static_cast<unsigned char>(l[i - 1]))))
      continue;
    double v = 0.0;
    const auto [p, ec] = std::from_chars(l.data() + i, l.data() + l.size(), v);
    if (ec != std::errc()) continue;
    std::size_t k = static_cast<std::size_t>(p - l.data());
    while (k < l.size() && l[k] == ' ') ++k;
    std::size_t e = k;
    while (e < l.size() && !std::isspace(static_cast<unsigned char>(l[e])) && l[e] != ',' &&
           l[e] != ';')
      ++e;
    const std::string unit = l.substr(k, e - k);
    const double f = unit == "ns" ? 1e-9 : unit_word(unit) ? unit_factor(*unit_word(unit)) : 0.0;
    const bool time_unit = unit == "ns" || (unit_word(unit) && is_time_unit(*unit_word(unit)));
    if (time_unit && v * f > 0.0 && v * f <= k_max_log_period_s) return v * f;
    i = static_cast<std::size_t>(p - l.data());
  }
  return std::nullopt;
}

const char* vendor_of(const std::vector<HeaderColumn>& cols, bool halscope) {
  std::vector<std::string> all;
  for (const HeaderColumn& c : cols) all.insert(all.end(), c.words.begin(), c.words.end());
  if (halscope || (has_word(all, {"joint"}) && has_part(all, {"pos"})))
    return "LinuxCNC halscope log";
  if (has_part(all, {"lageist", "lagesoll", "istwert", "sollwert"}) ||
      (has_word(all, {"position"}) && has_word(all, {"value", "setpoint"}))) {
    return "Siemens SINUMERIK trace";
  }
  if (has_part(all, {"posf"})) return "Fanuc SERVO GUIDE";
  if (has_part(all, {"actl", "noml"}) ||
      (has_word(all, {"actual", "nominal"}) && has_word(all, {"pos"}))) {
    return "Heidenhain TNCscope";
  }
  for (const HeaderColumn& c : cols) {
    if (c.name == "t_s") return "rotsync time series";
  }
  return "a trace with a header";
}

/// The layout of a headerless file: LinuxCNC halsampler (`-t`: a sample number first), the
/// machine's axes in order (the constant ones left out), then the program line if a field
/// is left.
Result<LogLayout> headerless_layout(const std::vector<Field>& first,
                                    const std::vector<Field>& second, bool decimal_comma,
                                    std::optional<double> period,
                                    const std::array<std::optional<double>, 5>& constant,
                                    const std::string& name, int line) {
  const auto num = [&](const std::vector<Field>& f, std::size_t i) {
    return i < f.size() ? log_number(f[i].text, decimal_comma) : std::nullopt;
  };
  const auto a = num(first, 0), b = num(second, 0);
  const bool sample_no = a && b && *a == std::floor(*a) && *b == *a + 1.0;
  std::size_t col = sample_no ? 1 : 0;
  LogLayout out;
  out.format = "LinuxCNC halsampler output";
  std::size_t logged = 0;
  for (std::size_t i = 0; i < 5; ++i) logged += constant[i] ? 0 : 1;
  if (first.size() < col + logged) {
    return fail(ErrorCode::Parse,
                fmt::format("the log has no header and {} fields per row: too few for {} axes{}",
                            first.size(), logged, sample_no ? " after the sample number" : ""),
                SourcePos{name, line, 1});
  }
  for (std::size_t i = 0; i < 5; ++i) {
    out.mapping.constant[i] = constant[i];
    if (!constant[i]) out.mapping.axes[i] = col_at(++col, i < 3 ? LogUnit::Mm : LogUnit::Deg);
  }
  if (first.size() > col) out.mapping.line = col_at(col + 1, LogUnit::S);
  out.mapping.period_s = period.value_or(1e-3);
  out.notes.push_back(fmt::format("no header: {}the machine's axes in order (mm, deg){}",
                                  sample_no ? "a sample number, " : "",
                                  out.mapping.line ? ", then the program line" : ""));
  if (!period) out.notes.push_back("sampling period 1 ms assumed (LinuxCNC's servo thread)");
  return out;
}

}  // namespace

Result<LogLayout> detect_log_layout(const std::string& text_in, const std::string& name,
                                    const kinematics::Machine& m,
                                    const std::array<std::optional<double>, 5>& constant) {
  std::string_view text(text_in);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  const auto names = m.axis_names();
  std::optional<double> period;
  bool halscope = false;
  // The header: the first non-numeric line followed by a numeric one of as many fields.
  std::vector<Field> header, data, data2;
  std::string header_text;
  int header_line = 0, data_line = 0, lineno = 0;
  Delimiter delim = Delimiter::Whitespace;
  std::size_t pos = 0;
  std::string prev;  // the previous non-blank line (a header candidate)
  int prev_line = 0;
  while (pos < text.size() && lineno < 100000 && data2.empty()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos) continue;
    if (auto p = stated_period_s(line)) period = p;
    if (line[first] == '#') {
      halscope = halscope || lower_ascii(line).find("sampling period is") != std::string::npos;
      continue;
    }
    const Delimiter d = detect_delimiter(line);
    const std::vector<Field> f = split(line, d);
    bool numeric = true;
    for (const Field& x : f)
      numeric = numeric && log_number(x.text, d != Delimiter::Comma).has_value();
    if (!numeric) {
      if (!data.empty()) break;  // a bad row after the first data row: parse_log reports it
      prev = std::string(line);
      prev_line = lineno;
      continue;
    }
    if (!data.empty()) {
      data2 = f;
      break;
    }
    data = f;
    data_line = lineno;
    delim = d;
    if (!prev.empty()) {
      // The header must split into as many fields as the data (with the data's separator).
      std::string_view hv(prev);
      const std::vector<Field> h = split(hv, delim);
      if (h.size() == f.size()) {
        header_text = prev;
        header_line = prev_line;
      }
    }
  }
  if (data.empty()) {
    return fail(ErrorCode::Parse, "the log has no data rows (no line of numbers only)",
                SourcePos{name, std::max(lineno, 1), 0});
  }
  if (data2.empty()) data2 = data;
  const bool decimal_comma = delim != Delimiter::Comma;
  if (header_text.empty()) {
    return headerless_layout(data, data2, decimal_comma, period, constant, name, data_line);
  }
  header = split(header_text, delim);
  std::vector<HeaderColumn> cols;
  for (const Field& f : header) cols.push_back(classify(f.text, names));
  LogLayout out;
  out.format = vendor_of(cols, halscope);
  LogMapping& map = out.mapping;
  map.constant = constant;
  const HeaderColumn* time = nullptr;
  const HeaderColumn* line = nullptr;
  std::array<const HeaderColumn*, 5> axis{};
  std::array<int, 5> both{};  // bit 1: an actual column seen, bit 2: a set-point
  for (const HeaderColumn& c : cols) {
    if (c.role == HeaderColumn::Time && !time) time = &c;
    if (c.role == HeaderColumn::Line && !line) line = &c;
    if (c.role != HeaderColumn::Position) continue;
    const auto a = static_cast<std::size_t>(c.axis);
    both[a] |= c.actual > 0 ? 1 : c.actual < 0 ? 2 : 0;
    if (!axis[a] || c.actual > axis[a]->actual) axis[a] = &c;
  }
  std::vector<std::string> missing;
  for (std::size_t i = 0; i < 5; ++i) {
    if (!axis[i] && !constant[i]) missing.push_back(names[i]);
  }
  if (!missing.empty() || (!time && !period)) {
    // A mapping to edit: what was recognised, '?' for the rest.
    std::string spec = time ? "t=" + time->name : "t=?";
    for (std::size_t i = 0; i < 5; ++i) {
      if (constant[i]) continue;
      spec += "," + names[i] + "=" + (axis[i] ? axis[i]->name : std::string("?"));
    }
    std::string have;
    for (const Field& f : header) have += (have.empty() ? "" : "; ") + std::string(f.text);
    std::string why = missing.empty()
                          ? "no time column and no sampling period"
                          : fmt::format("no position column for axis {}", fmt::join(missing, ", "));
    std::string msg = fmt::format(
        "the log's columns are not recognised: {} (header: {}); a mapping to edit: the log's "
        "column mapping '{}'",
        why, have, spec);
    if (!missing.empty()) {
      std::string zeros;
      for (const std::string& n : missing) zeros += (zeros.empty() ? "" : ",") + n + "=0";
      msg += fmt::format("; or, for an axis that was not logged, the constant axes '{}'", zeros);
    }
    if (!time && !period) msg += "; without a time column, the sampling period";
    return fail(ErrorCode::Parse, msg, SourcePos{name, header_line, 1});
  }
  std::vector<std::string> defaulted;
  if (time) {
    map.time = col(time->name, time->unit.value_or(LogUnit::S));
    if (!time->unit) defaulted.push_back(time->name + " s");
  } else {
    map.period_s = *period;
    out.notes.push_back(
        fmt::format("no time column: one row per {:g} s (the file's sampling period)", *period));
  }
  for (std::size_t i = 0; i < 5; ++i) {
    if (constant[i]) continue;
    const HeaderColumn& c = *axis[i];
    const bool linear = i < 3;
    const bool fits = c.unit && (linear ? is_linear_unit(*c.unit) : is_angle_unit(*c.unit));
    map.axes[i] = col(c.name, fits ? *c.unit : linear ? LogUnit::Mm : LogUnit::Deg);
    if (!fits) defaulted.push_back(c.name + (linear ? " mm" : " deg"));
  }
  if (line) map.line = col(line->name, LogUnit::S);
  bool took_actual = false;
  for (std::size_t i = 0; i < 5; ++i) took_actual = took_actual || (both[i] == 3);
  if (took_actual) out.notes.push_back("the actual positions (the trace also has the set-points)");
  if (!defaulted.empty()) {
    out.notes.push_back(
        fmt::format("no unit in the header for {}: assumed", fmt::join(defaulted, ", ")));
  }
  return out;
}

Result<LogLayout> log_layout(const std::string& preset, const std::string& text,
                             const std::string& name, const kinematics::Machine& m,
                             const std::array<std::optional<double>, 5>& constant, bool mapped) {
  if (preset == "auto") {
    auto l = detect_log_layout(text, name, m, constant);
    if (l || !mapped || l.error().code == ErrorCode::Io) return l;
    LogLayout out;
    out.format = "not recognised (the linuxcnc preset under the given mapping)";
    out.mapping = linuxcnc_preset(m);
    return out;
  }
  auto p = log_preset(preset, m);
  if (!p) {
    Error e = p.error();
    e.message = fmt::format("unknown log preset '{}'; allowed: auto, linuxcnc, csv", quote(preset));
    e.field = "preset";
    return Unexpected{std::move(e)};
  }
  LogLayout out;
  out.format = preset + " preset";
  out.mapping = *p;
  return out;
}

std::vector<std::string> travel_warnings(const std::vector<LogRecord>& log,
                                         const kinematics::Machine& m) {
  std::vector<std::string> out;
  if (log.empty()) return out;
  const auto names = m.axis_names();
  for (std::size_t i = 0; i < 5; ++i) {
    const double lo = i < 3 ? m.linear[i].min_mm : m.rotary[i - 3].min_rad;
    const double hi = i < 3 ? m.linear[i].max_mm : m.rotary[i - 3].max_rad;
    double vmin = log.front().axes[i], vmax = vmin;
    for (const LogRecord& r : log)
      vmin = std::min(vmin, r.axes[i]), vmax = std::max(vmax, r.axes[i]);
    if (vmin >= lo && vmax <= hi) continue;
    const double worst = vmax > hi ? vmax : vmin;
    const auto inside = [&](double f) { return vmin * f >= lo && vmax * f <= hi; };
    std::string likely;
    if (i < 3) {
      likely = inside(1e-3)   ? "in µm (unit um)"
               : inside(1e-4) ? "in 0.1 µm (scale 1e-4)"
               : inside(25.4) ? "in inch (scale 25.4)"
                              : "";
    } else {
      likely = inside(k_pi / 180.0) ? "in degrees read as rad (unit deg)"
               : inside(1e-3)       ? "in 0.001° (scale 0.001)"
                                    : "";
    }
    const double f = i < 3 ? 1.0 : 180.0 / k_pi;
    const char* u = i < 3 ? "mm" : "deg";
    out.push_back(
        fmt::format("axis {} of the log reaches {:.6g} {}, outside the machine's travel "
                    "[{:g}, {:g}] {}{}",
                    names[i], worst * f, u, lo * f, hi * f, u,
                    likely.empty() ? std::string(": check its unit and scale")
                                   : ": the column is likely " + likely));
  }
  return out;
}

double motion_start_s(const std::vector<LogRecord>& log, double tol) {
  if (log.empty()) return 0.0;
  const Axes5& a0 = log.front().axes;
  for (std::size_t i = 1; i < log.size(); ++i) {
    for (std::size_t k = 0; k < 5; ++k) {
      if (std::abs(log[i].axes[k] - a0[k]) > tol) return log[i - 1].t_s;
    }
  }
  return log.front().t_s;
}

Result<SimStats> analyze_log(const std::vector<LogRecord>& log, const Path& nominal,
                             const kinematics::Machine& m, const LogAnalysisConfig& cfg,
                             const SampleSink& sink) {
  ROTSYNC_TRY(kinematics::validate(m));
  SimStats st;
  // Feed lines of the nominal path (for feed_moves_only with a program-line column).
  bool has_lines = false;
  for (const LogRecord& r : log) has_lines = has_lines || r.program_line > 0;
  std::vector<char> feed_line;
  if (cfg.feed_moves_only && has_lines) {
    for (std::size_t i = 1; i < nominal.size(); ++i) {
      const PathPoint& p = nominal.points[i];
      if (p.motion != Motion::Feed || p.source_line <= 0) continue;
      const auto l = static_cast<std::size_t>(p.source_line);
      if (feed_line.size() <= l) feed_line.resize(l + 1, 0);
      feed_line[l] = 1;
    }
  }
  // Without a line column, the rows before the tool arrives at the path's start are the
  // approach to the program's first position, not part of its path: the arrival is the row
  // nearest to the start within the first run of rows within k_start_tol_mm of it. If no row
  // comes that near, rows count from t0 on.
  constexpr double k_start_tol_mm = 0.1;
  std::size_t first_at_start = 0;
  if (cfg.feed_moves_only && !has_lines) {
    double best = k_start_tol_mm;
    bool in_run = false;
    for (std::size_t i = 0; i < log.size(); ++i) {
      const double d =
          (kinematics::forward_tip(m, log[i].axes) - nominal.points.front().tip).norm();
      if (d <= k_start_tol_mm) {
        in_run = true;
        if (d < best) best = d, first_at_start = i;
      } else if (in_run) {
        break;
      }
    }
  }
  std::size_t hint = 1;
  bool first = true;
  double s_prev = 0.0;
  Vec3 tip_prev = Vec3::Zero();
  Sample smp;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const LogRecord& r = log[i];
    smp.index = i;
    smp.t_s = r.t_s - cfg.t0_s;
    smp.cmd = r.axes;
    smp.ref = r.axes;
    smp.tip = kinematics::forward_tip(m, r.axes);
    if (!smp.tip.allFinite()) {
      return fail(ErrorCode::NotFinite,
                  fmt::format("log line {}: the tool tip is not finite", r.file_line));
    }
    if (const double far = smp.tip.cwiseAbs().maxCoeff(); far > k_max_log_tip_mm) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("log line {}: the tool tip lies {:.3g} mm from the machine's "
                              "origin (more than {:g} mm): check the axes' units and scales",
                              r.file_line, far, k_max_log_tip_mm));
    }
    // Search around the previous match, widened by the distance moved since.
    const double reach =
        first ? nominal.length_mm() + 1.0 : cfg.search_margin_mm + (smp.tip - tip_prev).norm();
    const double lo = first ? 0.0 : s_prev - reach;
    const double hi = first ? nominal.length_mm() : s_prev + reach;
    const ClosestPoint cp = closest_point(nominal, smp.tip, lo, hi, hint);
    first = false;
    s_prev = cp.s_mm;
    tip_prev = smp.tip;
    smp.s_ref_mm = cp.s_mm;
    smp.s_near_mm = cp.s_mm;
    smp.distance_mm = cp.distance_mm;
    smp.near_segment = cp.segment;
    smp.line = nominal.points[cp.segment].source_line;
    smp.error_mm = cfg.error_dir ? (smp.tip - cp.point).dot(*cfg.error_dir) : cp.distance_mm;
    if (cfg.feed_moves_only) {
      const bool keep = has_lines ? (r.program_line > 0 &&
                                     static_cast<std::size_t>(r.program_line) < feed_line.size() &&
                                     feed_line[static_cast<std::size_t>(r.program_line)] != 0)
                                  : (i >= first_at_start && smp.t_s >= 0.0 &&
                                     nominal.points[cp.segment].motion == Motion::Feed);
      if (!keep) continue;
    }
    if (std::abs(smp.error_mm) > st.max_abs_error_mm) {
      st.max_abs_error_mm = std::abs(smp.error_mm);
      st.max_abs_error_t_s = smp.t_s;
      st.max_abs_error_s_mm = cp.s_mm;
      st.max_abs_error_line = smp.line;
      st.max_abs_error_block = nominal.points[cp.segment].block_number;
    }
    if (sink) sink(smp);
    ++st.cycles;
  }
  if (!log.empty()) st.motion_time_s = log.back().t_s - cfg.t0_s;
  return st;
}

}  // namespace rotsync::analysis
