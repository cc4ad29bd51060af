// SPDX-License-Identifier: GPL-3.0-or-later
// StrandSet: a structure-of-arrays set of polyline strands (guides or dense hair).
//
// Strand s owns points [offsets[s], offsets[s+1]). Per-point arrays have pointCount()
// entries, per-strand arrays strandCount() entries; optional arrays are empty when absent.
// Positions are in scene units (the scene file says how many metres a unit is).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/vec.h"

namespace hairsr {

/// Where a strand's root sits on the scalp mesh: a triangle and barycentric weights of its
/// three vertices. triangle < 0 means "not bound yet".
struct RootBinding {
    int32_t triangle = -1;
    float bary[3] = {0, 0, 0};
    bool bound() const { return triangle >= 0; }
};

struct StrandSet {
    std::vector<uint32_t> offsets{0};   ///< [strands + 1] first point of each strand
    std::vector<Vec3f> positions;       ///< [points] scene units
    std::vector<float> widths;          ///< [points] scene units (diameter); empty = none
    std::vector<float> restLengths;     ///< [points] rest length of the segment ending at the
                                        ///< point (0 at the root); empty = not computed
    std::vector<uint8_t> isGuide;       ///< [strands] 1 for guide strands; empty = all 0
    std::vector<int32_t> guideIds;      ///< [strands] guide index driving the strand, -1 none
    std::vector<RootBinding> roots;     ///< [strands] scalp binding; empty = unbound
    std::vector<Vec2f> rootUVs;         ///< [strands] scalp UV in [0,1]^2; empty = none
    std::vector<uint32_t> sourcePointCounts; ///< [strands] point counts before resampling;
                                             ///< empty when never resampled

    size_t strandCount() const { return offsets.size() - 1; }
    size_t pointCount() const { return positions.size(); }
    uint32_t first(size_t s) const { return offsets[s]; }
    uint32_t pointsOf(size_t s) const { return offsets[s + 1] - offsets[s]; }
    /// True when every strand has the same number of points (the internal layout after
    /// resampling); `samples` receives that number.
    bool uniform(uint32_t* samples = nullptr) const;

    /// Appends a strand; returns its index.
    size_t addStrand(const Vec3f* points, uint32_t count, const float* widths = nullptr);
    /// Per-strand point counts.
    std::vector<uint32_t> pointCounts() const;
    /// Arc length of strand s in scene units (from positions).
    double strandLength(size_t s) const;
    /// Fills restLengths from the current positions.
    void computeRestLengths();

    /// Checks internal consistency and finiteness. Throws ValueError naming `where`, the
    /// strand and the point ("sintel.tfx: strand 12, point 3: position is NaN").
    void validate(const std::string& where) const;
};

}  // namespace hairsr
