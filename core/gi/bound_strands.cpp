// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/bound_strands.h"

#include "core/base/error.h"

namespace hairsr {

BoundStrands BoundStrands::make(const Scalp& scalp, const StrandSet& strands, const std::string& what) {
    strands.validate(what);
    BoundStrands b;
    if (strands.strandCount() == 0) throw ValueError(what + ": no strands");
    if (!strands.uniform(&b.samples))
        throw ValueError(what + ": strands have different point counts (strand 0 has " +
                         std::to_string(strands.pointsOf(0)) +
                         "); resample them to a fixed number of samples first");
    if (b.samples < 2) throw ValueError(what + ": strands need at least 2 points");
    const size_t n = strands.strandCount();
    b.rest = strands.positions;
    if (strands.restLengths.size() == strands.positions.size()) {
        b.restLengths = strands.restLengths;
    } else {
        StrandSet copy;
        copy.offsets = strands.offsets;
        copy.positions = strands.positions;
        copy.computeRestLengths();
        b.restLengths = std::move(copy.restLengths);
    }
    bool haveRoots = strands.roots.size() == n;
    if (haveRoots)
        for (const RootBinding& r : strands.roots) haveRoots = haveRoots && r.bound();
    if (haveRoots) {
        b.roots = strands.roots;
        for (size_t s = 0; s < n; ++s)
            if (size_t(b.roots[s].triangle) >= scalp.mesh().triangleCount())
                throw ValueError(what + ": strand " + std::to_string(s) + " is bound to triangle " +
                                 std::to_string(b.roots[s].triangle) + " but the scalp has " +
                                 std::to_string(scalp.mesh().triangleCount()));
    } else {
        std::vector<Vec3f> firsts(n);
        for (size_t s = 0; s < n; ++s) firsts[s] = strands.positions[strands.first(s)];
        b.roots = scalp.bind(firsts);
    }
    b.uvs.resize(n);
    b.frames.resize(n);
    for (size_t s = 0; s < n; ++s) {
        b.uvs[s] = scalp.uvOf(b.roots[s]);
        b.frames[s] = scalp.frameOf(b.roots[s]);
    }
    return b;
}

void checkFramePositions(const std::vector<Vec3f>& positions, size_t strands, uint32_t samples,
                         const std::string& what) {
    if (positions.size() != strands * samples)
        throw ValueError(what + ": expected " + std::to_string(strands) + " strands x " +
                         std::to_string(samples) + " samples = " + std::to_string(strands * samples) +
                         " positions, got " + std::to_string(positions.size()));
    for (size_t i = 0; i < positions.size(); ++i)
        if (!isFinite(positions[i]))
            throw ValueError(what + ": strand " + std::to_string(i / samples) + ", sample " +
                             std::to_string(i % samples) + ": position is not finite");
}

}  // namespace hairsr
