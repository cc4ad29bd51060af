# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_module(hairsr_scene
  SOURCES motion.cpp scene.cpp
  PUBLIC_LIBS hairsr_strand hairsr_sim_params)
