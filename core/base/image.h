// SPDX-License-Identifier: GPL-3.0-or-later
// An 8-bit picture in memory (previews, plots, geometry-image views). Pictures people look at
// only: geometry images stay real-valued. Files are io/image's business (io/image/png.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace hairsr {

/// An 8-bit image, row-major from the top row, `channels` interleaved (1 grey, 3 RGB, 4 RGBA).
struct Image8 {
    int width = 0, height = 0, channels = 3;
    std::vector<uint8_t> pixels;  ///< [height x width x channels]

    Image8() = default;
    Image8(int w, int h, int c, uint8_t fill = 0)
        : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c, fill) {}
    uint8_t* at(int x, int y) { return &pixels[(std::size_t(y) * width + x) * channels]; }
    const uint8_t* at(int x, int y) const { return &pixels[(std::size_t(y) * width + x) * channels]; }
};

}  // namespace hairsr
