cmake_minimum_required(VERSION 3.25)
project(rotsync VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Virtual test bench for the dynamic synchronisation error of rotary and linear axes")

option(ROTSYNC_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(ROTSYNC_BUILD_CLI "Build the rotsync command-line tool" ON)
option(ROTSYNC_BUILD_BENCHMARKS "Build the Google Benchmark programs" OFF)
option(ROTSYNC_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(ROTSYNC_BUILD_PYTHON "Build the Python module" OFF)
option(ROTSYNC_BUILD_FUZZERS "Build the libFuzzer harnesses (clang)" OFF)
option(ROTSYNC_WERROR "Treat warnings as errors" OFF)
set(ROTSYNC_SANITIZE "" CACHE STRING "Sanitizers, e.g. address;undefined")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
# fmt and toml++ compiled into rotsync (their header-only forms), not loaded as shared
# libraries: each shared library a process loads costs it page faults and symbol relocations
# at start (docs/linuxcnc.md, "Speed"). Debian's toml++ target forces the shared library, so
# its headers are taken from it and TOML_HEADER_ONLY set here.
add_library(rotsync_toml INTERFACE)
get_target_property(_toml_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(rotsync_toml SYSTEM INTERFACE ${_toml_include})
target_compile_definitions(rotsync_toml INTERFACE TOML_HEADER_ONLY=1)

add_library(rotsync_warnings INTERFACE)
target_compile_options(rotsync_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${ROTSYNC_WERROR}>:-Werror>)

if(ROTSYNC_SANITIZE)
  string(REPLACE ";" "," _san "${ROTSYNC_SANITIZE}")
  add_compile_options(-fsanitize=${_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_san})
endif()

if(ROTSYNC_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/rotsync/version.hpp @ONLY)

# One module = one folder in include/rotsync/, src/, tests/unit/.
file(GLOB_RECURSE ROTSYNC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(rotsync ${ROTSYNC_SOURCES})
add_library(rotsync::rotsync ALIAS rotsync)
# Files compiled into the library (cmake/embed_files.cmake): OUT gets FUNCTION(name), the bytes
# of each of FILES by its file name.
function(rotsync_embed out namespace function files comment)
  string(REPLACE ";" "|" _files "${files}")
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} "-DFILES=${_files}" -DNAMESPACE=${namespace} -DFUNCTION=${function}
            -DOUT=${out} -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "${comment}" VERBATIM)
  target_sources(rotsync PRIVATE ${out})
endfunction()
# The built-in machines are the shipped descriptions in machines/ (kinematics/catalog.cpp).
file(GLOB ROTSYNC_MACHINE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/machines/*.toml)
rotsync_embed(${PROJECT_BINARY_DIR}/generated/builtin_machines.cpp rotsync::kinematics::detail
              builtin_machine_toml "${ROTSYNC_MACHINE_FILES}" "Embedding the machines of machines/")
if(ROTSYNC_SANITIZE MATCHES "undefined")
  # toml++ 3.3 (compiled in, header-only) reaches its own TOML_UNREACHABLE in
  # is_non_ascii_horizontal_whitespace for some non-ASCII characters where a malformed file
  # has them; machine_file.cpp refuses them outside strings and comments first, and the
  # sanitizers check the rest of that file (docs/machines.md).
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/kinematics/machine_file.cpp
                              PROPERTIES COMPILE_OPTIONS -fno-sanitize=unreachable)
endif()
# The public headers need C++20 (defaulted operator==, std::numbers), so consumers get it too.
target_compile_features(rotsync PUBLIC cxx_std_20)
target_include_directories(rotsync PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# Public headers use Eigen only; fmt, JSON and TOML are implementation details (link-only for
# consumers of the static library). The warning flags are for rotsync's own code.
target_link_libraries(rotsync PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt-header-only nlohmann_json::nlohmann_json $<BUILD_INTERFACE:rotsync_toml>
          $<BUILD_INTERFACE:rotsync_warnings>)
set_target_properties(rotsync PROPERTIES POSITION_INDEPENDENT_CODE ON)
# Vectorised sin/cos through glibc's libmvec (src/kinematics/axis_trig.cpp only).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/kinematics/axis_trig.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-ffast-math;-fopenmp-simd")
# `omp simd` reductions, no fast-math: min/max of the axis loads' blocks (exact), the reversal
# windows' chunk sums (their order is the compiler's, fixed in the binary).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/analysis/axis_loads.cpp
  ${PROJECT_SOURCE_DIR}/src/analysis/reversal.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")
# The simulator's block loops with comparisons (clamps) vectorised: no FP traps assumed
# (the values are those of the scalar code, which never traps either).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/sim/simulator.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-trapping-math")
target_link_libraries(rotsync PRIVATE mvec m)

# report/npz: numpy archives of the time series: read with minizip (Debian libminizip-dev),
# written with the CRC-32 of libdeflate (libdeflate-dev) and zlib (zlib1g-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MINIZIP REQUIRED IMPORTED_TARGET minizip)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
target_link_libraries(rotsync PRIVATE PkgConfig::MINIZIP PkgConfig::LIBDEFLATE PkgConfig::ZLIB)

# report/plplot: figures as PNG and SVG (optional; without PLplot the figure writers report
# "not available" and the rest builds unchanged).
option(ROTSYNC_WITH_PLPLOT "Draw figures with PLplot (Debian libplplot-dev, plplot-driver-cairo; libcairo2-dev, libpng-dev)" ON)
if(ROTSYNC_WITH_PLPLOT)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(PLPLOT QUIET IMPORTED_TARGET plplot cairo libpng)
  endif()
  if(PLPLOT_FOUND)
    # Compiled against the headers, not linked: src/report/plplot_api.cpp dlopens the
    # libraries by soname at the first figure, so that a process that draws nothing loads
    # none of PLplot's, cairo's and their ~25 dependencies (docs/architecture.md, "Figures").
    include(${PROJECT_SOURCE_DIR}/cmake/soname.cmake)
    foreach(_lib IN ITEMS plplot:PLPLOT cairo:CAIRO png16:PNG)
      string(REPLACE ":" ";" _lib "${_lib}")
      list(GET _lib 0 _name)
      list(GET _lib 1 _var)
      rotsync_soname(_soname "${_name}" "${PLPLOT_LINK_LIBRARIES}")
      set_property(SOURCE ${PROJECT_SOURCE_DIR}/src/report/plplot_api.cpp APPEND PROPERTY
                   COMPILE_DEFINITIONS ROTSYNC_${_var}_SONAME="${_soname}")
    endforeach()
    target_include_directories(rotsync SYSTEM PRIVATE ${PLPLOT_INCLUDE_DIRS})
    target_compile_options(rotsync PRIVATE ${PLPLOT_CFLAGS_OTHER})
    target_link_libraries(rotsync PRIVATE ${CMAKE_DL_LIBS})
    target_compile_definitions(rotsync PRIVATE ROTSYNC_HAVE_PLPLOT=1)
    message(STATUS "rotsync: figures with PLplot ${PLPLOT_plplot_VERSION}")
  else()
    message(STATUS "rotsync: PLplot not found, figures disabled")
  endif()
endif()

# report/html: the HTML report embeds uPlot from web/node_modules (run `npm ci` in web/).
# Without node_modules the report is skipped: `rotsync report` then says how to enable it.
option(ROTSYNC_WITH_HTML_REPORT "Embed uPlot from web/node_modules for HTML reports" ON)
set(ROTSYNC_UPLOT_DIR ${PROJECT_SOURCE_DIR}/web/node_modules/uplot/dist)
if(ROTSYNC_WITH_HTML_REPORT AND EXISTS ${ROTSYNC_UPLOT_DIR}/uPlot.iife.min.js AND EXISTS ${ROTSYNC_UPLOT_DIR}/uPlot.min.css)
  rotsync_embed(${PROJECT_BINARY_DIR}/generated/report_assets.cpp rotsync::report::detail chart_asset
                "${ROTSYNC_UPLOT_DIR}/uPlot.iife.min.js;${ROTSYNC_UPLOT_DIR}/uPlot.min.css"
                "Embedding uPlot from web/node_modules")
  target_compile_definitions(rotsync PRIVATE ROTSYNC_HAVE_REPORT_ASSETS=1)
  message(STATUS "rotsync: HTML report with uPlot from web/node_modules")
else()
  message(STATUS "rotsync: web/node_modules missing (run 'npm ci' in web/): HTML report disabled")
endif()

if(ROTSYNC_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  file(GLOB_RECURSE ROTSYNC_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cli/*.cpp)
  add_executable(rotsync_cli ${ROTSYNC_CLI_SOURCES})
  set_target_properties(rotsync_cli PROPERTIES OUTPUT_NAME rotsync)
  target_include_directories(rotsync_cli PRIVATE ${PROJECT_SOURCE_DIR}/cli)
  target_link_libraries(rotsync_cli PRIVATE rotsync CLI11::CLI11 fmt::fmt-header-only nlohmann_json::nlohmann_json rotsync_warnings)
  # Fewer pages to map and write at each start (docs/linuxcnc.md, "Speed"): the C++ runtime
  # and the npz libraries' archives (Debian's -dev packages ship them) linked into the
  # executable, their shared libraries dropped (--as-needed), and no PIE, so that no
  # relocation writes the vtables' pages. Not under the sanitizers (their runtimes replace
  # operator new and expect a PIE).
  if(NOT ROTSYNC_SANITIZE)
    target_link_options(rotsync_cli PRIVATE -static-libstdc++ -static-libgcc -no-pie
                        LINKER:--as-needed)
    foreach(_lib IN ITEMS minizip deflate z)
      find_library(ROTSYNC_${_lib}_ARCHIVE NAMES lib${_lib}.a)
      if(ROTSYNC_${_lib}_ARCHIVE)
        target_link_libraries(rotsync_cli PRIVATE ${ROTSYNC_${_lib}_ARCHIVE})
      endif()
    endforeach()
  endif()
endif()

if(ROTSYNC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(ROTSYNC_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

if(ROTSYNC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(ROTSYNC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(ROTSYNC_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# Packaging tests (tests/packaging/): after python/, whose module and install dir they use.
if(ROTSYNC_BUILD_TESTS)
  add_subdirectory(tests/packaging)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS rotsync EXPORT rotsync-targets)
if(ROTSYNC_BUILD_CLI)
  install(TARGETS rotsync_cli)
endif()
install(DIRECTORY include/rotsync ${PROJECT_BINARY_DIR}/include/rotsync
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT rotsync-targets NAMESPACE rotsync:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rotsync)
if(PLPLOT_FOUND)
  set(ROTSYNC_CONFIG_WITH_PLPLOT ON)
else()
  set(ROTSYNC_CONFIG_WITH_PLPLOT OFF)
endif()
configure_package_config_file(cmake/rotsync-config.cmake.in
  ${PROJECT_BINARY_DIR}/rotsync-config.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rotsync)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/rotsync-config-version.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/rotsync-config.cmake ${PROJECT_BINARY_DIR}/rotsync-config-version.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/rotsync)
