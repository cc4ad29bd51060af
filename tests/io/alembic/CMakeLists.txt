# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_io_alembic
  SOURCES curve_cache_test.cpp curve_cache_scale_test.cpp archive_layout_test.cpp cache_merge_test.cpp h5_walk.cpp
  LIBS hairsr_io_alembic HDF5::HDF5
  TIMEOUT 300)
