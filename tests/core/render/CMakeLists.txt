# SPDX-License-Identifier: GPL-3.0-or-later
hairsr_test(test_render SOURCES test_font.cpp test_strand_preview.cpp test_plot_script.cpp
  LIBS hairsr_render hairsr_io_image)
