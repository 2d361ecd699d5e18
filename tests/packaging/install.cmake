# cmake -DBUILD_DIR=<build> -DPREFIX=<dir> -P install.cmake: a fresh `cmake --install`.
file(REMOVE_RECURSE ${PREFIX})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "cmake --install ${BUILD_DIR} --prefix ${PREFIX} failed: ${rc}")
endif()
# The exported package names no file of the build machine: every path is under the prefix
# or an imported target's.
file(GLOB_RECURSE _cfg ${PREFIX}/*/cmake/rotsync/*.cmake)
foreach(f IN LISTS _cfg)
  file(READ ${f} text)
  foreach(bad ${BUILD_DIR} "/usr/lib/" "libplplot.so" "libplplot.a")
    string(FIND "${text}" "${bad}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} names '${bad}': the package must use imported targets")
    endif()
  endforeach()
endforeach()
if(NOT _cfg)
  message(FATAL_ERROR "no rotsync-config.cmake under ${PREFIX}")
endif()
