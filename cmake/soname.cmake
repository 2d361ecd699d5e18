# rotsync_soname(<out> <name> <libraries>): the SONAME (e.g. libplplot.so.17) of the shared
# library lib<name>.so among <libraries> (full paths, as pkg-config's *_LINK_LIBRARIES give
# them), read from its dynamic section with objdump. A fatal error if there is none.
function(rotsync_soname out name libraries)
  foreach(lib IN LISTS libraries)
    get_filename_component(file "${lib}" NAME)
    if(NOT file STREQUAL "lib${name}.so")
      continue()
    endif()
    if(NOT CMAKE_OBJDUMP)
      message(FATAL_ERROR "rotsync: no objdump to read the SONAME of ${lib} (binutils)")
    endif()
    execute_process(COMMAND ${CMAKE_OBJDUMP} -p "${lib}" OUTPUT_VARIABLE dump
                    RESULT_VARIABLE rc ERROR_QUIET)
    if(rc EQUAL 0 AND dump MATCHES "SONAME +([^ \r\n]+)")
      set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
      return()
    endif()
    message(FATAL_ERROR "rotsync: ${lib} has no SONAME (objdump -p)")
  endforeach()
  message(FATAL_ERROR "rotsync: pkg-config gives no lib${name}.so among: ${libraries}")
endfunction()
