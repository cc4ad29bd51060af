// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/strand/strand_set.h"

#include <cmath>

#include "core/base/error.h"

namespace hairsr {

bool StrandSet::uniform(uint32_t* samples) const {
    if (strandCount() == 0) return false;
    uint32_t n = pointsOf(0);
    for (size_t s = 1; s < strandCount(); ++s)
        if (pointsOf(s) != n) return false;
    if (samples) *samples = n;
    return true;
}

size_t StrandSet::addStrand(const Vec3f* points, uint32_t count, const float* w) {
    positions.insert(positions.end(), points, points + count);
    if (w) {
        widths.resize(offsets.back(), 0.0f);
        widths.insert(widths.end(), w, w + count);
    } else if (!widths.empty()) {
        widths.resize(offsets.back() + count, widths.back());
    }
    offsets.push_back(offsets.back() + count);
    return strandCount() - 1;
}

std::vector<uint32_t> StrandSet::pointCounts() const {
    std::vector<uint32_t> c(strandCount());
    for (size_t s = 0; s < c.size(); ++s) c[s] = pointsOf(s);
    return c;
}

double StrandSet::strandLength(size_t s) const {
    double l = 0;
    for (uint32_t i = first(s) + 1; i < offsets[s + 1]; ++i)
        l += distance(Vec3d(positions[i]), Vec3d(positions[i - 1]));
    return l;
}

void StrandSet::computeRestLengths() {
    restLengths.assign(positions.size(), 0.0f);
    for (size_t s = 0; s < strandCount(); ++s)
        for (uint32_t i = first(s) + 1; i < offsets[s + 1]; ++i)
            restLengths[i] = float(distance(Vec3d(positions[i]), Vec3d(positions[i - 1])));
}

void StrandSet::validate(const std::string& where) const {
    auto fail = [&](const std::string& what) { throw ValueError(where + ": " + what); };
    if (offsets.empty() || offsets.front() != 0) fail("strand offsets do not start at 0");
    for (size_t s = 0; s + 1 < offsets.size(); ++s)
        if (offsets[s + 1] < offsets[s])
            fail("strand " + std::to_string(s) + ": negative point count");
    if (offsets.back() != positions.size())
        fail("strand point counts add up to " + std::to_string(offsets.back()) + " but there are " +
             std::to_string(positions.size()) + " points");
    const size_t n = strandCount();
    auto checkSize = [&](size_t have, size_t want, const char* name) {
        if (have != 0 && have != want)
            fail(std::string(name) + " has " + std::to_string(have) + " entries, expected " +
                 std::to_string(want));
    };
    checkSize(widths.size(), positions.size(), "widths");
    checkSize(restLengths.size(), positions.size(), "restLengths");
    checkSize(isGuide.size(), n, "isGuide");
    checkSize(guideIds.size(), n, "guideIds");
    checkSize(roots.size(), n, "roots");
    checkSize(rootUVs.size(), n, "rootUVs");
    checkSize(sourcePointCounts.size(), n, "sourcePointCounts");
    for (size_t s = 0; s < n; ++s) {
        for (uint32_t i = first(s); i < offsets[s + 1]; ++i) {
            if (!isFinite(positions[i]))
                fail("strand " + std::to_string(s) + ", point " + std::to_string(i - first(s)) +
                     ": position is not finite (" + std::to_string(positions[i].x) + ", " +
                     std::to_string(positions[i].y) + ", " + std::to_string(positions[i].z) + ")");
            if (!widths.empty() && !(std::isfinite(widths[i]) && widths[i] >= 0))
                fail("strand " + std::to_string(s) + ", point " + std::to_string(i - first(s)) +
                     ": width is negative or not finite");
        }
    }
}

}  // namespace hairsr
