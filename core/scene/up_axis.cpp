// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/scene/up_axis.h"

#include <cmath>
#include <cstdio>

namespace hairsr {

namespace {
UpAxis signedAxis(int axis, double sign) {
    static const UpAxis pos[3] = {UpAxis::PosX, UpAxis::PosY, UpAxis::PosZ};
    static const UpAxis neg[3] = {UpAxis::NegX, UpAxis::NegY, UpAxis::NegZ};
    return sign >= 0 ? pos[axis] : neg[axis];
}
UpAxis opposite(UpAxis a) {
    switch (a) {
    case UpAxis::PosX: return UpAxis::NegX;
    case UpAxis::NegX: return UpAxis::PosX;
    case UpAxis::PosY: return UpAxis::NegY;
    case UpAxis::NegY: return UpAxis::PosY;
    case UpAxis::PosZ: return UpAxis::NegZ;
    case UpAxis::NegZ: return UpAxis::PosZ;
    }
    return a;
}
}  // namespace

std::optional<GroomDirection> groomDirection(const StrandSet& groom) {
    Vec3d sum;
    size_t counted = 0;
    for (size_t s = 0; s < groom.strandCount(); ++s) {
        if (groom.pointsOf(s) < 2) continue;
        const Vec3d d = Vec3d(groom.positions[groom.offsets[s + 1] - 1]) - Vec3d(groom.positions[groom.offsets[s]]);
        const double L = length(d);
        if (!(L > 0) || !std::isfinite(L)) continue;
        sum += d * (1.0 / L);
        ++counted;
    }
    if (!counted) return std::nullopt;
    GroomDirection g;
    g.mean = sum * (1.0 / double(counted));
    const double c[3] = {g.mean.x, g.mean.y, g.mean.z};
    int best = 0;
    for (int k = 1; k < 3; ++k)
        if (std::fabs(c[k]) > std::fabs(c[best])) best = k;
    g.axis = signedAxis(best, c[best]);
    return g;
}

std::string upAxisWarning(const StrandSet& groom, UpAxis up, double minStrength) {
    const std::optional<GroomDirection> g = groomDirection(groom);
    if (!g || length(g->mean) < minStrength) return "";
    if (g->axis == up || g->axis == opposite(up)) return "";
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "the groom's strands run mostly along %s (mean root-to-tip direction %.2f, %.2f, %.2f), not along "
                  "the scene's up axis %s: gravity pulls along -up, so the hair may fall sideways; if the groom "
                  "hangs down in its own tool, set \"up_axis\": \"%s\"",
                  enumName(kUpAxisNames, g->axis), g->mean.x, g->mean.y, g->mean.z, enumName(kUpAxisNames, up),
                  enumName(kUpAxisNames, opposite(g->axis)));
    return buf;
}

}  // namespace hairsr
