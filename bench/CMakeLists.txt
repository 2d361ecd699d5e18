find_package(benchmark REQUIRED)
file(GLOB ROTSYNC_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(b IN LISTS ROTSYNC_BENCHES)
  get_filename_component(name ${b} NAME_WE)
  add_executable(${name} ${b})
  target_link_libraries(${name} PRIVATE rotsync benchmark::benchmark benchmark::benchmark_main
                        $<TARGET_LINKER_FILE:fmt::fmt>)  # (fmt's headers; libfmt linked only)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
