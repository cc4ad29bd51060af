# SPDX-License-Identifier: GPL-3.0-or-later
# Mesh import through assimp (only mesh_import.cpp sees assimp's headers) and plain OBJ writers.
hairsr_module(hairsr_io_mesh
  SOURCES mesh_import.cpp obj_write.cpp
  PUBLIC_LIBS hairsr_strand
  PRIVATE_LIBS assimp::assimp)
