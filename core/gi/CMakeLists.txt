# SPDX-License-Identifier: GPL-3.0-or-later
# Geometry images: UV grids and masks, guide selection and Delaunay filling, encode/decode in
# paper and deformation mode, reconstruction, previews.
hairsr_module(hairsr_gi
  SOURCES grid.cpp bound_strands.cpp geometry_image.cpp guide_field.cpp guide_select.cpp
          reconstruct.cpp preview.cpp
  PUBLIC_LIBS hairsr_scalp
  PRIVATE_LIBS TBB::tbb Eigen3::Eigen)
