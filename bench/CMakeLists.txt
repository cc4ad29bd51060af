# SPDX-License-Identifier: GPL-3.0-or-later
# bench/suite is the module behind `hairsr bench` and `hairsr compare` (always built); the other
# folders hold benchmark programs that print figures and assert nothing.
add_subdirectory(suite)
if(HAIRSR_BUILD_BENCH)
  file(GLOB _benches ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
  foreach(f ${_benches})
    get_filename_component(d ${f} DIRECTORY)
    if(NOT d STREQUAL "${CMAKE_CURRENT_SOURCE_DIR}/suite")
      add_subdirectory(${d})
    endif()
  endforeach()
endif()
