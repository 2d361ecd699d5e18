#include "rotsync/analysis/surface.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include <fmt/format.h>

#include "rotsync/limits.hpp"
#include "rotsync/parse.hpp"

namespace rotsync::analysis {
namespace {

std::optional<double> num(std::string_view s) {
  double v = 0.0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct Tok {
  std::string_view text;
  int column;
};

std::vector<Tok> tokens(std::string_view line) {
  std::vector<Tok> out;
  std::size_t i = 0;
  auto sep = [](char c) { return c == ' ' || c == '\t' || c == ',' || c == ';'; };
  while (i < line.size()) {
    while (i < line.size() && sep(line[i])) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && !sep(line[j])) ++j;
    out.push_back({line.substr(i, j - i), static_cast<int>(i) + 1});
    i = j;
  }
  return out;
}

/// Convex hull (Andrew's monotone chain) of points sorted by x then z.
std::vector<std::pair<double, double>> hull(std::vector<std::pair<double, double>> p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  auto cross = [](const auto& o, const auto& a, const auto& b) {
    return (a.first - o.first) * (b.second - o.second) - (a.second - o.second) * (b.first - o.first);
  };
  std::vector<std::pair<double, double>> h(2 * p.size());
  std::size_t k = 0;
  for (const auto& q : p) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], q) <= 0) --k;
    h[k++] = q;
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

}  // namespace

Result<std::vector<Profile>> parse_scan(const std::string& text, const std::string& name,
                                        const ScanOptions& opt) {
  std::vector<Profile> out;
  std::size_t pos = 0;
  int lineno = 0;
  bool first_data = true;
  while (pos < text.size()) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) nl = text.size();
    std::string_view line(text.data() + pos, nl - pos);
    pos = nl + 1;
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto t = tokens(line);
    if (t.empty() || t[0].text[0] == '#') continue;
    std::vector<double> v;
    for (const Tok& k : t) {
      auto d = num(k.text);
      if (!d) {
        if (first_data) break;  // a header line
        return fail(ErrorCode::Parse, fmt::format("'{}' is not a number", quote(k.text)),
                    SourcePos{name, lineno, k.column});
      }
      if (std::abs(*d) > 1e9) {  // squares in the line fits would overflow
        return fail(ErrorCode::Parse, fmt::format("'{}' is out of range (|value| <= 1e9)", quote(k.text)),
                    SourcePos{name, lineno, k.column});
      }
      v.push_back(*d);
    }
    if (v.size() != t.size()) {  // header
      first_data = false;
      continue;
    }
    first_data = false;
    if (opt.format == ScanFormat::Points) {
      if (v.size() != 3) {
        return fail(ErrorCode::Parse,
                    fmt::format("{} fields, expected 3 (x y z)", v.size()),
                    SourcePos{name, lineno, v.size() < 3 ? static_cast<int>(line.size()) + 1 : t[3].column});
      }
      if (out.empty() || out.back().y_mm != v[1]) {
        if (static_cast<double>(out.size()) + 1.0 > k_max_scan_profiles) {
          return fail(ErrorCode::InvalidArgument,
                      fmt::format("the scan has more than {:g} profiles (the limit)",
                                  k_max_scan_profiles),
                      SourcePos{name, lineno, 1});
        }
        out.push_back(Profile{{}, {}, v[1], lineno});
      }
      out.back().x_mm.push_back(v[0]);
      out.back().z_mm.push_back(v[2] * opt.z_unit_mm);
    } else {
      if (static_cast<double>(out.size()) + 1.0 > k_max_scan_profiles) {
        return fail(ErrorCode::InvalidArgument,
                    fmt::format("the scan has more than {:g} profiles, one per line (the limit)",
                                k_max_scan_profiles),
                    SourcePos{name, lineno, 1});
      }
      Profile p;
      p.y_mm = static_cast<double>(out.size());
      p.source_line = lineno;
      for (std::size_t i = 0; i < v.size(); ++i) {
        p.x_mm.push_back(opt.x0_mm + static_cast<double>(i) * opt.dx_mm);
        p.z_mm.push_back(v[i] * opt.z_unit_mm);
      }
      out.push_back(std::move(p));
    }
  }
  if (out.empty()) {
    return fail(ErrorCode::Parse, text.empty() ? "the scan is empty" : "the scan has no data rows",
                SourcePos{name, std::max(lineno, 1), 0});
  }
  return out;
}

Result<std::vector<Profile>> read_scan(const std::filesystem::path& file, const ScanOptions& opt) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return fail(ErrorCode::Io, fmt::format("cannot read scan '{}'", file.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scan(ss.str(), file.string(), opt);
}

std::optional<Line2> fit_line(const std::vector<double>& x, const std::vector<double>& z) {
  const std::size_t n = x.size();
  if (n < 2) return std::nullopt;
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  const double mz = std::accumulate(z.begin(), z.end(), 0.0) / static_cast<double>(n);
  double sxx = 0.0, sxz = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    sxx += (x[i] - mx) * (x[i] - mx);
    sxz += (x[i] - mx) * (z[i] - mz);
  }
  if (!(sxx > 0.0)) return std::nullopt;
  const double a = sxz / sxx;
  return Line2{a, mz - a * mx};
}

double straightness_least_squares(const std::vector<double>& x, const std::vector<double>& z) {
  const auto l = fit_line(x, z);
  if (!l) return 0.0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = z[i] - l->at(x[i]);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  return hi - lo;
}

MinimumZone straightness_minimum_zone(const std::vector<double>& x, const std::vector<double>& z) {
  std::vector<std::pair<double, double>> p;
  for (std::size_t i = 0; i < x.size(); ++i) p.emplace_back(x[i], z[i]);
  const auto h = hull(p);
  auto width = [&](double a) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& q : h) {
      const double r = q.second - a * q.first;
      lo = std::min(lo, r);
      hi = std::max(hi, r);
    }
    return hi - lo;
  };
  MinimumZone best{std::numeric_limits<double>::infinity(), 0.0};
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[(i + 1) % h.size()];
    if (b.first == a.first) continue;  // vertical edge: not a candidate slope
    const double s = (b.second - a.second) / (b.first - a.first);
    const double w = width(s);
    if (w < best.width_mm) best = {w, s};
  }
  if (!std::isfinite(best.width_mm)) best = {width(0.0), 0.0};
  return best;
}

Result<ProfileResult> analyze_profile(const Profile& p, const StepOptions& opt) {
  if (p.x_mm.size() < 3) {
    return fail(ErrorCode::InvalidArgument,
                fmt::format("profile at line {} has {} points; at least 3 are needed", p.source_line,
                            p.x_mm.size()));
  }
  if (std::all_of(p.x_mm.begin(), p.x_mm.end(), [&](double x) { return x == p.x_mm.front(); })) {
    // No line through it: straightness and step are undefined (fuzz_surface found this).
    return fail(ErrorCode::InvalidArgument,
                fmt::format("profile at line {} has all its {} points at x = {} mm; a profile "
                            "needs at least 2 distinct x",
                            p.source_line, p.x_mm.size(), p.x_mm.front()));
  }
  if (!(opt.transition_mm >= 0.0) || !std::isfinite(opt.transition_mm)) {
    return fail(ErrorCode::InvalidArgument, "--transition must be >= 0 mm");
  }
  ProfileResult r;
  r.points = p.x_mm.size();
  r.y_mm = p.y_mm;
  r.straightness_ls_mm = straightness_least_squares(p.x_mm, p.z_mm);
  r.straightness_mz_mm = straightness_minimum_zone(p.x_mm, p.z_mm).width_mm;
  const auto [mn, mx] = std::minmax_element(p.x_mm.begin(), p.x_mm.end());
  r.reversal_x_mm = opt.reversal_x_mm ? *opt.reversal_x_mm : 0.5 * (*mn + *mx);
  std::vector<double> xl, zl, xr, zr;
  for (std::size_t i = 0; i < p.x_mm.size(); ++i) {
    if (p.x_mm[i] < r.reversal_x_mm - 0.5 * opt.transition_mm) {
      xl.push_back(p.x_mm[i]);
      zl.push_back(p.z_mm[i]);
    } else if (p.x_mm[i] > r.reversal_x_mm + 0.5 * opt.transition_mm) {
      xr.push_back(p.x_mm[i]);
      zr.push_back(p.z_mm[i]);
    }
  }
  r.left = fit_line(xl, zl);
  r.right = fit_line(xr, zr);
  if (r.left && r.right) {
    r.step_mm = r.right->at(r.reversal_x_mm) - r.left->at(r.reversal_x_mm);
  } else {
    r.note = fmt::format("fewer than 2 distinct points on a side of x = {:.3f} mm outside the "
                         "transition zone of {:.3f} mm",
                         r.reversal_x_mm, opt.transition_mm);
  }
  return r;
}

}  // namespace rotsync::analysis
