# SPDX-License-Identifier: GPL-3.0-or-later
# Scalp parameterisation. CGAL (GPL-3.0-or-later) only in the two leaf files, linked PRIVATE.
hairsr_module(hairsr_scalp
  SOURCES scalp.cpp disk_param_cgal.cpp delaunay_cgal.cpp
  PUBLIC_LIBS hairsr_strand hairsr_scene
  PRIVATE_LIBS CGAL::CGAL Eigen3::Eigen TBB::tbb)
target_compile_definitions(hairsr_scalp PRIVATE CGAL_EIGEN3_ENABLED)
