// Built with PLplot only (ROTSYNC_HAVE_PLPLOT): without it plots.cpp reports figures unavailable.
#ifdef ROTSYNC_HAVE_PLPLOT
#include "plplot_api.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <cctype>
#include <cstring>
#include <string>
#include <string_view>

// The sonames of the libraries this build was compiled against (CMakeLists.txt reads them
// from the pkg-config libraries' SONAME).
#ifndef ROTSYNC_PLPLOT_SONAME  // compiled outside CMake (a syntax check): Debian 12's
#define ROTSYNC_PLPLOT_SONAME "libplplot.so.17"
#define ROTSYNC_CAIRO_SONAME "libcairo.so.2"
#define ROTSYNC_PNG_SONAME "libpng16.so.16"
#endif

namespace rotsync::report::detail {
namespace {

/// The Debian package of a shared library by the policy's naming: libfoo.so.N is in libfooN,
/// libfoo2.so.N (a name ending in a digit) in libfoo2-N.
std::string debian_package(std::string_view soname) {
  const std::size_t so = soname.find(".so.");
  if (so == std::string_view::npos) return std::string(soname);
  std::string name(soname.substr(0, so));
  const std::string_view version = soname.substr(so + 4);
  const bool digit = !name.empty() && std::isdigit(static_cast<unsigned char>(name.back()));
  return name + (digit ? "-" : "") + std::string(version.substr(0, version.find('.')));
}

Error not_available(std::string_view soname, std::string_view why) {
  return Error{ErrorCode::Unsupported,
               fmt::format("figures are not available: cannot load {} ({}; install the Debian "
                           "package {}, and plplot-driver-cairo for PLplot's drivers)",
                           soname, why, debian_package(soname))};
}

/// Why dlopen of `soname` failed.
Error not_loaded(const char* soname) {
  const char* e = ::dlerror();
  return not_available(soname, e ? e : "not found");
}

template <class F>
Result<void> symbol(void* lib, const char* soname, const char* name, F& out) {
  ::dlerror();
  void* p = ::dlsym(lib, name);
  if (!p) return Unexpected{not_available(soname, fmt::format("no function {}", name))};
  static_assert(sizeof(out) == sizeof(p));
  std::memcpy(&out, &p, sizeof(p));  // a function's address (POSIX dlsym)
  return {};
}

Result<PlplotApi> load_all() {
  PlplotApi api;
  void* lib = nullptr;
  const char* soname = nullptr;
#define ROTSYNC_PLPLOT_RESOLVE(f) ROTSYNC_TRY(symbol(lib, soname, #f, api.f));
// RTLD_GLOBAL: PLplot's cairo driver (a module PLplot itself dlopens) finds the libraries
// already loaded.
#define ROTSYNC_PLPLOT_LOAD(SONAME, FUNCTIONS)     \
  soname = SONAME;                                 \
  lib = ::dlopen(soname, RTLD_LAZY | RTLD_GLOBAL); \
  if (!lib) return Unexpected{not_loaded(soname)}; \
  FUNCTIONS(ROTSYNC_PLPLOT_RESOLVE)
  ROTSYNC_PLPLOT_LOAD(ROTSYNC_PNG_SONAME, ROTSYNC_PNG_FUNCTIONS)
  ROTSYNC_PLPLOT_LOAD(ROTSYNC_CAIRO_SONAME, ROTSYNC_CAIRO_FUNCTIONS)
  ROTSYNC_PLPLOT_LOAD(ROTSYNC_PLPLOT_SONAME, ROTSYNC_PLPLOT_FUNCTIONS)
#undef ROTSYNC_PLPLOT_LOAD
#undef ROTSYNC_PLPLOT_RESOLVE
  return api;
}

}  // namespace

Result<const PlplotApi*> plplot_api() {
  static const Result<PlplotApi> loaded = load_all();
  if (!loaded) return Unexpected{loaded.error()};
  return &*loaded;
}

}  // namespace rotsync::report::detail
#endif  // ROTSYNC_HAVE_PLPLOT
