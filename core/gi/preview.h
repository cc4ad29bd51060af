// SPDX-License-Identifier: GPL-3.0-or-later
// Pictures of geometry images for people (like Fig. 7 of the seed paper), never data: the
// images themselves stay real-valued.
#pragma once

#include "core/gi/geometry_image.h"
#include "core/base/image.h"

namespace hairsr {

struct PreviewOptions {
    /// Which strand sample to show; -1 = the root (sample 0) in paper mode, the tip (last
    /// sample) in deformation mode.
    int sample = -1;
    /// Deformation mode: the offset (scene units) that maps to full colour; colour channel k is
    /// 128 + 127 * clamp(d_k / scale, -1, 1) with (R, G, B) = (tangent, bitangent, normal).
    /// 0 = the largest |d_k| of the shown sample over the chart. Paper mode: colour channel k is
    /// 255 * clamp((c_k - lo_k) / (hi_k - lo_k), 0, 1) with lo/hi the channel's range over the
    /// chart (so that the picture fills the colour range; the data are Eq. 1 values).
    float scale = 0;
    /// Each texel becomes a block of this many pixels per side (1..64).
    int pixelsPerTexel = 1;
};

/// An RGBA picture (alpha 0 off the chart), v = 0 at the bottom row. `usedScale` receives the
/// deformation scale actually used (or the largest paper-mode channel range). Throws ValueError
/// for a sample out of range or a bad option.
Image8 geometryImagePreview(const GeometryImage& image, const PreviewOptions& options = {},
                            float* usedScale = nullptr);

}  // namespace hairsr
