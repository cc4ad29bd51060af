// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/preview.h"

#include <algorithm>
#include <cmath>

#include "core/base/error.h"

namespace hairsr {

Image8 geometryImagePreview(const GeometryImage& image, const PreviewOptions& options, float* usedScale) {
    if (image.channels < 3 || image.samples < 1 || image.data.size() != size_t(image.channels) * image.texels())
        throw ValueError("geometry image preview: the image is empty or inconsistent");
    if (options.pixelsPerTexel < 1 || options.pixelsPerTexel > 64)
        throw ValueError("geometry image preview: pixelsPerTexel must be 1..64, got " +
                         std::to_string(options.pixelsPerTexel));
    if (!(options.scale >= 0 && std::isfinite(options.scale)))
        throw ValueError("geometry image preview: scale must be >= 0 scene units");
    int sample = options.sample;
    if (sample < 0) sample = image.mode == GiMode::Paper ? 0 : int(image.samples) - 1;
    if (sample >= int(image.samples))
        throw ValueError("geometry image preview: sample " + std::to_string(sample) + " of " +
                         std::to_string(image.samples));
    const int c0 = 3 * sample;
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f}, maxAbs = 0;
    for (size_t t = 0; t < image.texels(); ++t) {
        if (!image.mask[t]) continue;
        for (int k = 0; k < 3; ++k) {
            float v = image.at(c0 + k, t);
            lo[k] = std::min(lo[k], v);
            hi[k] = std::max(hi[k], v);
            maxAbs = std::max(maxAbs, std::fabs(v));
        }
    }
    float scale = options.scale > 0 ? options.scale : (maxAbs > 0 ? maxAbs : 1.0f);
    if (image.mode == GiMode::Paper) {
        scale = 0;
        for (int k = 0; k < 3; ++k) scale = std::max(scale, hi[k] - lo[k]);
    }
    if (usedScale) *usedScale = scale;
    const int ppt = options.pixelsPerTexel;
    Image8 out(image.width * ppt, image.height * ppt, 4, 0);
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x) {
            size_t t = size_t(y) * image.width + x;
            uint8_t rgba[4] = {0, 0, 0, 0};
            if (image.mask[t]) {
                for (int k = 0; k < 3; ++k) {
                    float v = image.at(c0 + k, t), f;
                    if (image.mode == GiMode::Paper)
                        f = hi[k] > lo[k] ? 255.0f * std::clamp((v - lo[k]) / (hi[k] - lo[k]), 0.0f, 1.0f) : 128.0f;
                    else
                        f = 128.0f + 127.0f * std::clamp(v / scale, -1.0f, 1.0f);
                    rgba[k] = uint8_t(std::lround(std::isfinite(f) ? f : 0.0f));
                }
                rgba[3] = 255;
            }
            for (int py = 0; py < ppt; ++py)
                for (int px = 0; px < ppt; ++px) {
                    uint8_t* p = out.at(x * ppt + px, (image.height - 1 - y) * ppt + py);
                    std::copy(rgba, rgba + 4, p);
                }
        }
    return out;
}

}  // namespace hairsr
