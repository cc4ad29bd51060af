# SPDX-License-Identifier: GPL-3.0-or-later
# The test tree mirrors the source tree: tests/core/<module>, tests/io/<module>, tests/job,
# tests/bench (bench/suite), tests/plugin/<tool>.
include(HairsrSanitize)
if(HAIRSR_SANITIZE)
  # The sanitizer configuration runs the tests of what reads and writes files: io, core/base
  # (AtomicFile, input checks) and the fuzz corpus replays; with HAIRSR_SANITIZE_CLI=ON also
  # the command-line tools' tests (which need every module built).
  option(HAIRSR_SANITIZE_CLI "Also run the CLI tests in the sanitizer configuration" OFF)
  file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/io/* ${CMAKE_CURRENT_SOURCE_DIR}/core/base)
  if(HAIRSR_SANITIZE_CLI)
    list(APPEND _dirs ${CMAKE_CURRENT_SOURCE_DIR}/plugin/cli)
  endif()
else()
  file(GLOB _dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/core/* ${CMAKE_CURRENT_SOURCE_DIR}/io/*
       ${CMAKE_CURRENT_SOURCE_DIR}/job ${CMAKE_CURRENT_SOURCE_DIR}/bench ${CMAKE_CURRENT_SOURCE_DIR}/plugin/*)
endif()
list(SORT _dirs)
foreach(d ${_dirs})
  if(IS_DIRECTORY ${d} AND EXISTS ${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
# Fuzz harnesses (replayed on their corpus in the normal build; libFuzzer with HAIRSR_FUZZ=ON).
add_subdirectory(fuzz)
