// SPDX-License-Identifier: GPL-3.0-or-later
// A tiny built-in 5x7 bitmap font (plus 2 descender rows) (printable ASCII 32..126, designed for hairsr) so that
// previews carry captions without any font library.
#pragma once

#include <string>

#include "core/render/canvas.h"

namespace hairsr {

constexpr int kGlyphWidth = 5;    ///< glyph cell width, font pixels
constexpr int kGlyphAscent = 7;   ///< rows above the baseline (capitals, digits), font pixels
constexpr int kGlyphHeight = 9;   ///< glyph cell height with the 2 descender rows, font pixels
constexpr int kGlyphAdvance = 6;  ///< horizontal advance per character, font pixels
constexpr int kLineAdvance = 10;  ///< vertical advance per line ('\n'), font pixels

/// True when font pixel (col, row) of character `c` is set; col in [0, 5), row in [0, 9) from
/// the top (rows 7 and 8 are descenders). Characters outside printable ASCII draw as '?'.
bool glyphPixel(char c, int col, int row);

/// Width in image pixels of the widest line of `text` at integer `scale` (>= 1); 0 for "".
int textWidth(const std::string& text, int scale = 1);
/// Height in image pixels of `text` (9 * scale for one line, + 10 * scale per extra line).
int textHeight(const std::string& text, int scale = 1);

/// Draws `text` with its top-left corner at pixel (x, y); each font pixel is a scale x scale
/// block. '\n' starts a new line. Clipped to the canvas clip rectangle.
void drawText(Canvas& canvas, int x, int y, const std::string& text, Rgb colour, int scale = 1);
/// Draws `text` rotated 90 degrees counter-clockwise (reading bottom to top, as a y-axis label);
/// (x, y) is the top-left corner of the rotated box, which is textHeight wide and textWidth tall.
void drawTextVertical(Canvas& canvas, int x, int y, const std::string& text, Rgb colour,
                      int scale = 1);

}  // namespace hairsr
