// SPDX-License-Identifier: GPL-3.0-or-later
// Small pixel helpers shared by the render tests.
#pragma once

#include <cstddef>
#include <functional>

#include "core/render/canvas.h"
#include "io/image/png.h"

namespace hairsr::test {

inline Rgb pixel(const Image8& im, int x, int y) {
    const uint8_t* p = im.at(x, y);
    return {p[0], p[1], p[2]};
}

/// Number of pixels for which `pred(x, y, colour)` holds.
inline size_t countPixels(const Image8& im, const std::function<bool(int, int, Rgb)>& pred) {
    size_t n = 0;
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            if (pred(x, y, pixel(im, x, y))) ++n;
    return n;
}

inline size_t countNot(const Image8& im, Rgb background) {
    return countPixels(im, [&](int, int, Rgb c) { return c != background; });
}

}  // namespace hairsr::test
