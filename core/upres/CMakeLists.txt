# SPDX-License-Identifier: GPL-3.0-or-later
# Dense strands from guides: the baselines, the paper mode, field sampling and the post-process.
hairsr_module(hairsr_upres
  SOURCES upres.cpp post_process.cpp grow.cpp
  PUBLIC_LIBS hairsr_gi hairsr_collide
  PRIVATE_LIBS TBB::tbb)
