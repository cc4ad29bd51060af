# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_io_alembic
  SOURCES curve_cache_test.cpp curve_cache_scale_test.cpp archive_layout_test.cpp h5_walk.cpp cache_merge_test.cpp
    cache_hardening_test.cpp direct_write_test.cpp
          ogawa_test.cpp ogawa_corrupt_test.cpp cache_conventions_test.cpp curve_cache_copy_test.cpp
          ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_ogawa.cpp
  LIBS hairsr_io_alembic HDF5::HDF5
  TIMEOUT 300)
