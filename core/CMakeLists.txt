# SPDX-License-Identifier: GPL-3.0-or-later
# Core library modules. Dependencies point one way:
#   base <- strand <- scene <- collide <- sim / scalp <- gi <- sr <- pipeline
add_subdirectory(base)
add_subdirectory(strand)
add_subdirectory(scene)
foreach(m collide sim scalp gi upres sr render pipeline learn)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
