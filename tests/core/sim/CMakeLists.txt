# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_sim SOURCES test_solver.cpp test_collisions.cpp test_hair_grid.cpp test_extremes.cpp test_convergence.cpp test_reference.cpp
  LIBS hairsr_sim TBB::tbb)
