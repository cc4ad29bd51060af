// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/strand/stats.h"

#include <algorithm>
#include <limits>

namespace hairsr {

StrandStats computeStats(const StrandSet& set) {
    StrandStats st;
    st.strands = set.strandCount();
    st.points = set.pointCount();
    if (st.strands == 0) return st;
    st.minPoints = std::numeric_limits<uint32_t>::max();
    st.minLength = st.minSegment = std::numeric_limits<double>::infinity();
    double sumLength = 0, sumSegment = 0;
    size_t segments = 0;
    for (size_t s = 0; s < st.strands; ++s) {
        if (!set.isGuide.empty() && set.isGuide[s]) ++st.guides;
        const uint32_t m = set.pointsOf(s);
        st.minPoints = std::min(st.minPoints, m);
        st.maxPoints = std::max(st.maxPoints, m);
        double l = 0;
        for (uint32_t i = set.first(s); i < set.offsets[s + 1]; ++i) {
            st.bounds.extend(Vec3d(set.positions[i]));
            if (i == set.first(s)) continue;
            const double d = distance(Vec3d(set.positions[i]), Vec3d(set.positions[i - 1]));
            l += d;
            st.minSegment = std::min(st.minSegment, d);
            st.maxSegment = std::max(st.maxSegment, d);
            sumSegment += d;
            ++segments;
            if (d == 0) ++st.zeroLengthSegments;
        }
        st.minLength = std::min(st.minLength, l);
        st.maxLength = std::max(st.maxLength, l);
        sumLength += l;
    }
    st.meanLength = sumLength / double(st.strands);
    if (segments) st.meanSegment = sumSegment / double(segments);
    else st.minSegment = 0;
    return st;
}

}  // namespace hairsr
