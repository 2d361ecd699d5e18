#include "rotsync/analysis/log_import.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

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
  if (d == Delimiter::Whitespace) {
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
  const char sep = d == Delimiter::Comma ? ',' : ';';
  std::size_t start = 0;
  while (true) {
    const std::size_t k = line.find(sep, start);
    std::string_view f = line.substr(start, k == std::string_view::npos ? std::string_view::npos : k - start);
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

}  // namespace

double unit_factor(LogUnit u) noexcept {
  switch (u) {
    case LogUnit::S: return 1.0;
    case LogUnit::Ms: return 1e-3;
    case LogUnit::Us: return 1e-6;
    case LogUnit::Mm: return 1.0;
    case LogUnit::Um: return 1e-3;
    case LogUnit::Deg: return k_pi / 180.0;
    case LogUnit::Rad: return 1.0;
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
              fmt::format("--preset must be linuxcnc or csv (got '{}')", name));
}

Result<LogMapping> apply_column_spec(LogMapping map, const std::string& spec,
                                     const kinematics::Machine& m) {
  const auto names = m.axis_names();
  std::size_t start = 0;
  while (start <= spec.size()) {
    const std::size_t comma = spec.find(',', start);
    const std::string item = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? spec.size() + 1 : comma + 1;
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("--columns: '{}' is not KEY=COLUMN; allowed: {}", quote(item), k_columns_help));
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
                  fmt::format("--columns: unknown key '{}'; allowed: t, {}, {}, {}, {}, {}, line",
                              key, names[0], names[1], names[2], names[3], names[4]));
    }
    std::string column = parts[0];
    double sign = 1.0;
    if (!column.empty() && column[0] == '-') {
      sign = -1.0;
      column.erase(0, 1);
    }
    if (column.empty() || (column[0] == '#' && (!to_double(column.substr(1)) ||
                                                *to_double(column.substr(1)) < 1))) {
      return fail(ErrorCode::InvalidArgument,
                  fmt::format("--columns: '{}': COLUMN must be a header name or #N (N >= 1)", quote(item)));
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
                      fmt::format("--columns: '{}': {} must be a finite number{}", item,
                                  is_scale ? "scale" : "offset", is_scale ? " other than 0" : ""));
        }
        (is_scale ? cm.scale : offset_in_unit) = *v;
        continue;
      }
      auto u = parse_unit(a);
      const bool ok = u && ((kind == Time && is_time_unit(*u)) ||
                            (kind == Linear && is_linear_unit(*u)) ||
                            (kind == Angle && is_angle_unit(*u)));
      if (!ok || kind == Line) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("--columns: '{}': unit '{}' not allowed for {}; allowed: {}", item,
                                a, key,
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

Result<std::vector<LogRecord>> parse_log(const std::string& text, const std::string& name,
                                         const LogMapping& map, Delimiter delim) {
  auto where = [&](int line, int column) { return SourcePos{name, line, column}; };
  std::vector<LogRecord> out;
  // Resolved field index of every mapped column: time, 5 axes, line.
  std::array<const ColumnMap*, 7> maps{map.time ? &*map.time : nullptr, &map.axes[0], &map.axes[1],
                                       &map.axes[2], &map.axes[3], &map.axes[4],
                                       map.line ? &*map.line : nullptr};
  std::array<int, 7> idx{};
  idx.fill(-1);
  bool resolved = false;
  std::size_t expected_fields = 0;
  std::size_t pos = 0;
  int lineno = 0;
  double prev_t = -std::numeric_limits<double>::infinity();
  int prev_t_line = 0;
  if (!map.time && !(map.period_s > 0.0 && std::isfinite(map.period_s))) {
    return fail(ErrorCode::InvalidArgument,
                "the log needs a time column (--columns t=COLUMN) or a sampling period > 0 s (--period)");
  }
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string_view line(text.data() + pos, nl - pos);
    pos = nl + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') continue;
    if (delim == Delimiter::Auto) {
      delim = line.find(',') != std::string_view::npos   ? Delimiter::Comma
              : line.find(';') != std::string_view::npos ? Delimiter::Semicolon
                                                         : Delimiter::Whitespace;
    }
    const std::vector<Field> f = split(line, delim);
    if (!resolved) {
      resolved = true;
      expected_fields = f.size();
      bool header = false;
      for (const Field& x : f) header = header || !to_double(x.text);
      for (std::size_t k = 0; k < maps.size(); ++k) {
        const ColumnMap* c = maps[k];
        if (!c) continue;
        if (c->column[0] == '#') {
          idx[k] = static_cast<int>(*to_double(c->column.substr(1))) - 1;
          if (idx[k] >= static_cast<int>(f.size())) {
            return fail(ErrorCode::Parse,
                        fmt::format("column {} is mapped but lines have {} fields", c->column, f.size()),
                        where(lineno, static_cast<int>(line.size()) + 1));
          }
          continue;
        }
        if (!header) {
          return fail(ErrorCode::Parse,
                      fmt::format("the log has no header line, so column '{}' must be given as #N "
                                  "(--columns)", c->column),
                      where(lineno, 1));
        }
        for (std::size_t j = 0; j < f.size(); ++j) {
          if (f[j].text == c->column) idx[k] = static_cast<int>(j);
        }
        if (idx[k] < 0) {
          std::string have;
          for (const Field& x : f) {
            if (!have.empty()) have += ' ';
            have += x.text;
          }
          if (k == 6) continue;  // the program line column is optional
          return fail(ErrorCode::Parse,
                      fmt::format("missing column '{}' (header has: {})", c->column, have),
                      where(lineno, 1));
        }
      }
      if (header) continue;
    }
    if (f.size() != expected_fields) {
      const int c = f.size() < expected_fields ? static_cast<int>(line.size()) + 1
                                               : f[expected_fields].column;
      return fail(ErrorCode::Parse,
                  fmt::format("{} fields, expected {} ({} field)", f.size(), expected_fields,
                              f.size() < expected_fields ? "missing" : "extra"),
                  where(lineno, c));
    }
    std::array<double, 7> v{};
    for (std::size_t k = 0; k < maps.size(); ++k) {
      if (!maps[k] || idx[k] < 0) continue;
      const Field& x = f[static_cast<std::size_t>(idx[k])];
      auto d = to_double(x.text);
      if (d && k == 6 && !(std::abs(*d) < 2e9)) d.reset();  // a program line is an int
      if (!d) {
        return fail(ErrorCode::Parse,
                    x.text.empty()
                        ? fmt::format("missing value (column '{}')", maps[k]->column)
                        : fmt::format("'{}' is not a number (column '{}')", quote(x.text), maps[k]->column),
                    where(lineno, x.column));
      }
      v[k] = k == 6 ? *d : maps[k]->sign * maps[k]->scale * *d * unit_factor(maps[k]->unit) + maps[k]->offset;
    }
    LogRecord r;
    r.file_line = lineno;
    r.t_s = map.time ? v[0] : static_cast<double>(out.size()) * map.period_s;
    for (std::size_t i = 0; i < 5; ++i) r.axes[i] = v[i + 1];
    r.program_line = idx[6] >= 0 ? static_cast<int>(v[6]) : 0;
    if (map.time && !(r.t_s > prev_t)) {
      return fail(ErrorCode::Parse,
                  fmt::format("time {} s does not increase (line {} has {} s)", r.t_s, prev_t_line, prev_t),
                  where(lineno, f[static_cast<std::size_t>(idx[0])].column));
    }
    prev_t = r.t_s;
    prev_t_line = lineno;
    out.push_back(r);
  }
  if (out.empty()) {
    return fail(ErrorCode::Parse, text.empty() ? "the log is empty" : "the log has no data rows",
                where(std::max(lineno, 1), 0));
  }
  return out;
}

Result<std::vector<LogRecord>> read_log(const std::filesystem::path& file, const LogMapping& map,
                                        Delimiter delim) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    return fail(ErrorCode::Io, fmt::format("cannot read log '{}'", file.string()));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_log(ss.str(), file.string(), map, delim);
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
    // Search around the previous match, widened by the distance moved since.
    const double reach = first ? nominal.length_mm() + 1.0
                               : cfg.search_margin_mm + (smp.tip - tip_prev).norm();
    const double lo = first ? 0.0 : s_prev - reach;
    const double hi = first ? nominal.length_mm() : s_prev + reach;
    const ClosestPoint cp = closest_point(nominal, smp.tip, lo, hi, hint);
    first = false;
    s_prev = cp.s_mm;
    tip_prev = smp.tip;
    smp.s_ref_mm = cp.s_mm;
    smp.s_near_mm = cp.s_mm;
    smp.distance_mm = cp.distance_mm;
    smp.error_mm = cfg.error_dir ? (smp.tip - cp.point).dot(*cfg.error_dir) : cp.distance_mm;
    if (std::abs(smp.error_mm) > st.max_abs_error_mm) {
      st.max_abs_error_mm = std::abs(smp.error_mm);
      st.max_abs_error_t_s = smp.t_s;
      st.max_abs_error_s_mm = cp.s_mm;
    }
    if (sink) sink(smp);
    ++st.cycles;
  }
  if (!log.empty()) st.motion_time_s = log.back().t_s - cfg.t0_s;
  return st;
}

}  // namespace rotsync::analysis
