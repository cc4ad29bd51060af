# SPDX-License-Identifier: GPL-3.0-or-later
# The stages of a run, in memory: colliders, simulation, (upres, bake). No file formats here.
hairsr_module(hairsr_pipeline
  SOURCES colliders.cpp simulate.cpp guide_sim.cpp groom_setup.cpp groom_checks.cpp dense_frames.cpp
  PUBLIC_LIBS hairsr_sim hairsr_collide hairsr_scene hairsr_upres hairsr_sr
  PRIVATE_LIBS TBB::tbb)
