#include "rotsync/report/plots.hpp"

#include <fmt/format.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "paper_detail.hpp"
#include "result_json.hpp"
#include "rotsync/io/read_file.hpp"
#include "rotsync/report/atomic_file.hpp"
#include "rotsync/report/npz.hpp"
#include "tradeoff_detail.hpp"

#ifdef ROTSYNC_HAVE_PLPLOT
#include "plplot_api.hpp"
#endif

namespace rotsync::report {

const std::vector<double>* Table::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return &columns[i];
  }
  return nullptr;
}

Result<Table> read_table(const std::filesystem::path& file) {
  auto text = io::read_regular_file(file);
  if (!text) return Unexpected{text.error()};
  Table t;
  std::istringstream in(std::move(*text));
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::size_t start = 0, k = 0;
    const bool header = t.names.empty();
    while (true) {
      const std::size_t c = line.find(',', start);
      std::string_view f(line.data() + start, (c == std::string::npos ? line.size() : c) - start);
      if (header) {
        t.names.emplace_back(f);
        t.columns.emplace_back();
      } else {
        if (k >= t.names.size()) {
          return fail(ErrorCode::Parse, fmt::format("more than {} fields", t.names.size()),
                      SourcePos{file.string(), lineno, static_cast<int>(start) + 1});
        }
        double v = 0.0;
        const auto [p, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
        if (f.empty() || ec != std::errc() || p != f.data() + f.size()) {
          return fail(ErrorCode::Parse, fmt::format("'{}' is not a number", f),
                      SourcePos{file.string(), lineno, static_cast<int>(start) + 1});
        }
        t.columns[k].push_back(v);
      }
      ++k;
      if (c == std::string::npos) break;
      start = c + 1;
    }
    if (!header && k != t.names.size()) {
      return fail(ErrorCode::Parse, fmt::format("{} fields, expected {}", k, t.names.size()),
                  SourcePos{file.string(), lineno, static_cast<int>(line.size()) + 1});
    }
  }
  if (t.names.empty()) return fail(ErrorCode::Parse, "empty table", SourcePos{file.string(), 1, 1});
  return t;
}

Result<Table> read_series(const std::filesystem::path& file) {
  if (file.extension() == ".npz") return read_npz(file);
  return read_table(file);
}

bool below_floor(const std::vector<double>& v_mm) {
  return std::all_of(v_mm.begin(), v_mm.end(),
                     [](double v) { return std::abs(v) < k_error_floor_mm; });
}

HeatScale heatmap_scale(const HeatMap& m) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& row : m.z)
    for (double v : row)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  HeatScale s;
  const bool any = std::isfinite(lo);
  const double largest = any ? std::max(std::abs(lo), std::abs(hi)) : 0.0;
  double half = m.half_range && std::isfinite(*m.half_range) ? *m.half_range : largest;
  if (!(half > 0.0)) half = 1.0;  // all zero (or none): any scale draws them white
  s.half_range = half;
  s.constant = !any || lo == hi;
  s.bar_lo = m.signed_values || (any && lo < 0.0) ? -half : 0.0;
  s.bar_hi = half;
  return s;
}

double heatmap_colour(const HeatScale& s, double v) {
  return std::clamp(0.5 + 0.5 * v / s.half_range, 0.0, 1.0);
}

std::vector<std::size_t> decimation_indices(const std::vector<double>& x,
                                            const std::vector<const std::vector<double>*>& ys,
                                            std::size_t buckets) {
  const std::size_t n = x.size();
  std::vector<std::size_t> idx;
  if (buckets < 1 || n <= buckets * (1 + 2 * ys.size())) {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    return idx;
  }
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = b * n / buckets, hi = (b + 1) * n / buckets;
    if (lo >= hi) continue;
    const std::size_t first = idx.size();
    idx.push_back(lo);
    for (const auto* y : ys) {
      std::size_t mn = lo, mx = lo;
      for (std::size_t i = lo + 1; i < hi; ++i) {
        if ((*y)[i] < (*y)[mn]) mn = i;
        if ((*y)[i] > (*y)[mx]) mx = i;
      }
      idx.push_back(mn);
      idx.push_back(mx);
    }
    std::sort(idx.begin() + static_cast<std::ptrdiff_t>(first), idx.end());
    idx.erase(std::unique(idx.begin() + static_cast<std::ptrdiff_t>(first), idx.end()), idx.end());
  }
  if (idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

Curve decimate(const Curve& c, std::size_t max_points) {
  if (c.x.size() <= max_points || max_points < 2) return c;
  Curve out{c.label, {}, {}, c.symbol, c.line, {}};  // labels do not survive decimation
  for (std::size_t i : decimation_indices(c.x, {&c.y}, std::max<std::size_t>(1, max_points / 2))) {
    out.x.push_back(c.x[i]);
    out.y.push_back(c.y[i]);
  }
  return out;
}

std::vector<double> derivative(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
    const double dx = x[b] - x[a];
    d[i] = dx != 0.0 ? (y[b] - y[a]) / dx : 0.0;
  }
  return d;
}

#ifdef ROTSYNC_HAVE_PLPLOT
namespace {

std::mutex g_plplot;  // PLplot keeps global state

/// PLplot's, cairo's and libpng's functions, loaded by the first figure (under g_plplot).
const detail::PlplotApi* pl = nullptr;

/// Load the libraries if not yet; the caller holds g_plplot.
Result<void> load_plplot() {
  if (pl) return {};
  auto api = detail::plplot_api();
  if (!api) return Unexpected{api.error()};
  pl = *api;
  return {};
}

void palette() {
  pl->plscmap0n(16);
  pl->plscol0(0, 255, 255, 255);  // background
  pl->plscol0(1, 0, 0, 0);        // axes, text
  const int c[][3] = {{31, 119, 180},  {214, 39, 40}, {44, 160, 44},   {255, 127, 14},
                      {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127}};
  for (int i = 0; i < 8; ++i) pl->plscol0(2 + i, c[i][0], c[i][1], c[i][2]);
}

struct Range {
  double lo = std::numeric_limits<double>::infinity(),
         hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  void pad() {
    if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
      const double d = std::max(1e-9, 1e-3 * std::abs(hi));
      lo -= d, hi += d;
    }
    const double m = 0.05 * (hi - lo);
    lo -= m, hi += m;
  }
};

/// y as drawn: log10 of max(y, floor) on a log axis.
std::vector<double> drawn_y(const Panel& p, const std::vector<double>& y) {
  if (!p.log_y) return y;
  std::vector<double> o(y.size());
  for (std::size_t i = 0; i < y.size(); ++i) o[i] = std::log10(std::max(y[i], p.log_floor));
  return o;
}

/// The world window of a panel: the data's range padded, or the fixed ranges.
std::array<double, 4> panel_window(const Panel& p) {
  Range rx, ry;
  for (const Curve& c : p.curves) {
    for (double v : c.x) rx.add(v);
    for (double v : drawn_y(p, c.y)) ry.add(v);
  }
  rx.pad();
  ry.pad();
  if (p.y_range) ry.lo = (*p.y_range)[0], ry.hi = (*p.y_range)[1];
  rx.lo += 0.05 * (rx.hi - rx.lo) / 1.1, rx.hi -= 0.05 * (rx.hi - rx.lo) / 1.1;
  if (p.x_range) rx.lo = (*p.x_range)[0], rx.hi = (*p.x_range)[1];
  return {rx.lo, rx.hi, ry.lo, ry.hi};
}

/// The corner of the frame (PL_POSITION_* bits) whose quarter holds the fewest points: the
/// legend goes there, inside the frame.
PLINT emptiest_corner(const Panel& p, const std::array<double, 4>& w) {
  std::array<std::size_t, 4> n{};  // top-right, top-left, bottom-right, bottom-left
  for (const Curve& c : p.curves) {
    const auto y = drawn_y(p, c.y);
    for (std::size_t i = 0; i < c.x.size() && i < y.size(); ++i) {
      const double u = (c.x[i] - w[0]) / (w[1] - w[0]), v = (y[i] - w[2]) / (w[3] - w[2]);
      if (v > 0.55) n[u > 0.5 ? 0 : 1] += u > 0.55 || u < 0.45;
      if (v < 0.45) n[u > 0.5 ? 2 : 3] += u > 0.55 || u < 0.45;
    }
  }
  const PLINT pos[] = {PL_POSITION_TOP | PL_POSITION_RIGHT, PL_POSITION_TOP | PL_POSITION_LEFT,
                       PL_POSITION_BOTTOM | PL_POSITION_RIGHT,
                       PL_POSITION_BOTTOM | PL_POSITION_LEFT};
  return pos[std::min_element(n.begin(), n.end()) - n.begin()];
}

void draw_point_labels(const Curve& c, const std::vector<double>& y,
                       const std::array<double, 4>& w) {
  pl->plschr(0.0, 0.6);
  const double dx = 0.012 * (w[1] - w[0]), dy = 0.02 * (w[3] - w[2]);
  for (std::size_t k = 0; k < c.x.size(); ++k) {
    // Alternately above and below, so that labels of close points do not overlap.
    const double yy = y[k] + (k % 2 == 0 ? dy : -1.8 * dy);
    pl->plptex(c.x[k] + dx, yy, 1.0, 0.0, 0.0, c.point_labels[k].c_str());
  }
  pl->plschr(0.0, 0.9);
}

/// The points of `c` as dots coloured by c.colour (cmap1: blue, yellow, red).
void draw_coloured_points(const Curve& c) {
  PLFLT pos[] = {0.0, 0.5, 1.0}, r[] = {0.12, 1.0, 0.84}, g[] = {0.47, 0.75, 0.15},
        b[] = {0.71, 0.0, 0.16};
  pl->plscmap1l(1, 3, pos, r, g, b, nullptr);
  double hi = 0.0;
  for (double v : c.colour) hi = std::max(hi, std::isfinite(v) ? v : 0.0);
  for (std::size_t i = 0; i < c.x.size() && i < c.colour.size(); ++i) {
    pl->plcol1(hi > 0.0 ? std::clamp(c.colour[i] / hi, 0.0, 1.0) : 0.0);
    PLFLT x = c.x[i], y = c.y[i];
    pl->plpoin(1, &x, &y, 1);
  }
}

void draw_panel(const Panel& p) {
  pl->pladv(0);
  pl->plvpor(0.1, 0.95, 0.14, 0.88);
  auto w = panel_window(p);
  if (p.equal_scales) {  // the same mm per pixel on both axes: widen the shorter range
    PLFLT xmin = 0, xmax = 0, ymin = 0, ymax = 0;
    pl->plgvpd(&xmin, &xmax, &ymin, &ymax);  // the viewport in normalised device units
    PLFLT pw = 0, ph = 0, xp = 0, yp = 0;
    PLINT xl = 0, yl = 0, xo = 0, yo = 0;
    pl->plgpage(&xp, &yp, &xl, &yl, &xo, &yo);
    pw = (xmax - xmin) * xl, ph = (ymax - ymin) * yl;
    const double sx = (w[1] - w[0]) / pw, sy = (w[3] - w[2]) / ph, s = std::max(sx, sy);
    const double cx = 0.5 * (w[0] + w[1]), cy = 0.5 * (w[2] + w[3]);
    w = {cx - 0.5 * s * pw, cx + 0.5 * s * pw, cy - 0.5 * s * ph, cy + 0.5 * s * ph};
  }
  pl->plwind(w[0], w[1], w[2], w[3]);
  pl->plcol0(1);
  pl->plschr(0.0, 0.9);
  pl->plbox("bcgnst", 0.0, 0, p.log_y ? "bcgnstvl" : "bcgnstv", 0.0, 0);
  pl->pllab(p.x_label.c_str(), p.y_label.c_str(), p.title.c_str());
  std::vector<PLINT> opts, cols, styles;
  std::vector<PLFLT> widths;
  std::vector<const char*> texts, symbols;
  int colour = -1;
  for (std::size_t i = 0; i < p.curves.size(); ++i) {
    const Curve c = decimate(p.curves[i], 20000);
    const auto y = drawn_y(p, c.y);
    if (!c.label.empty() || colour < 0) ++colour;  // an unlabelled curve: the previous one's colour
    const int col = 2 + colour % 8;
    pl->plcol0(col);
    pl->plwidth(1.5);
    if (!c.colour.empty())
      draw_coloured_points(c);
    else if (c.line)
      pl->plline(static_cast<PLINT>(c.x.size()), c.x.data(), y.data());
    if (!c.symbol.empty())
      pl->plstring(static_cast<PLINT>(c.x.size()), c.x.data(), y.data(), c.symbol.c_str());
    if (c.point_labels.size() == c.x.size()) draw_point_labels(c, y, w);
    if (c.label.empty()) continue;  // not in the legend
    const PLINT o = (c.line && c.colour.empty() ? PL_LEGEND_LINE : 0) |
                    (c.symbol.empty() ? 0 : PL_LEGEND_SYMBOL);
    opts.push_back(o != 0 ? o : PL_LEGEND_NONE);
    cols.push_back(col);
    styles.push_back(1);
    widths.push_back(1.5);
    texts.push_back(p.curves[i].label.c_str());
    symbols.push_back(p.curves[i].symbol.c_str());
  }
  std::vector<PLFLT> symbol_scales(texts.size(), 1.0);
  std::vector<PLINT> symbol_numbers(texts.size(), 1);
  pl->plwidth(1.0);
  if (!texts.empty()) {  // inside the frame, in its emptiest corner
    PLFLT lw = 0, lh = 0;
    std::vector<PLINT> tcol(texts.size(), 1);
    pl->plschr(0.0, 0.75);
    pl->pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
                 emptiest_corner(p, w) | PL_POSITION_INSIDE, 0.01, 0.01, 0.05, 0, 1, 1, 0, 0,
                 static_cast<PLINT>(texts.size()), opts.data(), 0.6, 0.7, 1.8, 0.0, tcol.data(),
                 texts.data(), nullptr, nullptr, nullptr, nullptr, cols.data(), styles.data(),
                 widths.data(), cols.data(), symbol_scales.data(), symbol_numbers.data(),
                 symbols.data());
    pl->plschr(0.0, 0.9);
  }
}

/// Memory for the pixels of the PNGs this process draws (the caller holds g_plplot), reused by
/// every figure: a fresh page costs a page fault at its first write (about 20 us on the
/// virtual machines this was measured on, 250 of them for a heat map's pixels: more than
/// drawing it), so the buffer asks for transparent huge pages (one fault per 2 MB where the
/// kernel gives them) and is not shared with a copy made by fork (MADV_WIPEONFORK: the copy
/// writes fresh pages of its own, not copies of ours). Null if the memory cannot be had.
unsigned char* pixel_buffer(std::size_t bytes) {
  constexpr std::size_t huge = std::size_t{2} << 20;
  static unsigned char* base = nullptr;
  static std::size_t size = 0;
  if (bytes <= size) return base;
  const std::size_t want = (bytes + huge - 1) / huge * huge;
  void* p =
      ::mmap(nullptr, want + huge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) return nullptr;
  if (base) ::munmap(base, size);  // its alignment slack stays mapped: at most 2 MB, once
  base =
      static_cast<unsigned char*>(p) + (huge - reinterpret_cast<std::uintptr_t>(p) % huge) % huge;
  size = want;
  (void)::madvise(base, size, MADV_HUGEPAGE);    // advice: without it, 4 kB pages
  (void)::madvise(base, size, MADV_WIPEONFORK);  // Linux 4.14
  return base;
}

/// A drawn page as PNG: PLplot's cairo driver draws on an image surface of ours (extcairo,
/// the background painted as pngcairo paints it, on zeroed pixels as cairo's own surface
/// has), which libpng writes with its fast setting (PNG_IMAGE_FLAG_FAST: no per-row filter
/// search, a low zlib level). pngcairo leaves libpng at its defaults, which were most of a
/// sweep's CPU (docs/scale.md); the pixels are the same.
template <class Draw>
Result<void> render_png(const std::filesystem::path& file, int w, int h, Draw draw) {
  const int stride = pl->cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, w);
  const std::size_t cairo_bytes = static_cast<std::size_t>(stride) * static_cast<std::size_t>(h);
  const std::size_t rgb_bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3;
  unsigned char* const data = pixel_buffer(cairo_bytes + rgb_bytes);
  if (stride <= 0 || !data)
    return fail(ErrorCode::Io, fmt::format("no memory for a {} x {} figure", w, h));
  std::memset(data, 0, cairo_bytes);
  cairo_surface_t* surface =
      pl->cairo_image_surface_create_for_data(data, CAIRO_FORMAT_RGB24, w, h, stride);
  cairo_t* cr = pl->cairo_create(surface);
  pl->plsdev("extcairo");
  pl->plsetopt("drvopt", "set_background=1");
  pl->plspage(0.0, 0.0, w, h, 0, 0);
  palette();
  pl->plinit();
  pl->pl_cmd(PLESC_DEVINIT, cr);
  draw();
  pl->plend();
  pl->cairo_destroy(cr);
  pl->cairo_surface_flush(surface);
  pl->cairo_surface_destroy(surface);
  unsigned char* const rgb = data + cairo_bytes;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint32_t px = 0;  // RGB24: one native 32-bit word per pixel, 0x00RRGGBB
      std::memcpy(&px, data + static_cast<std::ptrdiff_t>(y) * stride + 4 * x, 4);
      unsigned char* o = rgb + 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                    static_cast<std::size_t>(x));
      o[0] = static_cast<unsigned char>(px >> 16);
      o[1] = static_cast<unsigned char>(px >> 8);
      o[2] = static_cast<unsigned char>(px);
    }
  }
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(w);
  image.height = static_cast<png_uint_32>(h);
  image.format = PNG_FORMAT_RGB;
  image.flags = PNG_IMAGE_FLAG_FAST;
  const int ok = pl->png_image_write_to_file(&image, file.c_str(), 0, rgb, 3 * w, nullptr);
  const std::string message = image.message;
  pl->png_image_free(&image);
  if (!ok) return fail(ErrorCode::Io, fmt::format("cannot write '{}': {}", file.string(), message));
  return {};
}

/// cairo names an SVG's page group after a counter of the surfaces the process has made
/// (`<g id="surface164">`, referenced nowhere): set it to 1, so that a figure's SVG does not
/// depend on what the process drew before (a sweep's heat maps are drawn by several
/// processes, and are the same files on any number: docs/scale.md).
Result<void> stable_svg_id(const std::filesystem::path& file) {
  auto text = io::read_regular_file(file);
  if (!text) return Unexpected{text.error()};
  const std::string key = "<g id=\"surface";
  const std::size_t at = text->find(key);
  if (at == std::string::npos) return {};
  const std::size_t digits = at + key.size();
  std::size_t end = digits;
  while (end < text->size() && (*text)[end] >= '0' && (*text)[end] <= '9') ++end;
  text->replace(digits, end - digits, "1");
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << *text;
  out.close();
  if (!out) return fail(ErrorCode::Io, fmt::format("cannot write '{}'", file.string()));
  return {};
}

template <class Draw>
Result<void> render(const std::filesystem::path& base, int w, int h, Draw draw) {
  std::lock_guard<std::mutex> lock(g_plplot);
  ROTSYNC_TRY(load_plplot());
  for (const char* ext : {".png", ".svg"}) {
    std::filesystem::path target = base;
    target += ext;
    // The temporary comes from AtomicFile so that an interrupted run removes it too.
    auto file = AtomicFile::open(target);
    if (!file) return Unexpected{file.error()};
    const std::filesystem::path tmp = file->temporary();
    if (std::string(ext) == ".png") {
      ROTSYNC_TRY(render_png(tmp, w, h, draw));
    } else {
      pl->plsdev("svgcairo");
      pl->plsfnam(tmp.c_str());
      pl->plspage(0.0, 0.0, w, h, 0, 0);
      palette();
      pl->plinit();
      draw();
      pl->plend();
      ROTSYNC_TRY(stable_svg_id(tmp));
    }
    std::error_code ec;
    if (!std::filesystem::exists(tmp) || std::filesystem::file_size(tmp, ec) == 0) {
      return fail(ErrorCode::Io, fmt::format("PLplot could not write '{}'", target.string()));
    }
    if (auto c = file->commit(); !c) return Unexpected{c.error()};
  }
  return {};
}

}  // namespace

bool plots_available() noexcept { return detail::plplot_api().has_value(); }

std::string plots_unavailable_reason() {
  auto api = detail::plplot_api();
  return api ? std::string() : api.error().message;
}

Result<void> write_figure(const Figure& fig, const std::filesystem::path& base) {
  const int n = std::max<int>(1, static_cast<int>(fig.panels.size()));
  const int h = fig.height_px > 0 ? fig.height_px : 60 + 320 * n;
  return render(base, fig.width_px, h, [&] {
    pl->plssub(1, n);
    for (const Panel& p : fig.panels) draw_panel(p);
  });
}

Result<void> write_heatmap(const HeatMap& m, const std::filesystem::path& base) {
  const std::size_t ny = m.z.size(), nx = ny ? m.z[0].size() : 0;
  if (nx == 0) return fail(ErrorCode::InvalidArgument, "empty heat map");
  const HeatScale scale = heatmap_scale(m);
  return render(base, 320 + 110 * static_cast<int>(nx), 160 + 50 * static_cast<int>(ny), [&] {
    pl->pladv(0);
    // Diverging colour map: blue (< 0), white (0), red (> 0).
    PLFLT pos[] = {0.0, 0.5, 1.0}, r[] = {0.23, 1.0, 0.71}, g[] = {0.30, 1.0, 0.02},
          b[] = {0.75, 1.0, 0.15};
    pl->plscmap1l(1, 3, pos, r, g, b, nullptr);
    pl->plschr(0.0, 0.8);
    pl->plvpor(0.20, 0.78, 0.16, 0.86);
    pl->plwind(0.0, static_cast<double>(nx), 0.0, static_cast<double>(ny));
    for (std::size_t j = 0; j < ny; ++j) {
      for (std::size_t i = 0; i < nx; ++i) {
        const double v = m.z[j][i];
        const double xi = static_cast<double>(i), yj = static_cast<double>(j);
        PLFLT xs[] = {xi, xi + 1, xi + 1, xi};
        PLFLT ys[] = {yj, yj, yj + 1, yj + 1};
        if (std::isfinite(v)) {
          pl->plcol1(heatmap_colour(scale, v));
          pl->plfill(4, xs, ys);
        }
        pl->plcol0(1);
        const std::string txt = std::isfinite(v) ? fmt::format("{:.2f}", v) : "-";
        pl->plptex(xi + 0.5, yj + 0.4, 1.0, 0.0, 0.5, txt.c_str());
      }
    }
    pl->plcol0(1);
    pl->plbox("bc", 0.0, 0, "bc", 0.0, 0);
    for (std::size_t i = 0; i < nx && i < m.x_ticks.size(); ++i) {
      pl->plmtex("b", 1.2, (static_cast<double>(i) + 0.5) / static_cast<double>(nx), 0.5,
                 m.x_ticks[i].c_str());
    }
    for (std::size_t j = 0; j < ny && j < m.y_ticks.size(); ++j) {
      pl->plmtex("lv", 0.8, (static_cast<double>(j) + 0.5) / static_cast<double>(ny), 1.0,
                 m.y_ticks[j].c_str());
    }
    pl->plmtex("b", 3.0, 0.5, 0.5, m.x_label.c_str());
    pl->plmtex("t", 2.5, 0.5, 0.5, m.title.c_str());
    pl->plmtex("t", 1.0, 0.5, 0.5, (m.y_label + " (rows); cells: " + m.z_label).c_str());
    // Colour bar: the scale with its units.
    pl->plvpor(0.84, 0.87, 0.16, 0.86);
    pl->plwind(0.0, 1.0, scale.bar_lo, scale.bar_hi);
    const int steps = 64;
    for (int k = 0; k < steps; ++k) {
      const double v0 = scale.bar_lo + (scale.bar_hi - scale.bar_lo) * k / steps;
      const double v1 = scale.bar_lo + (scale.bar_hi - scale.bar_lo) * (k + 1) / steps;
      PLFLT xs[] = {0.0, 1.0, 1.0, 0.0};
      PLFLT ys[] = {v0, v0, v1, v1};
      pl->plcol1(heatmap_colour(scale, 0.5 * (v0 + v1)));
      pl->plfill(4, xs, ys);
    }
    pl->plcol0(1);
    pl->plbox("bc", 0.0, 0, "bcmstv", 0.0, 0);
    pl->plmtex("r", 5.5, 0.5, 0.5, m.z_label.c_str());
    if (scale.constant) pl->plmtex("b", 1.5, 0.5, 0.5, "constant");
  });
}

Result<void> warm_up_plots() {
  std::lock_guard<std::mutex> lock(g_plplot);
  ROTSYNC_TRY(load_plplot());
  cairo_surface_t* surface = pl->cairo_image_surface_create(CAIRO_FORMAT_RGB24, 16, 16);
  cairo_t* cr = pl->cairo_create(surface);
  pl->plsdev("extcairo");
  pl->plspage(0.0, 0.0, 16, 16, 0, 0);
  pl->plinit();
  pl->pl_cmd(PLESC_DEVINIT, cr);
  pl->pladv(0);
  pl->plvpor(0.0, 1.0, 0.0, 1.0);
  pl->plwind(0.0, 1.0, 0.0, 1.0);
  pl->plptex(0.5, 0.5, 1.0, 0.0, 0.5, "0");
  pl->plend();
  pl->cairo_destroy(cr);
  pl->cairo_surface_destroy(surface);
  return {};
}

#else

Result<void> warm_up_plots() { return {}; }
bool plots_available() noexcept { return false; }
std::string plots_unavailable_reason() {
  return "this rotsync was built without PLplot: figures are not available";
}

Result<void> write_figure(const Figure&, const std::filesystem::path&) {
  return fail(ErrorCode::Unsupported,
              "this rotsync was built without PLplot: figures are not available");
}
Result<void> write_heatmap(const HeatMap&, const std::filesystem::path&) {
  return fail(ErrorCode::Unsupported,
              "this rotsync was built without PLplot: figures are not available");
}

#endif

namespace {

/// A run's name in titles and legends: "log F5000", "simulation F3060 mcs", a program's
/// "simulation mcs" (its feeds are its own).
std::string run_label(const detail::RunRecord& r) {
  const std::string feed =
      r.feed_mm_per_min ? fmt::format(" F{:g}", *r.feed_mm_per_min) : std::string();
  const std::string scheme = r.scheme.empty() ? std::string("run") : r.scheme;
  return r.log() ? "log" + feed : fmt::format("simulation{} {}", feed, scheme);
}

/// A constant line over the series' time: an axis limit drawn beside its peak.
Curve limit_line(const std::string& label, const std::vector<double>& t, double v) {
  return Curve{label, {t.front(), t.back()}, {v, v}};
}

/// The run's axes against time (fig_axes_STEM) and their velocity and acceleration with the
/// machine's limits where the run records them (fig_velocity_STEM).
Result<void> write_axes_figures(const std::filesystem::path& dir, const detail::RunRecord& r,
                                const Table& t, const std::string& stem,
                                std::vector<std::filesystem::path>& written) {
  const std::string label = run_label(r), what = r.log() ? "logged" : "commanded";
  const auto& ts = *t.column("t_s");
  Figure axes_fig, dyn_fig;
  for (const std::string& name : t.names) {
    if (name.find("_cmd_") == std::string::npos) continue;
    const auto& v = *t.column(name);
    const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
    if (v.empty() || *mx - *mn < 1e-9) continue;  // axis at rest
    const bool lin = name.ends_with("_mm");
    const std::string an = name.substr(0, name.find('_'));
    const std::string unit = lin ? "mm" : "deg";
    axes_fig.panels.push_back(Panel{fmt::format("{} axis (MCS), {}", an, label),
                                    "time t (s)",
                                    fmt::format("{} ({})", an, unit),
                                    {Curve{an + " " + what, ts, v}}});
    if (const auto* ref = t.column(an + "_ref_" + unit); ref && *ref != v) {
      axes_fig.panels.back().curves.push_back(Curve{an + " reference", ts, *ref});
    }
    const auto vel = derivative(ts, v);
    const auto acc = derivative(ts, vel);
    Panel pv{fmt::format("{} velocity, {}", an, label),
             "time t (s)",
             fmt::format("d{}/dt ({}/s)", an, unit),
             {Curve{an, ts, vel}}};
    Panel pa{fmt::format("{} acceleration, {}", an, label),
             "time t (s)",
             fmt::format("d2{}/dt2 ({}/s2)", an, unit),
             {Curve{an, ts, acc}}};
    for (const auto& load : r.axis_loads) {
      if (load.axis != an) continue;
      if (load.velocity_limit > 0.0) {
        pv.curves.push_back(limit_line(fmt::format("limit +/-{:g} {}/s", load.velocity_limit, unit),
                                       ts, load.velocity_limit));
        pv.curves.push_back(limit_line("", ts, -load.velocity_limit));
      }
      if (load.accel_limit > 0.0) {
        pa.curves.push_back(limit_line(fmt::format("limit +/-{:g} {}/s2", load.accel_limit, unit),
                                       ts, load.accel_limit));
        pa.curves.push_back(limit_line("", ts, -load.accel_limit));
      }
    }
    dyn_fig.panels.push_back(std::move(pv));
    dyn_fig.panels.push_back(std::move(pa));
  }
  if (axes_fig.panels.empty()) return {};
  ROTSYNC_TRY(write_figure(axes_fig, dir / ("fig_axes_" + stem)));
  written.push_back(dir / ("fig_axes_" + stem));
  ROTSYNC_TRY(write_figure(dyn_fig, dir / ("fig_velocity_" + stem)));
  written.push_back(dir / ("fig_velocity_" + stem));
  return {};
}

/// The tool tip in the WCS XY plane, each point coloured by |contour error| (fig_xy_STEM).
Result<void> write_xy_figure(const std::filesystem::path& dir, const detail::RunRecord& r,
                             const Table& t, const std::string& stem,
                             std::vector<std::filesystem::path>& written) {
  const auto* x = t.column("tip_x_mm");
  const auto* y = t.column("tip_y_mm");
  const auto* e = t.column(r.singularity() ? "distance_mm" : "contour_error_mm");
  if (!x || !y || !e) return {};
  Curve c{"", {}, {}};
  double hi = 0.0;
  for (std::size_t i : decimation_indices(*t.column("t_s"), {x, y, e}, 4000)) {
    c.x.push_back((*x)[i]), c.y.push_back((*y)[i]), c.colour.push_back(std::abs((*e)[i]) * 1e3);
    hi = std::max(hi, c.colour.back());
  }
  c.label = fmt::format("|contour error|: blue 0, yellow {:.3g}, red {:.3g} um", 0.5 * hi, hi);
  Panel p{"Tool tip in the WCS XY plane, coloured by |contour error|, " + run_label(r),
          "WCS x (mm)",
          "WCS y (mm)",
          {std::move(c)}};
  p.equal_scales = true;
  Figure f{{std::move(p)}};
  f.height_px = 700;
  ROTSYNC_TRY(write_figure(f, dir / ("fig_xy_" + stem)));
  written.push_back(dir / ("fig_xy_" + stem));
  return {};
}

/// The run's contour error along the WCS path (the tip coordinate along the feed direction;
/// without a test, a polyline's path length) into its scheme's panel and the panel of all runs.
void add_error_curves(const detail::RunRecord& r, const Table& t,
                      std::map<std::string, Panel>& by_scheme) {
  const std::string along = !r.has_axis ? "s_ref_mm" : r.axis == "B" ? "tip_x_mm" : "tip_y_mm";
  const auto* pos = t.column(along);
  const auto* err = t.column("contour_error_mm");
  if (!pos || !err) return;
  const std::string label = run_label(r), scheme = r.scheme.empty() ? std::string("run") : r.scheme;
  std::vector<double> um(err->size());
  std::transform(err->begin(), err->end(), um.begin(), [](double e) { return e * 1e3; });
  const bool floor = below_floor(*err);  // noise: 0 on a fixed axis, never autoscaled
  if (floor) std::fill(um.begin(), um.end(), 0.0);
  Panel& p = by_scheme[scheme];
  if (floor) p.y_range = {-1.0, 1.0};
  p.title = fmt::format("Contour error along the WCS path ({}; Fig. 14b)", scheme);
  p.x_label = !r.has_axis ? std::string("path length s (mm)")
                          : fmt::format("WCS {} (mm)", along == "tip_x_mm" ? "x" : "y");
  p.y_label = "contour error (um)";
  p.curves.push_back(Curve{floor ? label + ": 0 (< 1 nm)" : label, *pos, um});
  Panel& all = by_scheme["all"];
  all.title = "Contour error along the WCS path, all runs";
  all.x_label = p.x_label;
  all.y_label = p.y_label;
  all.curves.push_back(Curve{label, *pos, um});
}

Result<std::vector<std::filesystem::path>> plot_tradeoff_dir(const std::filesystem::path& dir) {
  const auto file = (dir / "tradeoff.json").string();
  nlohmann::json j;
  ROTSYNC_READ(j, detail::read_result_json(file));
  ROTSYNC_TRY(detail::check_tradeoff_json(j, file));
  auto rows = detail::tradeoff_rows(j, file);
  if (!rows) return Unexpected{rows.error()};
  ROTSYNC_TRY(write_figure(detail::tradeoff_figure(*rows), dir / "tradeoff"));
  return std::vector<std::filesystem::path>{dir / "tradeoff"};
}

}  // namespace

namespace {

Result<std::vector<std::filesystem::path>> draw_results_dir(const std::filesystem::path& dir) {
  if (!std::filesystem::exists(dir / "summary.json") &&
      std::filesystem::exists(dir / "tradeoff.json")) {
    return plot_tradeoff_dir(dir);  // its one figure, drawn again from tradeoff.json
  }
  const auto summary_file = dir / "summary.json";
  auto runs = detail::read_runs(summary_file);
  if (!runs) return Unexpected{runs.error()};
  std::vector<std::filesystem::path> written;
  std::map<std::string, Panel> error_by_scheme;
  for (const auto& r : runs->runs) {
    if (r.series_file.empty()) continue;
    auto t = read_series(dir / r.series_file);
    if (!t) return Unexpected{t.error()};
    if (!t->column("t_s"))
      return fail(ErrorCode::Parse, fmt::format("{}: no t_s column", r.series_file));
    const std::string stem = std::filesystem::path(r.series_file).stem().string();
    ROTSYNC_TRY(write_axes_figures(dir, r, *t, stem, written));
    ROTSYNC_TRY(write_xy_figure(dir, r, *t, stem, written));
    ROTSYNC_TRY(
        detail::write_run_figures(dir, r, *t, stem, run_label(r), written));  // speed, transition
    add_error_curves(r, *t, error_by_scheme);
  }
  if (!written.empty()) {  // the filters and the overlay, beside the runs' own figures
    ROTSYNC_TRY(detail::write_result_figures(dir, runs->runs, written));
  }
  for (const auto& [scheme, panel] : error_by_scheme) {
    if (scheme == "all" && error_by_scheme.size() <= 2) continue;  // same as the one scheme
    ROTSYNC_TRY(write_figure(Figure{{panel}}, dir / ("fig_contour_error_" + scheme)));
    written.push_back(dir / ("fig_contour_error_" + scheme));
  }
  if (written.empty()) {
    return fail(
        ErrorCode::InvalidArgument,
        fmt::format("{}: no run with a time series (series_csv) to plot", summary_file.string()));
  }
  return written;
}

}  // namespace

Result<std::vector<std::filesystem::path>> plot_results_dir(const std::filesystem::path& dir) {
  OutputSet set;  // the figures appear together or not at all (a full disk: none of them)
  auto written = draw_results_dir(dir);
  if (!written) return written;
  if (auto c = set.commit(); !c) return Unexpected{c.error()};
  return written;
}

}  // namespace rotsync::report
