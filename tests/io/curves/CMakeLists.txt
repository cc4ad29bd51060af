# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_io_curves SOURCES test_curve_formats.cpp test_curve_fuzz.cpp
  LIBS hairsr_io_curves hairsr_io_mesh TIMEOUT 120)
