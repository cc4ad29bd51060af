# SPDX-License-Identifier: GPL-3.0-or-later
# The DFTL hair simulator. TBB is private to the .cpp files.
hairsr_module(hairsr_sim
  SOURCES solver.cpp hair_grid.cpp
  PUBLIC_LIBS hairsr_strand hairsr_collide hairsr_scene
  PRIVATE_LIBS TBB::tbb)
