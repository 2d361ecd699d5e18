#pragma once
// Private to report/: PLplot, cairo and libpng, loaded with dlopen at the first figure (not
// linked), so that a process that draws nothing does not load them nor the ~25 libraries
// they pull in (X11, xcb, fontconfig, freetype, qhull...): docs/architecture.md, "Figures".
// The headers still give the types; the functions plots.cpp calls are one table.
#include <cairo/cairo.h>  // Debian: /usr/include/cairo (pkg-config cairo)
#include <plplot.h>
#include <png.h>

#include "rotsync/error.hpp"

namespace rotsync::report::detail {

// Every function the figures call, by library (PLplot's are its c_ names: plplot.h defines
// `plsdev` as `c_plsdev`, so `api.plsdev(...)` calls the member c_plsdev).
// (clang-format lays these lists out differently on each pass: kept as written)
// clang-format off
#define ROTSYNC_PLPLOT_FUNCTIONS(X)                                                          \
  X(c_pladv) X(c_plbox) X(c_plcol0) X(c_plcol1) X(c_plend) X(c_plfill) X(c_plgpage)          \
  X(c_plgvpd) X(c_plinit) X(c_pllab) X(c_pllegend) X(c_plline) X(c_plmtex) X(c_plpoin)       \
  X(c_plptex) X(c_plschr) X(c_plscmap0n) X(c_plscmap1l) X(c_plscol0) X(c_plsdev)             \
  X(c_plsetopt) X(c_plsfnam) X(c_plspage) X(c_plssub) X(c_plstring) X(c_plvpor)              \
  X(c_plwidth) X(c_plwind) X(pl_cmd)
#define ROTSYNC_CAIRO_FUNCTIONS(X)                                                           \
  X(cairo_create) X(cairo_destroy) X(cairo_format_stride_for_width)                          \
  X(cairo_image_surface_create) X(cairo_image_surface_create_for_data)                       \
  X(cairo_surface_destroy) X(cairo_surface_flush)
// clang-format on
#define ROTSYNC_PNG_FUNCTIONS(X) X(png_image_free) X(png_image_write_to_file)

/// The loaded functions, each a pointer of the header's type.
struct PlplotApi {
#define ROTSYNC_PLPLOT_MEMBER(f) decltype(&::f) f = nullptr;
  ROTSYNC_PLPLOT_FUNCTIONS(ROTSYNC_PLPLOT_MEMBER)
  ROTSYNC_CAIRO_FUNCTIONS(ROTSYNC_PLPLOT_MEMBER)
  ROTSYNC_PNG_FUNCTIONS(ROTSYNC_PLPLOT_MEMBER)
#undef ROTSYNC_PLPLOT_MEMBER
};

/// The table, the libraries loaded on the first call (thread-safe; never unloaded). A library
/// or function missing: Unsupported, "figures are not available", naming the library and the
/// Debian package that ships it.
[[nodiscard]] Result<const PlplotApi*> plplot_api();

}  // namespace rotsync::report::detail
