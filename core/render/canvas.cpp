// SPDX-License-Identifier: GPL-3.0-or-later
// Canvas: pixel blending, filled rectangles, colour helpers.
#include "core/render/canvas.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/base/error.h"

namespace hairsr {

Rgb mixRgb(Rgb a, Rgb b, float t) {
    t = std::clamp(t, 0.f, 1.f);
    auto m = [t](uint8_t u, uint8_t v) { return uint8_t(float(u) + (float(v) - float(u)) * t + 0.5f); };
    return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

Rgb hsvToRgb(double hue, double s, double v) {
    hue = hue - std::floor(hue);
    s = std::clamp(s, 0.0, 1.0);
    v = std::clamp(v, 0.0, 1.0);
    const double h6 = hue * 6.0;
    const int sector = std::min(int(h6), 5);
    const double f = h6 - sector;
    const double p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
    double r = v, g = t, b = p;
    switch (sector) {
        case 0: r = v; g = t; b = p; break;
        case 1: r = q; g = v; b = p; break;
        case 2: r = p; g = v; b = t; break;
        case 3: r = p; g = q; b = v; break;
        case 4: r = t; g = p; b = v; break;
        default: r = v; g = p; b = q; break;
    }
    auto c = [](double x) { return uint8_t(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
    return {c(r), c(g), c(b)};
}

Canvas::Canvas(Image8& image) : mImage(image) {
    if (image.channels != 3 && image.channels != 4)
        throw ValueError("Canvas: image has " + std::to_string(image.channels) +
                         " channels, expected 3 (RGB) or 4 (RGBA)");
    if (image.width < 0 || image.height < 0 ||
        image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(image.channels))
        throw ValueError("Canvas: image of " + std::to_string(image.width) + "x" +
                         std::to_string(image.height) + " pixels has " +
                         std::to_string(image.pixels.size()) + " bytes");
    resetClip();
}

void Canvas::setClip(int x0, int y0, int x1, int y1) {
    mX0 = std::clamp(x0, 0, mImage.width);
    mX1 = std::clamp(x1, mX0, mImage.width);
    mY0 = std::clamp(y0, 0, mImage.height);
    mY1 = std::clamp(y1, mY0, mImage.height);
}

void Canvas::fill(Rgb c) { fillRect(mX0, mY0, mX1, mY1, c, 1.f); }

void Canvas::fillRect(int x0, int y0, int x1, int y1, Rgb c, float alpha) {
    x0 = std::max(x0, mX0); y0 = std::max(y0, mY0);
    x1 = std::min(x1, mX1); y1 = std::min(y1, mY1);
    if (!(alpha > 0)) return;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) blendUnchecked(x, y, c, alpha);
}

}  // namespace hairsr
