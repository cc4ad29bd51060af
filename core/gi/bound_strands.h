// SPDX-License-Identifier: GPL-3.0-or-later
// Strands at rest bound to the scalp: the rest-pose data every geometry-image and reconstruction
// step needs, prepared once (root binding, UV, rest root frame).
#pragma once

#include <string>
#include <vector>

#include "core/scalp/scalp.h"

namespace hairsr {

struct BoundStrands {
    uint32_t samples = 0;               ///< points per strand (all strands alike)
    std::vector<Vec3f> rest;            ///< [strands x samples] rest positions, scene units
    std::vector<float> restLengths;     ///< [strands x samples] segment ending at each point
    std::vector<RootBinding> roots;     ///< [strands]
    std::vector<Vec2f> uvs;             ///< [strands] root UV in [0,1]^2
    std::vector<Frame> frames;          ///< [strands] rest-pose root frames

    size_t count() const { return roots.size(); }
    const Vec3f* strand(size_t s) const { return rest.data() + s * samples; }

    /// Binds `strands` (rest pose, every strand with the same number of points >= 2; resample
    /// first) to `scalp`. Existing bound `roots` are kept, otherwise each first point is bound to
    /// the nearest scalp point. Throws ValueError naming `what` and the strand when the layout is
    /// not uniform, a position is not finite or a binding is out of range.
    static BoundStrands make(const Scalp& scalp, const StrandSet& strands, const std::string& what);
};

/// Checks a per-frame position array [strands x samples] for size and finiteness; throws
/// ValueError naming `what`, the strand and the sample.
void checkFramePositions(const std::vector<Vec3f>& positions, size_t strands, uint32_t samples,
                         const std::string& what);

}  // namespace hairsr
