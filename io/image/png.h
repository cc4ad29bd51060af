// SPDX-License-Identifier: GPL-3.0-or-later
// PNG output for pictures people look at (geometry images, bake previews). Never used for data:
// geometry images stay real-valued in memory and in caches.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace hairsr {

/// An 8-bit image, row-major from the top row, `channels` interleaved (1 grey, 3 RGB, 4 RGBA).
struct Image8 {
    int width = 0, height = 0, channels = 3;
    std::vector<uint8_t> pixels;  ///< [height x width x channels]

    Image8() = default;
    Image8(int w, int h, int c, uint8_t fill = 0)
        : width(w), height(h), channels(c), pixels(size_t(w) * h * c, fill) {}
    uint8_t* at(int x, int y) { return &pixels[(size_t(y) * width + x) * channels]; }
    const uint8_t* at(int x, int y) const { return &pixels[(size_t(y) * width + x) * channels]; }
};

/// Writes `image` as a PNG, atomically (temporary name, then rename). Throws IoError.
void writePng(const std::filesystem::path& path, const Image8& image);
/// Reads an 8-bit PNG (grey, RGB or RGBA). Throws IoError / FormatError.
Image8 readPng(const std::filesystem::path& path);

}  // namespace hairsr
