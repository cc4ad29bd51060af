# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_collide SOURCES test_analytic.cpp test_mesh_level_set.cpp test_collider_set.cpp test_deforming_mesh.cpp test_collider_query.cpp
  LIBS hairsr_collide)
