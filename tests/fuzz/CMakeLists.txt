# libFuzzer harnesses (clang only): one executable per fuzz_*.cpp, run by .ci/run for a
# short time each, seeded from tests/fuzz/corpus/<name>/.
file(GLOB ROTSYNC_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(f IN LISTS ROTSYNC_FUZZERS)
  get_filename_component(name ${f} NAME_WE)
  add_executable(${name} ${f})
  target_link_libraries(${name} PRIVATE rotsync)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
