// SPDX-License-Identifier: GPL-3.0-or-later
// Canvas: drawing on an Image8 (pixel blending, filled rectangles), clipped to a rectangle;
// the strand preview's antialiased hairlines are its own (strand_preview.cpp).
#pragma once

#include <cstdint>

#include "core/base/image.h"

namespace hairsr {

/// An 8-bit sRGB colour.
struct Rgb {
    uint8_t r = 0, g = 0, b = 0;
    constexpr bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
    constexpr bool operator!=(const Rgb& o) const { return !(*this == o); }
};

/// Linear blend a + (b - a) t of two colours, t in [0, 1].
Rgb mixRgb(Rgb a, Rgb b, float t);
/// Colour from hue in [0, 1) (wraps), saturation and value in [0, 1].
Rgb hsvToRgb(double hue, double saturation, double value);

/// Draws into an Image8 with 3 (RGB) or 4 (RGBA) channels; RGBA pixels that are drawn on
/// become opaque. Every primitive is clipped to the clip rectangle [x0, x1) x [y0, y1) (pixels,
/// y down), which starts as the whole image. Pixel (i, j) covers [i, i+1) x [j, j+1); its
/// centre is (i + 0.5, j + 0.5).
class Canvas {
public:
    /// Throws ValueError when `image` has not 3 or 4 channels or its pixel array does not match.
    explicit Canvas(Image8& image);

    Image8& image() { return mImage; }
    int width() const { return mImage.width; }
    int height() const { return mImage.height; }

    /// Restricts drawing to [x0, x1) x [y0, y1), intersected with the image.
    void setClip(int x0, int y0, int x1, int y1);
    void resetClip() { setClip(0, 0, mImage.width, mImage.height); }

    /// Blends colour `c` with opacity `alpha` in [0, 1] into pixel (x, y) when inside the clip.
    void blend(int x, int y, Rgb c, float alpha) {
        if (x < mX0 || x >= mX1 || y < mY0 || y >= mY1 || !(alpha > 0)) return;
        blendUnchecked(x, y, c, alpha);
    }
    /// blend() without the clip test: (x, y) must lie inside the image.
    void blendUnchecked(int x, int y, Rgb c, float alpha) {
        uint8_t* p = mImage.at(x, y);
        if (alpha >= 1.f) {
            p[0] = c.r; p[1] = c.g; p[2] = c.b;
        } else {
            // Integer blend with a 0..256 weight: deterministic and cheap.
            const int w = int(alpha * 256.f + 0.5f);
            p[0] = uint8_t(p[0] + (((int(c.r) - p[0]) * w) >> 8));
            p[1] = uint8_t(p[1] + (((int(c.g) - p[1]) * w) >> 8));
            p[2] = uint8_t(p[2] + (((int(c.b) - p[2]) * w) >> 8));
        }
        if (mImage.channels == 4) p[3] = 255;
    }

    /// Fills the whole clip rectangle.
    void fill(Rgb c);
    /// Fills [x0, x1) x [y0, y1).
    void fillRect(int x0, int y0, int x1, int y1, Rgb c, float alpha = 1.f);

private:
    Image8& mImage;
    int mX0 = 0, mY0 = 0, mX1 = 0, mY1 = 0;
};

}  // namespace hairsr
