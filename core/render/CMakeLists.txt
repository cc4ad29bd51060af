# SPDX-License-Identifier: GPL-3.0-or-later
# Pictures made by hairsr itself: a strand preview (bake previews, contact sheets) with a
# built-in bitmap font for its captions; and the runner of the matplotlib scripts in scripts/
# that draw the plots from CSV files (plot_script.h: the benchmark's, the training loss curves).
hairsr_module(hairsr_render
  SOURCES canvas.cpp bitmap_font.cpp strand_preview.cpp plot_script.cpp
  PUBLIC_LIBS hairsr_strand)
# Where scripts/ is when the tools run from a build tree without it beside them.
target_compile_definitions(hairsr_render PRIVATE HAIRSR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
