# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_io_curves SOURCES test_curve_formats.cpp test_curve_fuzz.cpp
  LIBS hairsr_io_curves hairsr_io_mesh TIMEOUT 120)
# Every reader against FIFOs, devices, directories, symlink loops, unreadable files.
hairsr_test(test_io_input_files SOURCES test_input_files.cpp
  LIBS hairsr_io_curves hairsr_io_mesh hairsr_io_alembic hairsr_io_scene hairsr_io_image TIMEOUT 300)
