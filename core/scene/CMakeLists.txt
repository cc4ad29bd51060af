# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_module(hairsr_scene
  SOURCES motion.cpp scene.cpp sim_params.cpp up_axis.cpp
  PUBLIC_LIBS hairsr_strand)
