# SPDX-License-Identifier: GPL-3.0-or-later
# Colliders. OpenVDB is confined to mesh_level_set.cpp and linked privately.
hairsr_module(hairsr_collide
  SOURCES collider.cpp analytic.cpp collider_set.cpp collider_query.cpp mesh_level_set.cpp closest_point.cpp deforming_mesh.cpp
  PUBLIC_LIBS hairsr_base
  PRIVATE_LIBS OpenVDB::openvdb)
