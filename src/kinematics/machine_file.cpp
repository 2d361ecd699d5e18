#include "rotsync/kinematics/machine_file.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <optional>
#include <set>
#include <string_view>
#include <utility>

#include "rotsync/limits.hpp"

namespace rotsync::kinematics {
namespace {

/// Parse context: the source name and error helpers with key locations.
struct Ctx {
  std::string source;

  [[nodiscard]] SourcePos pos(const toml::node& n) const {
    const auto& b = n.source().begin;
    return SourcePos{source, static_cast<int>(b.line), static_cast<int>(b.column)};
  }
  [[nodiscard]] Unexpected err(ErrorCode c, const toml::node& n, const std::string& key,
                               const std::string& msg) const {
    return fail(c, fmt::format("key '{}': {}", key, msg), pos(n));
  }
};

/// Reject keys of `t` that are not in `allowed`.
Result<void> only_keys(const Ctx& c, const toml::table& t, const std::string& prefix,
                       std::initializer_list<std::string_view> allowed) {
  for (const auto& [k, v] : t) {
    bool ok = false;
    for (auto a : allowed) ok = ok || k.str() == a;
    if (!ok) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      return c.err(ErrorCode::Parse, v, prefix + std::string(k.str()),
                   fmt::format("unknown key (allowed here: {})", list));
    }
  }
  return {};
}

/// An optional number (integer or float) at key `k` of `t`.
Result<std::optional<double>> number(const Ctx& c, const toml::table& t, const std::string& prefix,
                                     std::string_view k) {
  const toml::node* n = t.get(k);
  if (!n) return std::optional<double>{};
  const std::string key = prefix + std::string(k);
  std::optional<double> v;
  if (auto f = n->value<double>()) v = *f;
  if (!v || !(n->is_floating_point() || n->is_integer())) {
    return c.err(ErrorCode::Parse, *n, key, "must be a number");
  }
  if (!std::isfinite(*v)) return c.err(ErrorCode::InvalidArgument, *n, key, "must be finite");
  // Lengths within 100 m, everything else within 1e9: every product the kinematics form
  // (rotations of offsets, squares of lengths, limits times times) stays finite and exact
  // enough.
  const bool length = k.size() > 3 && k.substr(k.size() - 3) == "_mm";
  const double bound = length ? k_max_machine_length_mm : 1e9;
  if (!(std::abs(*v) <= bound)) {
    return c.err(ErrorCode::InvalidArgument, *n, key,
                 fmt::format("must be in [-{:g}, {:g}]{} (got {:g})", bound, bound,
                             length ? " mm" : "", *v));
  }
  return v;
}

/// A non-negative dynamic limit (0 = not limited).
Result<double> limit(const Ctx& c, const toml::table& t, const std::string& prefix,
                     std::string_view k, double scale) {
  auto v = number(c, t, prefix, k);
  if (!v) return Unexpected{v.error()};
  if (!*v) return 0.0;
  if (**v < 0.0) {
    return c.err(ErrorCode::InvalidArgument, *t.get(k), prefix + std::string(k),
                 fmt::format("must be >= 0 (0 = not limited), got {}", **v));
  }
  return **v * scale;
}

Result<std::string> string(const Ctx& c, const toml::table& t, const std::string& prefix,
                           std::string_view k, bool required, const toml::node& where) {
  const toml::node* n = t.get(k);
  const std::string key = prefix + std::string(k);
  if (!n) {
    if (required) return c.err(ErrorCode::Parse, where, key, "missing (required)");
    return std::string();
  }
  if (!n->is_string()) return c.err(ErrorCode::Parse, *n, key, "must be a string");
  return std::string(*n->value<std::string_view>());
}

/// A 3-vector: [x, y, z] or, if `allow_named`, "+X", "-Y", ...
Result<std::optional<Vec3>> vec3(const Ctx& c, const toml::table& t, const std::string& prefix,
                                 std::string_view k, bool allow_named) {
  const toml::node* n = t.get(k);
  if (!n) return std::optional<Vec3>{};
  const std::string key = prefix + std::string(k);
  if (allow_named && n->is_string()) {
    const std::string s(*n->value<std::string_view>());
    if (s.size() == 2 && (s[0] == '+' || s[0] == '-') && s[1] >= 'X' && s[1] <= 'Z') {
      Vec3 v = Vec3::Zero();
      v[s[1] - 'X'] = s[0] == '+' ? 1.0 : -1.0;
      return std::optional<Vec3>{v};
    }
    return c.err(ErrorCode::InvalidArgument, *n, key,
                 fmt::format("'{}' is not one of +X, -X, +Y, -Y, +Z, -Z (or give [x, y, z])", s));
  }
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3) {
    return c.err(ErrorCode::Parse, *n, key,
                 allow_named ? "must be [x, y, z] or one of +X, -X, +Y, -Y, +Z, -Z"
                             : "must be an array of 3 numbers [x, y, z]");
  }
  Vec3 v;
  for (std::size_t i = 0; i < 3; ++i) {
    const toml::node& e = *a->get(i);
    auto f = e.value<double>();
    if (!f || !(e.is_floating_point() || e.is_integer()) || !std::isfinite(*f)) {
      return c.err(ErrorCode::Parse, e, key, "must be an array of 3 finite numbers");
    }
    if (!(std::abs(*f) <= k_max_machine_length_mm)) {
      return c.err(ErrorCode::InvalidArgument, e, key,
                   fmt::format("must be in [-{:g}, {:g}] (got {:g})", k_max_machine_length_mm,
                               k_max_machine_length_mm, *f));
    }
    v[static_cast<Eigen::Index>(i)] = *f;
  }
  return std::optional<Vec3>{v};
}

Result<void> parse_linear(const Ctx& c, const toml::table& t, const std::string& prefix,
                          LinearAxis& ax) {
  ROTSYNC_TRY(only_keys(
      c, t, prefix,
      {"min_mm", "max_mm", "max_velocity_mm_per_s", "max_accel_mm_per_s2", "max_jerk_mm_per_s3"}));
  auto lo = number(c, t, prefix, "min_mm");
  if (!lo) return Unexpected{lo.error()};
  auto hi = number(c, t, prefix, "max_mm");
  if (!hi) return Unexpected{hi.error()};
  if (*lo) ax.min_mm = **lo;
  if (*hi) ax.max_mm = **hi;
  if (!(ax.min_mm < ax.max_mm)) {
    const toml::node& n = *(*hi ? t.get("max_mm") : t.get("min_mm"));
    return c.err(ErrorCode::InvalidArgument, n, prefix + (*hi ? "max_mm" : "min_mm"),
                 fmt::format("travel needs min_mm < max_mm (got {} >= {})", ax.min_mm, ax.max_mm));
  }
  auto v = limit(c, t, prefix, "max_velocity_mm_per_s", 1.0);
  if (!v) return Unexpected{v.error()};
  auto a = limit(c, t, prefix, "max_accel_mm_per_s2", 1.0);
  if (!a) return Unexpected{a.error()};
  auto j = limit(c, t, prefix, "max_jerk_mm_per_s3", 1.0);
  if (!j) return Unexpected{j.error()};
  ax.max_velocity_mm_s = *v;
  ax.max_accel_mm_s2 = *a;
  ax.max_jerk_mm_s3 = *j;
  return {};
}

Result<void> parse_rotary(const Ctx& c, const toml::table& t, const std::string& prefix,
                          RotaryAxis& ax) {
  ROTSYNC_TRY(only_keys(c, t, prefix,
                        {"name", "mount", "direction", "centre_mm", "min_deg", "max_deg",
                         "max_velocity_deg_per_s", "max_accel_deg_per_s2", "max_jerk_deg_per_s3"}));
  auto name = string(c, t, prefix, "name", true, t);
  if (!name) return Unexpected{name.error()};
  if (name->size() != 1 || std::string("ABC").find((*name)[0]) == std::string::npos) {
    return c.err(ErrorCode::InvalidArgument, *t.get("name"), prefix + "name",
                 fmt::format("must be \"A\", \"B\" or \"C\" (got \"{}\")", *name));
  }
  ax.name = (*name)[0];
  auto mount = string(c, t, prefix, "mount", true, t);
  if (!mount) return Unexpected{mount.error()};
  if (*mount == "table") {
    ax.mount = Mount::Table;
  } else if (*mount == "head") {
    ax.mount = Mount::Head;
  } else {
    return c.err(ErrorCode::InvalidArgument, *t.get("mount"), prefix + "mount",
                 fmt::format("must be \"table\" or \"head\" (got \"{}\")", *mount));
  }
  auto dir = vec3(c, t, prefix, "direction", true);
  if (!dir) return Unexpected{dir.error()};
  if (!*dir) return c.err(ErrorCode::Parse, t, prefix + "direction", "missing (required)");
  if (std::abs((*dir)->norm() - 1.0) > 1e-6) {
    return c.err(ErrorCode::InvalidArgument, *t.get("direction"), prefix + "direction",
                 fmt::format("must be a unit vector (norm {:.9g})", (*dir)->norm()));
  }
  ax.direction = (*dir)->normalized();
  auto centre = vec3(c, t, prefix, "centre_mm", false);
  if (!centre) return Unexpected{centre.error()};
  ax.centre = *centre ? **centre : Vec3::Zero();
  auto lo = number(c, t, prefix, "min_deg");
  if (!lo) return Unexpected{lo.error()};
  auto hi = number(c, t, prefix, "max_deg");
  if (!hi) return Unexpected{hi.error()};
  ax.min_rad = *lo ? deg_to_rad(**lo) : -std::numeric_limits<double>::infinity();
  ax.max_rad = *hi ? deg_to_rad(**hi) : std::numeric_limits<double>::infinity();
  if (!(ax.min_rad < ax.max_rad)) {
    const toml::node& n = *(*hi ? t.get("max_deg") : t.get("min_deg"));
    return c.err(ErrorCode::InvalidArgument, n, prefix + (*hi ? "max_deg" : "min_deg"),
                 "travel needs min_deg < max_deg");
  }
  const double k = deg_to_rad(1.0);
  auto v = limit(c, t, prefix, "max_velocity_deg_per_s", k);
  if (!v) return Unexpected{v.error()};
  auto a = limit(c, t, prefix, "max_accel_deg_per_s2", k);
  if (!a) return Unexpected{a.error()};
  auto j = limit(c, t, prefix, "max_jerk_deg_per_s3", k);
  if (!j) return Unexpected{j.error()};
  ax.max_velocity_rad_s = *v;
  ax.max_accel_rad_s2 = *a;
  ax.max_jerk_rad_s3 = *j;
  return {};
}

/// A reference point table ([home], [second_reference]): X_mm Y_mm Z_mm and the rotary
/// axes by name (B_deg, C_deg); an axis left out takes the default (reference_point).
Result<void> parse_reference(const Ctx& c, const toml::table& root, std::string_view key, int which,
                             Machine& m) {
  const toml::node* n = root.get(key);
  if (!n) return {};
  const std::string k(key);
  const toml::table* t = n->as_table();
  if (!t)
    return c.err(ErrorCode::Parse, *n, k,
                 "must be a table (X_mm, Y_mm, Z_mm and the rotary axes' <name>_deg)");
  const std::string r1 = fmt::format("{}_deg", m.rotary[0].name);
  const std::string r2 = fmt::format("{}_deg", m.rotary[1].name);
  ROTSYNC_TRY(only_keys(c, *t, k + ".", {"X_mm", "Y_mm", "Z_mm", r1, r2}));
  Axes5 a = reference_point(m, which);
  const std::string names[5] = {"X_mm", "Y_mm", "Z_mm", r1, r2};
  for (std::size_t i = 0; i < 5; ++i) {
    auto v = number(c, *t, k + ".", names[i]);
    if (!v) return Unexpected{v.error()};
    if (*v) a[i] = i < 3 ? **v : deg_to_rad(**v);
  }
  const std::string bad = travel_violation(m, a);
  if (!bad.empty()) {
    return c.err(ErrorCode::InvalidArgument, *n, k, fmt::format("puts axis {}", bad));
  }
  m.reference[static_cast<std::size_t>(which)] = a;
  return {};
}

Result<Machine> parse_doc(const Ctx& c, const toml::table& root) {
  ROTSYNC_TRY(only_keys(c, root, "",
                        {"name", "description", "type", "tool_length_mm", "linear", "rotary",
                         "home", "second_reference"}));
  Machine m;
  auto name = string(c, root, "", "name", true, root);
  if (!name) return Unexpected{name.error()};
  if (name->empty())
    return c.err(ErrorCode::InvalidArgument, *root.get("name"), "name", "must not be empty");
  m.name = *name;
  auto desc = string(c, root, "", "description", false, root);
  if (!desc) return Unexpected{desc.error()};
  m.description = *desc;
  auto type = string(c, root, "", "type", true, root);
  if (!type) return Unexpected{type.error()};
  auto tl = number(c, root, "", "tool_length_mm");
  if (!tl) return Unexpected{tl.error()};
  m.tool_length_mm = *tl ? **tl : 0.0;

  if (const toml::node* ln = root.get("linear")) {
    const toml::table* lt = ln->as_table();
    if (!lt) return c.err(ErrorCode::Parse, *ln, "linear", "must be a table ([linear.X] ...)");
    ROTSYNC_TRY(only_keys(c, *lt, "linear.", {"X", "Y", "Z"}));
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string an(1, static_cast<char>('X' + i));
      if (const toml::node* an_n = lt->get(an)) {
        const toml::table* at = an_n->as_table();
        if (!at) return c.err(ErrorCode::Parse, *an_n, "linear." + an, "must be a table");
        ROTSYNC_TRY(parse_linear(c, *at, "linear." + an + ".", m.linear[i]));
      }
    }
  }
  const toml::node* rn = root.get("rotary");
  if (!rn) return c.err(ErrorCode::Parse, root, "rotary", "missing: give two [[rotary]] tables");
  const toml::array* ra = rn->as_array();
  if (!ra || ra->size() != 2 || !ra->is_array_of_tables()) {
    return c.err(ErrorCode::Parse, *rn, "rotary",
                 "must be exactly two [[rotary]] tables (R1 then R2, in chain order)");
  }
  for (std::size_t i = 0; i < 2; ++i) {
    ROTSYNC_TRY(
        parse_rotary(c, *ra->get(i)->as_table(), fmt::format("rotary[{}].", i), m.rotary[i]));
  }
  ROTSYNC_TRY(parse_reference(c, root, "home", 0, m));
  ROTSYNC_TRY(parse_reference(c, root, "second_reference", 1, m));
  const char* actual = to_string(kinematic_type(m));
  if (*type != "table-table" && *type != "head-head" && *type != "head-table") {
    return c.err(
        ErrorCode::InvalidArgument, *root.get("type"), "type",
        fmt::format("must be \"table-table\", \"head-head\" or \"head-table\" (got \"{}\")",
                    *type));
  }
  if (*type != actual) {
    return c.err(ErrorCode::InvalidArgument, *root.get("type"), "type",
                 fmt::format("\"{}\" does not match the rotary mounts ({} + {} is {})", *type,
                             m.rotary[0].mount == Mount::Table ? "table" : "head",
                             m.rotary[1].mount == Mount::Table ? "table" : "head", actual));
  }
  if (auto v = validate(m); !v) {
    Error e = v.error();
    e.where = c.pos(*rn);
    return Unexpected{e};
  }
  return m;
}

/// A TOML basic string: quoted, with backslash, quote and control characters escaped, so
/// that any name or description reads back unchanged.
std::string quoted(const std::string& v) {
  std::string o = "\"";
  for (const char ch : v) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      o += '\\';
      o += ch;
    } else if (c < 0x20 || c == 0x7f) {
      o += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
    } else {
      o += ch;
    }
  }
  return o + "\"";
}

/// Shortest text that reads back to the same double.
std::string num(double v) { return fmt::format("{}", v); }

/// Degrees from radians, at 15 significant digits (so -120° prints as -120, not
/// -119.99999999999999; reading it back gives the same radians).
std::string deg(double rad) { return fmt::format("{:.15g}", rad_to_deg(rad)); }

std::string vec(const Vec3& v) {
  return fmt::format("[{}, {}, {}]", num(v.x()), num(v.y()), num(v.z()));
}

/// "+X" etc. for an axis-aligned unit vector, else [x, y, z].
std::string direction(const Vec3& d) {
  for (int i = 0; i < 3; ++i) {
    for (double s : {1.0, -1.0}) {
      Vec3 e = Vec3::Zero();
      e[i] = s;
      if ((d - e).norm() == 0.0) return fmt::format("\"{}{}\"", s > 0 ? '+' : '-', char('X' + i));
    }
  }
  return vec(d);
}

/// Where the first non-ASCII character outside a string or a comment is (TOML allows them only
/// there), as {line, column} counted in characters from 1; none if there is none. toml++ 3.3
/// must not see such a character: where it looks for whitespace, U+00A1..U+0499 reach its
/// `TOML_UNREACHABLE` (undefined behaviour; found by fuzz_machine_file with a bare key "_Є").
std::optional<std::pair<int, int>> non_ascii_outside_strings(std::string_view t) {
  int line = 1, column = 1;
  std::string_view close;  // the open string's closing quotes; empty outside a string
  bool comment = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n') {
      ++line, column = 1, comment = false;
      if (close.size() == 1) close = {};  // an unclosed one-line string: toml++ reports it
      continue;
    }
    if ((u & 0xC0) != 0x80) ++column;  // a UTF-8 continuation byte is not a character
    if (comment) continue;
    if (!close.empty()) {
      if (c == '\\' && close[0] == '"' && i + 1 < t.size() && t[i + 1] != '\n') {
        ++i;  // the escaped character (a line-ending backslash is counted as the line's end)
        if ((static_cast<unsigned char>(t[i]) & 0xC0) != 0x80) ++column;
      } else if (t.substr(i, close.size()) == close) {
        i += close.size() - 1, column += static_cast<int>(close.size()) - 1, close = {};
      }
      continue;
    }
    if (c == '#') {
      comment = true;
    } else if (c == '"' || c == '\'') {
      const bool multi = t.substr(i, 3) == std::string_view(c == '"' ? "\"\"\"" : "\'\'\'");
      close = t.substr(i, multi ? 3 : 1);
      if (multi) i += 2, column += 2;
    } else if (u >= 0x80) {
      return std::pair{line, column - 1};
    }
  }
  return std::nullopt;
}

}  // namespace

Result<Machine> parse_machine_toml(std::string_view text, const std::string& source) {
  const Ctx c{source};
  if (const auto at = non_ascii_outside_strings(text)) {
    return fail(ErrorCode::Parse,
                "a non-ASCII character outside a string or a comment (TOML allows them only "
                "in strings and comments)",
                SourcePos{source, at->first, at->second});
  }
#if TOML_EXCEPTIONS
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    return fail(ErrorCode::Parse, std::string(e.description()),
                SourcePos{source, static_cast<int>(b.line), static_cast<int>(b.column)});
  }
  return parse_doc(c, root);
#else
  toml::parse_result r = toml::parse(text, source);
  if (!r) {
    const auto& b = r.error().source().begin;
    return fail(ErrorCode::Parse, std::string(r.error().description()),
                SourcePos{source, static_cast<int>(b.line), static_cast<int>(b.column)});
  }
  return parse_doc(c, r.table());
#endif
}

namespace {

/// An axis's travel (each end where finite) and its velocity, acceleration and jerk limits,
/// written through `put` in `unit` (mm or deg): min, max, velocity, acceleration, jerk.
void put_limits(std::string& o, const char* unit, std::string (*put)(double),
                const std::array<double, 5>& v) {
  if (std::isfinite(v[0])) o += fmt::format("min_{} = {}\n", unit, put(v[0]));
  if (std::isfinite(v[1])) o += fmt::format("max_{} = {}\n", unit, put(v[1]));
  o += fmt::format(
      "max_velocity_{0}_per_s = {1}\nmax_accel_{0}_per_s2 = {2}\nmax_jerk_{0}_per_s3 = {3}\n\n",
      unit, put(v[2]), put(v[3]), put(v[4]));
}

}  // namespace

std::string machine_to_toml(const Machine& m) {
  std::string o;
  o += fmt::format("# rotsync machine description (docs/machines.md documents every key).\n");
  o += fmt::format("name = {}\n", quoted(m.name));
  o += fmt::format("description = {}\n", quoted(m.description));
  o += fmt::format("type = \"{}\"  # table-table | head-head | head-table\n",
                   to_string(kinematic_type(m)));
  o += fmt::format("tool_length_mm = {}  # gauge point to tool tip along the tool vector\n\n",
                   num(m.tool_length_mm));
  for (const LinearAxis& ax : m.linear) {
    o += fmt::format("[linear.{}]\n", ax.name);
    put_limits(o, "mm", num,
               {ax.min_mm, ax.max_mm, ax.max_velocity_mm_s, ax.max_accel_mm_s2, ax.max_jerk_mm_s3});
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const RotaryAxis& ax = m.rotary[i];
    o += fmt::format("[[rotary]]  # R{}: {}\n", i + 1,
                     ax.mount == Mount::Table
                         ? (i == 0 ? "nearer the machine base" : "nearer the table")
                         : (i == 0 ? "nearer the ram" : "nearer the spindle"));
    o += fmt::format("name = \"{}\"\nmount = \"{}\"\n", ax.name,
                     ax.mount == Mount::Table ? "table" : "head");
    o += fmt::format("direction = {}  # +angle = right-hand rotation about it\n",
                     direction(ax.direction));
    o += fmt::format("centre_mm = {}  # a point on the axis{}\n", vec(ax.centre),
                     ax.mount == Mount::Head ? ", relative to the gauge point" : ", MCS at home");
    put_limits(
        o, "deg", deg,
        {ax.min_rad, ax.max_rad, ax.max_velocity_rad_s, ax.max_accel_rad_s2, ax.max_jerk_rad_s3});
  }
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& r = m.reference[k];
    if (!r) continue;
    o += fmt::format("[{}]  # machine axes at the {} (G{})\n", k == 0 ? "home" : "second_reference",
                     k == 0 ? "home position" : "second reference point", k == 0 ? 28 : 30);
    o += fmt::format("X_mm = {}\nY_mm = {}\nZ_mm = {}\n{}_deg = {}\n{}_deg = {}\n\n", num((*r)[0]),
                     num((*r)[1]), num((*r)[2]), m.rotary[0].name, deg((*r)[3]), m.rotary[1].name,
                     deg((*r)[4]));
  }
  return o;
}

}  // namespace rotsync::kinematics
