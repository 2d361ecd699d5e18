#include "rotsync/report/series.hpp"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>
#include <optional>
#include <system_error>
#include <utility>

#include "json_text.hpp"
#include "rotsync/named.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/npz.hpp"
#include "row_file.hpp"

namespace rotsync::report {

namespace {

constexpr Named<SeriesFormat> k_series_formats[] = {
    {SeriesFormat::Csv, "csv"}, {SeriesFormat::Npz, "npz"}, {SeriesFormat::None, "none"}};

}  // namespace

Result<SeriesFormat> parse_series_format(std::string_view text) {
  if (const auto f = parse_named(k_series_formats, text)) return *f;
  return fail(ErrorCode::InvalidArgument,
              fmt::format("series format must be csv, npz or none (got '{}')", text));
}

std::string_view to_string(SeriesFormat f) noexcept { return name_of(k_series_formats, f, "none"); }

std::string_view series_key(std::string_view file_name) noexcept {
  if (file_name.empty()) return "";
  return file_name.ends_with(".npz") ? "series_npz" : "series_csv";
}

std::vector<std::string> series_columns(const kinematics::Machine& m, bool actual) {
  const auto names = m.axis_names();
  std::vector<std::string> c{"t_s", "s_ref_mm"};
  auto axes = [&](const char* kind) {
    for (std::size_t i = 0; i < 5; ++i) {
      c.push_back(fmt::format("{}_{}_{}", names[i], kind, i < 3 ? "mm" : "deg"));
    }
  };
  axes("ref");
  axes("cmd");
  for (const char* n : {"tip_x_mm", "tip_y_mm", "tip_z_mm", "contour_error_mm", "distance_mm"}) {
    c.emplace_back(n);
  }
  if (actual) {
    axes("act");
    for (const char* n : {"tip_act_x_mm", "tip_act_y_mm", "tip_act_z_mm", "contour_error_act_mm",
                          "distance_act_mm"}) {
      c.emplace_back(n);
    }
  }
  c.emplace_back("line");  // the NC line of the path segment nearest to the tool tip
  return c;
}

std::string series_header(const kinematics::Machine& m, bool actual) {
  std::string h;
  for (const std::string& c : series_columns(m, actual)) h += (h.empty() ? "" : ",") + c;
  return h + "\n";
}

namespace {

/// The values of one row in column order (series_columns); returns the count.
std::size_t row_values(const Sample& s, bool actual, double* v) {
  std::size_t n = 0;
  v[n++] = s.t_s;
  v[n++] = s.s_ref_mm;
  auto axes = [&](const Axes5& a) {
    v[n++] = a[0], v[n++] = a[1], v[n++] = a[2];
    v[n++] = rad_to_deg(a[3]), v[n++] = rad_to_deg(a[4]);
  };
  axes(s.ref);
  axes(s.cmd);
  v[n++] = s.tip.x(), v[n++] = s.tip.y(), v[n++] = s.tip.z();
  v[n++] = s.error_mm, v[n++] = s.distance_mm;
  if (actual) {
    axes(s.act);
    v[n++] = s.tip_act.x(), v[n++] = s.tip_act.y(), v[n++] = s.tip_act.z();
    v[n++] = s.error_act_mm, v[n++] = s.distance_act_mm;
  }
  v[n++] = static_cast<double>(s.line);
  return n;
}

constexpr std::size_t k_max_columns = detail::k_max_row_columns;
using detail::ColumnFormat;
using detail::FieldCache;
using detail::k_max_field;
using detail::k_max_row;

constexpr std::array<std::uint64_t, 20> k_pow10 = [] {
  std::array<std::uint64_t, 20> p{};
  p[0] = 1;
  for (std::size_t i = 1; i < p.size(); ++i) p[i] = p[i - 1] * 10;
  return p;
}();

constexpr std::array<char, 200> k_digit_pairs = [] {
  std::array<char, 200> d{};
  for (std::size_t i = 0; i < 100; ++i) {
    d[2 * i] = static_cast<char>('0' + i / 10);
    d[2 * i + 1] = static_cast<char>('0' + i % 10);
  }
  return d;
}();

// A 128-bit integer for exact rounding (a GCC/Clang extension; __extension__ keeps
// -Wpedantic quiet).
__extension__ typedef unsigned __int128 u128;

/// Exactly 9 decimal digits of v (< 10^9) at p: v / 10^8 as a 57-bit binary fraction
/// (rounded up), then each next two digits from the fraction times 100. Exact: the rounding
/// adds less than 1e9 * 0.25 / 2^57 * 10^8 < 0.17 of a unit of the last pair, and the
/// fraction times 100 stays below 2^64.
void put_digits9(char* p, std::uint64_t v) {
  constexpr std::uint64_t mask = (std::uint64_t{1} << 57) - 1;
  std::uint64_t y = v * 1441151881ULL;  // ceil(2^57 / 10^8)
  *p = static_cast<char>('0' + (y >> 57));
  for (int i = 0; i < 4; ++i) {
    y = (y & mask) * 100;
    std::memcpy(p + 1 + 2 * i, &k_digit_pairs[2 * (y >> 57)], 2);
  }
}

/// Exactly N decimal digits of v (< 10^N) at p, two at a time; more than 4 digits as two
/// independent halves.
template <int N>
void put_digits(char* p, std::uint64_t v) {
  if constexpr (N == 9) {
    put_digits9(p, v);
  } else if constexpr (N > 4) {
    constexpr int lo = N / 2;
    put_digits<N - lo>(p, v / k_pow10[lo]);
    put_digits<lo>(p + (N - lo), v % k_pow10[lo]);
  } else {
    int i = N;
    for (; i >= 2; i -= 2) {
      std::memcpy(p + i - 2, &k_digit_pairs[2 * (v % 100)], 2);
      v /= 100;
    }
    if (i == 1) p[0] = static_cast<char>('0' + v);
  }
}

/// The number of decimal digits of v (1 for 0).
int decimal_digits(std::uint64_t v) {
  if (v < 10) return 1;
  if (v < 100) return 2;
  if (v < 1000) return 3;
  int n = 4;
  for (; n < 20 && v >= k_pow10[static_cast<std::size_t>(n)]; ++n) {
  }
  return n;
}

/// v in decimal without leading zeros at p; returns the end.
char* put_uint(char* p, std::uint64_t v) {
  if (v < 10) {
    *p = static_cast<char>('0' + v);
    return p + 1;
  }
  if (v < 100) {
    std::memcpy(p, &k_digit_pairs[2 * v], 2);
    return p + 2;
  }
  const int n = decimal_digits(v);
  char* const end = p + n;
  char* b = end;
  for (; v >= 100; v /= 100) {
    b -= 2;
    std::memcpy(b, &k_digit_pairs[2 * (v % 100)], 2);
  }
  if (v >= 10) {
    std::memcpy(b - 2, &k_digit_pairs[2 * v], 2);
  } else {
    b[-1] = static_cast<char>('0' + v);
  }
  return end;
}

/// |x| = m * 2^e exactly, m < 2^53 (x finite).
struct Binary {
  std::uint64_t m;
  int e;
  bool normal;
};
Binary decompose(double x) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  const std::uint64_t m = bits & ((std::uint64_t{1} << 52) - 1);
  if (biased == 0) return {m, -1074, false};  // subnormal (or zero)
  return {m | (std::uint64_t{1} << 52), biased - 1075, true};
}

/// round(n / 2^sh), ties to even (printf's and fmt's rounding of the exact value), sh < 128,
/// the quotient below 2^64. Shifts below 64 (|x| above about 2^-11 in %.9f) in 64-bit halves.
std::uint64_t shift_round(u128 n, int sh) {
  if (sh == 0) return static_cast<std::uint64_t>(n);
  if (sh < 64) {
    const auto lo = static_cast<std::uint64_t>(n), hi = static_cast<std::uint64_t>(n >> 64);
    const std::uint64_t q = (lo >> sh) | (hi << (64 - sh));
    const std::uint64_t r = lo << (64 - sh);  // the bits shifted out, at the top
    constexpr std::uint64_t half = std::uint64_t{1} << 63;
    return q + ((r > half || (r == half && (q & 1) != 0)) ? 1 : 0);
  }
  const auto q = static_cast<std::uint64_t>(n >> sh);
  const u128 r = n & ((static_cast<u128>(1) << sh) - 1);
  const u128 half = static_cast<u128>(1) << (sh - 1);
  return q + ((r > half || (r == half && (q & 1) != 0)) ? 1 : 0);
}

/// printf's %.{P}f of `x` (P <= 9), correctly rounded: exact integer arithmetic on the
/// double's mantissa for |x| < 1e9, else std::to_chars. `p` has room for k_max_field
/// characters; returns the end.
template <int P>
char* put_fixed(char* p, double x) {
  if (!(std::abs(x) < 1e9)) {
    return std::to_chars(p, p + k_max_field, x, std::chars_format::fixed, P).ptr;
  }
  constexpr std::uint64_t scale = k_pow10[P];
  const Binary b = decompose(x);
  // |x| = m * 2^e; the digits are round(m * 10^P * 2^e) (< 1e18: |x| < 1e9).
  const u128 n = static_cast<u128>(b.m) * scale;
  std::uint64_t q = 0;
  if (b.e >= 0) {
    q = static_cast<std::uint64_t>(n << b.e);
  } else if (b.e > -100) {  // n < 2^83: for -e >= 100 the value rounds to 0
    q = shift_round(n, -b.e);
  }
  if (std::signbit(x)) *p++ = '-';
  p = put_uint(p, q / scale);
  if constexpr (P > 0) {
    *p++ = '.';
    put_digits<P>(p, q % scale);
    p += P;
  }
  return p;
}

/// The D significant digits of |x| (x finite, not 0), correctly rounded: q in
/// [10^(D-1), 10^D) and the decimal exponent X of the rounded value (|x| ~ q * 10^(X-D+1)).
/// False where the exact arithmetic does not fit in 128 bits (|x| outside about
/// [10^(D-20), 2^52], or subnormal): then std::to_chars formats it.
template <int D>
bool significant_digits(double x, std::uint64_t& q, int& X) {
  const Binary b = decompose(x);
  if (!b.normal || b.e >= 0) return false;
  // 2^e2 <= |x| < 2^(e2+1): X is floor(e2 log10 2) or one more.
  const int e2 = b.e + 52;
  X = static_cast<int>(std::floor(e2 * 0.30102999566398120));
  for (int attempt = 0; attempt < 3; ++attempt) {
    const int k = D - 1 - X;
    if (k < 0 || k > 19) return false;
    // m < 2^53, 10^k < 2^64: n < 2^117; -e <= 86 for |x| >= 1e-10 (k <= 19).
    const u128 n = static_cast<u128>(b.m) * k_pow10[static_cast<std::size_t>(k)];
    if (-b.e >= 128) return false;
    q = shift_round(n, -b.e);
    if (q >= k_pow10[D]) {
      ++X;
    } else if (q < k_pow10[D - 1]) {
      --X;
    } else {
      return true;
    }
  }
  return false;
}

/// "e+05", "e-10", "e+100": the exponent of %e (at least two digits).
char* put_exponent(char* p, int X) {
  *p++ = 'e';
  *p++ = X < 0 ? '-' : '+';
  const auto a = static_cast<std::uint64_t>(X < 0 ? -X : X);
  if (a < 10) *p++ = '0';
  return put_uint(p, a);
}

/// printf's %.{P}e of `x`, correctly rounded (std::to_chars where significant_digits cannot).
template <int P>
char* put_scientific(char* p, double x) {
  std::uint64_t q = 0;
  int X = 0;
  if (x == 0.0 || !std::isfinite(x) || !significant_digits<P + 1>(x, q, X)) {
    return std::to_chars(p, p + k_max_field, x, std::chars_format::scientific, P).ptr;
  }
  if (std::signbit(x)) *p++ = '-';
  *p++ = static_cast<char>('0' + q / k_pow10[P]);
  *p++ = '.';
  put_digits<P>(p, q % k_pow10[P]);
  return put_exponent(p + P, X);
}

/// printf's %.{P}g of `x`: P significant digits, fixed for -4 <= X < P, trailing zeros (and
/// a bare point) removed.
template <int P>
char* put_general(char* p, double x) {
  std::uint64_t q = 0;
  int X = 0;
  if (x == 0.0 || !std::isfinite(x) || !significant_digits<P>(x, q, X)) {
    return std::to_chars(p, p + k_max_field, x, std::chars_format::general, P).ptr;
  }
  if (std::signbit(x)) *p++ = '-';
  char d[P];
  put_digits<P>(d, q);
  int last = P - 1;  // the last digit kept: trailing zeros go (d[0] is not 0)
  while (last > 0 && d[last] == '0') --last;
  if (X < -4 || X >= P) {
    *p++ = d[0];
    if (last > 0) {
      *p++ = '.';
      std::memcpy(p, d + 1, static_cast<std::size_t>(last));
      p += last;
    }
    return put_exponent(p, X);
  }
  if (X < 0) {  // 0.000ddd
    *p++ = '0';
    *p++ = '.';
    for (int i = -1; i > X; --i) *p++ = '0';
    std::memcpy(p, d, static_cast<std::size_t>(last + 1));
    return p + last + 1;
  }
  std::memcpy(p, d, static_cast<std::size_t>(X + 1));  // the integer digits
  p += X + 1;
  if (last > X) {
    *p++ = '.';
    std::memcpy(p, d + X + 1, static_cast<std::size_t>(last - X));
    p += last - X;
  }
  return p;
}

/// The CSV formats of the series columns (series_columns): t_s %.6f, s_ref_mm %.9g, axes and
/// tips %.9f, errors and distances %.9e, the line an integer.
std::vector<ColumnFormat> series_formats(bool actual) {
  std::vector<ColumnFormat> f{ColumnFormat::Fixed6, ColumnFormat::General9};
  f.insert(f.end(), 13, ColumnFormat::Fixed9);  // 5 reference, 5 commanded axes, 3 tips
  f.insert(f.end(), 2, ColumnFormat::Scientific9);
  if (actual) {
    f.insert(f.end(), 8, ColumnFormat::Fixed9);  // 5 actual axes, 3 tips
    f.insert(f.end(), 2, ColumnFormat::Scientific9);
  }
  f.push_back(ColumnFormat::Integer);
  return f;
}

/// `x` in `format` at `p`; returns the end.
char* put_value(char* p, ColumnFormat format, double x) {
  switch (format) {
    case ColumnFormat::Fixed6:
      return put_fixed<6>(p, x);
    case ColumnFormat::Fixed9:
      return put_fixed<9>(p, x);
    case ColumnFormat::General9:
      return put_general<9>(p, x);
    case ColumnFormat::Scientific9:
      return put_scientific<9>(p, x);
    case ColumnFormat::Integer:
      return std::to_chars(p, p + 20, static_cast<long long>(x)).ptr;
  }
  return p;
}

}  // namespace

char* detail::format_values(char* p, const double* v, const ColumnFormat* formats, std::size_t n,
                            FieldCache& cache) {
  for (std::size_t i = 0; i < n; ++i) {
    const auto bits = std::bit_cast<std::uint64_t>(v[i]);
    FieldCache::Field& f = cache.field[i];
    if (f.bits == bits && f.size != 0) {  // the last row's text (the buffer has room)
      std::memcpy(p, f.text, FieldCache::k_text);
      p += f.size;
    } else if (i > 0 && bits == std::bit_cast<std::uint64_t>(v[i - 1]) &&
               formats[i] == formats[i - 1] && cache.field[i - 1].size != 0) {
      f = cache.field[i - 1];  // the column before's (a contour error equal to the distance)
      std::memcpy(p, f.text, FieldCache::k_text);
      p += f.size;
    } else {
      char* const start = p;
      p = put_value(p, formats[i], v[i]);
      const auto size = static_cast<std::size_t>(p - start);
      std::memcpy(f.text, start, FieldCache::k_text);  // the buffer has room past the field
      f.size = size <= FieldCache::k_text ? static_cast<std::uint8_t>(size) : 0;
      f.bits = bits;
    }
    *p++ = ',';
  }
  p[-1] = '\n';
  return p;
}

namespace {

template <std::size_t... I>
char* fixed_by_precision(char* p, double x, int precision, std::index_sequence<I...>) {
  char* end = nullptr;
  ((precision == static_cast<int>(I) ? (end = put_fixed<static_cast<int>(I)>(p, x), 0) : 0), ...);
  return end;
}

}  // namespace

char* format_fixed(char* p, double x, int precision) {
  return fixed_by_precision(p, x, precision, std::make_index_sequence<10>{});
}

void append_series_row(std::string& out, const Sample& s, bool actual) {
  std::array<double, k_max_columns> v{};
  const std::size_t n = row_values(s, actual, v.data());
  const std::vector<ColumnFormat> formats = series_formats(actual);
  std::array<char, k_max_row + detail::FieldCache::k_text> buf;
  detail::FieldCache cache;
  char* end = detail::format_values(buf.data(), v.data(), formats.data(), n, cache);
  out.append(buf.data(), static_cast<std::size_t>(end - buf.data()));
}

struct SeriesWriter::Impl {
  detail::RowFile rows;
  bool actual = false;
};

SeriesWriter::SeriesWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SeriesWriter::SeriesWriter(SeriesWriter&&) noexcept = default;
SeriesWriter& SeriesWriter::operator=(SeriesWriter&&) noexcept = default;
SeriesWriter::~SeriesWriter() = default;

Result<SeriesWriter> SeriesWriter::open(const std::filesystem::path& file,
                                        const kinematics::Machine& m, bool actual) {
  auto rows = detail::RowFile::open_file(file, SeriesFormat::Csv, 1, series_header(m, actual),
                                         series_columns(m, actual), series_formats(actual));
  if (!rows) return Unexpected{rows.error()};
  return SeriesWriter(std::make_unique<Impl>(Impl{std::move(*rows), actual}));
}

Result<SeriesWriter> SeriesWriter::open(const std::filesystem::path& dir, std::string_view stem,
                                        const kinematics::Machine& m, bool actual,
                                        const SeriesOptions& options) {
  auto rows = detail::RowFile::open(dir, stem, options, series_header(m, actual),
                                    series_columns(m, actual), series_formats(actual));
  if (!rows) return Unexpected{rows.error()};
  return SeriesWriter(std::make_unique<Impl>(Impl{std::move(*rows), actual}));
}

void SeriesWriter::add(const Sample& s) {
  const bool actual = impl_->actual;
  impl_->rows.add([&](double* v) { row_values(s, actual, v); });
}

void SeriesWriter::add_block(std::span<const Sample> samples) {
  const bool actual = impl_->actual;
  for (const Sample& s : samples) impl_->rows.add([&](double* v) { row_values(s, actual, v); });
}

Result<void> SeriesWriter::commit() { return impl_->rows.commit(); }

const std::string& SeriesWriter::file_name() const noexcept { return impl_->rows.name(); }

std::string output_stem(const std::filesystem::path& file) {
  // nlohmann's UTF-8 check (the JSON writer's): invalid bytes become U+FFFD, then '_'.
  const std::string stem = file.stem().string();
  const std::string valid =
      nlohmann::json::parse(detail::json_text(nlohmann::json(stem))).get<std::string>();
  std::string out;
  out.reserve(valid.size());
  constexpr std::string_view k_replacement = "\xef\xbf\xbd";
  for (std::size_t i = 0; i < valid.size();) {
    if (valid.compare(i, k_replacement.size(), k_replacement) == 0) {
      out += '_';
      i += k_replacement.size();
    } else {
      out += valid[i++];
    }
  }
  return out;
}

}  // namespace rotsync::report
