# SPDX-License-Identifier: GPL-3.0-or-later
# Alembic curve caches, HDF5 (through libhdf5, private: no public header includes hdf5.h) and
# Ogawa (hairsr's own codec) back ends.
hairsr_module(hairsr_io_alembic
  SOURCES murmur3.cpp direct_write.cpp hdf5_util.cpp abc_archive.cpp curve_cache_writer.cpp curve_cache_reader.cpp
          curve_cache_copy.cpp ogawa_file.cpp ogawa_archive.cpp ogawa_curves.cpp curve_cache_common.cpp
          abc_version.cpp cache_merge.cpp
  PUBLIC_LIBS hairsr_strand
  PRIVATE_LIBS HDF5::HDF5)
target_compile_definitions(hairsr_io_alembic PRIVATE HAIRSR_VERSION="${PROJECT_VERSION}")
