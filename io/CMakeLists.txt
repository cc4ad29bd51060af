# SPDX-License-Identifier: GPL-3.0-or-later
# File formats. Each heavy library (HDF5, assimp) lives in its own module.
foreach(m alembic mesh curves scene image)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
