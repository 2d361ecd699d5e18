# The Python module `rotsync` (ROTSYNC_BUILD_PYTHON=ON), built with Debian's pybind11-dev into
# <build>/python/rotsync*.so; import it with PYTHONPATH=<build>/python.
# Debian's python3 (the one python3-numpy, -pytest and -matplotlib are installed for) unless
# -DPython3_EXECUTABLE=... names another: a pyenv or venv python3 first on PATH would lack them.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
set(ROTSYNC_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "The module's Python")
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy"
                RESULT_VARIABLE _numpy_missing OUTPUT_QUIET ERROR_QUIET)
if(_numpy_missing)
  message(FATAL_ERROR "ROTSYNC_BUILD_PYTHON: ${Python3_EXECUTABLE} cannot import numpy; install "
          "python3-numpy (.ci/install-deps) or pass -DPython3_EXECUTABLE=<a python3 with numpy>")
endif()

file(GLOB ROTSYNC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no LTO (it triples the build time for no measurable gain here).
pybind11_add_module(rotsync_python MODULE NO_EXTRAS ${ROTSYNC_PYTHON_SOURCES})
set_target_properties(rotsync_python PROPERTIES
  OUTPUT_NAME rotsync
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
# Its sources include fmt's headers (Debian's shared libfmt, linked only; rotsync has fmt
# compiled in, its header-only form).
target_link_libraries(rotsync_python PRIVATE rotsync rotsync_warnings nlohmann_json::nlohmann_json
                      $<TARGET_LINKER_FILE:fmt::fmt>)
# pybind11's Eigen caster trips GCC 12's -Wmaybe-uninitialized (a false positive in its headers).
target_compile_options(rotsync_python PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)

if(ROTSYNC_BUILD_TESTS)
  # The tests and the Fig. 14b example import the module from the build directory; nothing is
  # written into the source tree (no bytecode, no pytest cache).
  set(_env
    "PYTHONPATH=$<TARGET_FILE_DIR:rotsync_python>"
    "PYTHONDONTWRITEBYTECODE=1"
    "MPLBACKEND=Agg"
    "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig"
    "ROTSYNC_CLI=$<$<TARGET_EXISTS:rotsync_cli>:$<TARGET_FILE:rotsync_cli>>")
  file(GLOB ROTSYNC_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t IN LISTS ROTSYNC_PYTHON_TESTS)
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${name} ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 300)
  endforeach()
  # The shipped .pyi stubs equal the built module's and pass mypy --strict (Debian's mypy).
  add_test(NAME python.stubs
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_stubs.py
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/stubs-check)
  set_tests_properties(python.stubs PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 300)
  add_test(NAME python.example_fig14b
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/fig14b.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/fig14b.png
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.example_fig14b PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 300)
  add_test(NAME python.example_singularity
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/singularity_fig16_17.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/singularity_fig16_17.png
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.example_singularity PROPERTIES ENVIRONMENT "${_env}" TIMEOUT 300)
endif()

# cmake --install: the module and its PEP 561 stubs (python/rotsync-stubs/) into the Python
# site directory under the install prefix: Debian's dist-packages for its own prefixes
# (/usr/local -> lib/python3.X/dist-packages), else lib/python3.X/site-packages.
if(NOT DEFINED ROTSYNC_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c [=[
import os, sys, sysconfig
prefix = sys.argv[1].rstrip("/")
site = sysconfig.get_path("platlib")
if site.startswith(prefix + "/"):
    print(site[len(prefix) + 1:], end="")
else:
    site = sysconfig.get_path("platlib", "posix_prefix", vars={"platbase": prefix, "base": prefix})
    print(os.path.relpath(site, prefix), end="")
]=] ${CMAKE_INSTALL_PREFIX}
    OUTPUT_VARIABLE _site RESULT_VARIABLE _site_failed)
  if(_site_failed OR NOT _site)
    message(FATAL_ERROR "ROTSYNC_BUILD_PYTHON: ${Python3_EXECUTABLE} gives no site directory")
  endif()
  set(ROTSYNC_PYTHON_INSTALL_DIR ${_site} CACHE STRING
      "Where cmake --install puts the Python module, relative to CMAKE_INSTALL_PREFIX")
endif()
install(TARGETS rotsync_python LIBRARY DESTINATION ${ROTSYNC_PYTHON_INSTALL_DIR} COMPONENT python)
install(DIRECTORY rotsync-stubs DESTINATION ${ROTSYNC_PYTHON_INSTALL_DIR} COMPONENT python
        FILES_MATCHING PATTERN "*.pyi")
