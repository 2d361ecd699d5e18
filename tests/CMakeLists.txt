find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module folder under tests/unit/.
file(GLOB ROTSYNC_TEST_MODULES LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/unit
     ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(mod IN LISTS ROTSYNC_TEST_MODULES)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${mod}/*.cpp)
  if(NOT srcs)
    continue()
  endif()
  # tests/test_main.cpp unless the module has its own main (both end in require_all.hpp).
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${mod}/test_main.cpp)
    list(APPEND srcs ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
  endif()
  add_executable(test_${mod} ${srcs})
  # Some tests include fmt's headers (compiled against Debian's shared libfmt; rotsync itself
  # has fmt compiled in, its header-only form): linked only, no usage requirements.
  target_link_libraries(test_${mod} PRIVATE rotsync GTest::gtest nlohmann_json::nlohmann_json
                        $<TARGET_LINKER_FILE:fmt::fmt>)
  target_include_directories(test_${mod} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${mod} PRIVATE
    ROTSYNC_CLI_PATH="$<$<TARGET_EXISTS:rotsync_cli>:$<TARGET_FILE:rotsync_cli>>"
    ROTSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(TARGET rotsync_cli)
    add_dependencies(test_${mod} rotsync_cli)
  endif()
  gtest_discover_tests(test_${mod} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
# minizip writes the archives NpzWriter's must equal (tests/unit/report/test_npz_writer.cpp).
target_link_libraries(test_report PRIVATE PkgConfig::MINIZIP)

# The house rules of the repository (tests/repo/): no module includes a higher one, no file
# names a path outside the repository, and no library string names a CLI flag.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME repo.layers COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_layers.py
         ${PROJECT_SOURCE_DIR})
add_test(NAME repo.self_contained COMMAND Python3::Interpreter
         ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_self_contained.py ${PROJECT_SOURCE_DIR})
add_test(NAME repo.library_words COMMAND Python3::Interpreter
         ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_library_words.py ${PROJECT_SOURCE_DIR})
add_test(NAME repo.function_length COMMAND Python3::Interpreter
         ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_function_length.py ${PROJECT_SOURCE_DIR})
add_test(NAME repo.checks_fail_where_they_must COMMAND Python3::Interpreter
         ${CMAKE_CURRENT_SOURCE_DIR}/repo/test_checks.py)
# The README's example outputs are what its commands print (they cannot drift). They are the
# release build's: a Debug build differs in the noise (the sign of a 1e-15 mm "0", the time of
# the largest error on a flat plateau).
if(TARGET rotsync_cli AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME repo.readme_examples COMMAND Python3::Interpreter
           ${CMAKE_CURRENT_SOURCE_DIR}/repo/check_readme_examples.py ${PROJECT_SOURCE_DIR}/README.md
           $<TARGET_FILE:rotsync_cli>)
  set_tests_properties(repo.readme_examples PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
# Live comparison with LinuxCNC 2.9 (tests/linuxcnc/): skipped where it is not installed;
# one LinuxCNC runs at a time on a machine.
add_executable(test_linuxcnc_live ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc/test_live.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc/test_live_fir.cpp
               ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp)
target_link_libraries(test_linuxcnc_live PRIVATE rotsync GTest::gtest)
target_include_directories(test_linuxcnc_live PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc)
target_compile_definitions(test_linuxcnc_live PRIVATE ROTSYNC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# A skip shows as skipped, except under ROTSYNC_REQUIRE_ALL=1 (CI with every dependency
# installed, tests/test_main.cpp), where it fails.
if("$ENV{ROTSYNC_REQUIRE_ALL}" STREQUAL "1")
  gtest_discover_tests(test_linuxcnc_live DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 RESOURCE_LOCK linuxcnc)
else()
  gtest_discover_tests(test_linuxcnc_live DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 300 RESOURCE_LOCK linuxcnc SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
endif()
# Process-level benchmarks (bench/process_bench.py, docs/benchmarks.md): never in the default
# run (minutes of CPU); `ctest --test-dir build/release -C Bench -L bench` runs them.
if(TARGET rotsync_cli)
  add_test(NAME bench.process CONFIGURATIONS Bench COMMAND Python3::Interpreter
           ${PROJECT_SOURCE_DIR}/bench/process_bench.py --rotsync $<TARGET_FILE:rotsync_cli>
           --work ${CMAKE_BINARY_DIR}/bench-work
           --markdown ${CMAKE_BINARY_DIR}/bench-work/table.md)
  set_tests_properties(bench.process PROPERTIES LABELS bench TIMEOUT 7200 RUN_SERIAL TRUE)
  # ... and a smoke run of it in the default run (its --dry-run and two cases, --quick).
  add_test(NAME repo.process_bench COMMAND Python3::Interpreter
           ${CMAKE_CURRENT_SOURCE_DIR}/repo/test_process_bench.py $<TARGET_FILE:rotsync_cli>
           ${CMAKE_BINARY_DIR}/bench-smoke)
  set_tests_properties(repo.process_bench PROPERTIES TIMEOUT 600)
endif()
