# SPDX-License-Identifier: GPL-3.0-or-later
# The test tree mirrors the source tree: tests/core/<module>, tests/io/<module>, tests/plugin.
file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/core/* ${CMAKE_CURRENT_SOURCE_DIR}/io/*
     ${CMAKE_CURRENT_SOURCE_DIR}/plugin/*)
list(SORT _dirs)
foreach(d ${_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
# Fuzz harnesses (replayed on their corpus in the normal build; libFuzzer with HAIRSR_FUZZ=ON).
add_subdirectory(fuzz)
