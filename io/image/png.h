// SPDX-License-Identifier: GPL-3.0-or-later
// PNG output for pictures people look at (geometry images, bake previews). Never used for data:
// geometry images stay real-valued in memory and in caches.
#pragma once

#include <filesystem>

#include "core/base/image.h"

namespace hairsr {

/// Writes `image` as a PNG, atomically (temporary name, then rename). Throws IoError.
void writePng(const std::filesystem::path& path, const Image8& image);
/// Reads an 8-bit PNG (grey, RGB or RGBA). Throws IoError / FormatError.
Image8 readPng(const std::filesystem::path& path);

}  // namespace hairsr
