# SPDX-License-Identifier: GPL-3.0-or-later
# Benchmark programs: they print figures, they assert nothing.
file(GLOB _benches ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(f ${_benches})
  get_filename_component(d ${f} DIRECTORY)
  add_subdirectory(${d})
endforeach()
