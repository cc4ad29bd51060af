// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/strand/resample.h"

#include <string>

#include "core/base/error.h"

namespace hairsr {

StrandSet resampleByArcLength(const StrandSet& in, uint32_t samples) {
    if (samples < 2)
        throw ValueError("resample: samples per strand must be at least 2, got " +
                         std::to_string(samples));
    const size_t n = in.strandCount();
    StrandSet out;
    out.offsets.resize(n + 1);
    for (size_t s = 0; s <= n; ++s) out.offsets[s] = uint32_t(s * samples);
    out.positions.resize(n * samples);
    const bool hasWidths = !in.widths.empty();
    if (hasWidths) out.widths.resize(n * samples);
    out.isGuide = in.isGuide;
    out.guideIds = in.guideIds;
    out.roots = in.roots;
    out.rootUVs = in.rootUVs;
    out.sourcePointCounts =
        in.sourcePointCounts.empty() ? in.pointCounts() : in.sourcePointCounts;

    std::vector<double> arc;
    for (size_t s = 0; s < n; ++s) {
        const uint32_t f = in.first(s), m = in.pointsOf(s);
        if (m == 0) throw ValueError("resample: strand " + std::to_string(s) + " has no points");
        arc.assign(m, 0.0);
        for (uint32_t i = 1; i < m; ++i)
            arc[i] = arc[i - 1] + distance(Vec3d(in.positions[f + i]), Vec3d(in.positions[f + i - 1]));
        const double total = arc[m - 1];
        Vec3f* dst = &out.positions[s * samples];
        float* wdst = hasWidths ? &out.widths[s * samples] : nullptr;
        if (total <= 0) {
            for (uint32_t j = 0; j < samples; ++j) {
                dst[j] = in.positions[f];
                if (wdst) wdst[j] = in.widths[f];
            }
            continue;
        }
        uint32_t seg = 1;  // current segment [seg-1, seg]
        for (uint32_t j = 0; j < samples; ++j) {
            if (j == samples - 1) {
                dst[j] = in.positions[f + m - 1];
                if (wdst) wdst[j] = in.widths[f + m - 1];
                break;
            }
            const double target = total * double(j) / double(samples - 1);
            while (seg < m - 1 && arc[seg] < target) ++seg;
            const double a = arc[seg - 1], b = arc[seg];
            const double t = b > a ? (target - a) / (b - a) : 0.0;
            const Vec3d p = Vec3d(in.positions[f + seg - 1]) * (1 - t) + Vec3d(in.positions[f + seg]) * t;
            dst[j] = Vec3f(p);
            if (wdst) wdst[j] = float(in.widths[f + seg - 1] * (1 - t) + in.widths[f + seg] * t);
        }
    }
    out.computeRestLengths();
    return out;
}

}  // namespace hairsr
