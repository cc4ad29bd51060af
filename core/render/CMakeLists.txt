# SPDX-License-Identifier: GPL-3.0-or-later
# Pictures made by hairsr itself: a strand preview (bake previews, contact sheets) and a small
# plot renderer (loss curves, the speed/accuracy plot), drawn with a built-in bitmap font.
hairsr_module(hairsr_render
  SOURCES canvas.cpp bitmap_font.cpp strand_preview.cpp plot.cpp
  PUBLIC_LIBS hairsr_strand)
