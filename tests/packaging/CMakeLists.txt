# Packaging tests: rotsync used as its users use it.
#  packaging.install          cmake --install of this build into a temporary prefix
#  packaging.find_package     a consumer project configured, built and run against that prefix
#  packaging.add_subdirectory the same consumer with rotsync's source tree as a subdirectory
#                             (configured and generated)
#  packaging.python_install   the installed module imports from the prefix's site directory
#                             and mypy type-checks a user's script against the installed stubs
#  packaging.pip              pip install --no-build-isolation --no-index . into a venv
# The consumer builds use this build's compiler and compiler launcher (ccache); sanitizer
# builds skip them (the consumer would need the sanitizer runtime too).
if(ROTSYNC_SANITIZE)
  return()
endif()

set(_pkg ${CMAKE_CURRENT_BINARY_DIR})
set(_prefix ${_pkg}/prefix)
set(_consumer ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
set(_generator_options --build-generator ${CMAKE_GENERATOR})
set(_options -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND _options -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()

add_test(NAME packaging.install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${_prefix}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install.cmake)
set_tests_properties(packaging.install PROPERTIES FIXTURES_SETUP rotsync_prefix TIMEOUT 120)

add_test(NAME packaging.find_package
         COMMAND ${CMAKE_CTEST_COMMAND} --build-and-test ${_consumer} ${_pkg}/find_package
                 ${_generator_options} --build-noclean
                 --build-options ${_options} -DCMAKE_PREFIX_PATH=${_prefix}
                 --test-command ${CMAKE_CTEST_COMMAND} --output-on-failure)
set_tests_properties(packaging.find_package PROPERTIES FIXTURES_REQUIRED rotsync_prefix
                     TIMEOUT 300 PASS_REGULAR_EXPRESSION "100% tests passed")

# add_subdirectory: configured and generated (every target and link item resolved), not built:
# building would compile the whole library a second time, minutes on CI's two cores; what can
# go wrong only in this mode (top-level checks, paths, imported targets' scopes) shows here.
add_test(NAME packaging.add_subdirectory
         COMMAND ${CMAKE_COMMAND} -S ${_consumer} -B ${_pkg}/add_subdirectory
                 -G ${CMAKE_GENERATOR} ${_options} -DROTSYNC_SOURCE_DIR=${PROJECT_SOURCE_DIR})
set_tests_properties(packaging.add_subdirectory PROPERTIES TIMEOUT 300)

if(TARGET rotsync_python)
  set(_py_env "PYTHONDONTWRITEBYTECODE=1" "ROTSYNC_VERSION=${PROJECT_VERSION}")
  add_test(NAME packaging.python_install
           COMMAND ${ROTSYNC_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_installed.py
                   ${_prefix}/${ROTSYNC_PYTHON_INSTALL_DIR} ${_pkg}/mypy-installed)
  set_tests_properties(packaging.python_install PROPERTIES FIXTURES_REQUIRED rotsync_prefix
                       ENVIRONMENT "${_py_env}" TIMEOUT 300)
  add_test(NAME packaging.pip
           COMMAND ${ROTSYNC_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pip_install.py
                   ${PROJECT_SOURCE_DIR} ${_pkg}/pip)
  set_tests_properties(packaging.pip PROPERTIES TIMEOUT 600
                       ENVIRONMENT "${_py_env};ROTSYNC_CMAKE_BUILD_DIR=${PROJECT_BINARY_DIR}")
endif()
