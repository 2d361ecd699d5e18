# A project that uses rotsync as a library: the installed package (find_package) or, with
# -DROTSYNC_SOURCE_DIR=<rotsync>, the source tree (add_subdirectory). Built by
# tests/packaging/CMakeLists.txt through `ctest --build-and-test`.
cmake_minimum_required(VERSION 3.25)
project(rotsync_consumer LANGUAGES CXX)
if(ROTSYNC_SOURCE_DIR)
  add_subdirectory(${ROTSYNC_SOURCE_DIR} rotsync EXCLUDE_FROM_ALL)
else()
  find_package(rotsync 0.1 REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE rotsync::rotsync)
enable_testing()
add_test(NAME consumer COMMAND consumer)
