// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/upres/grow.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/gi/bound_strands.h"
#include "core/gi/guide_field.h"

namespace hairsr {

namespace {
double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * (1.0 / 9007199254740992.0); }
}  // namespace

StrandSet growFromGuides(const Scalp& scalp, const StrandSet& guidesRest, size_t count, uint64_t seed) {
    if (count == 0) throw ValueError("grow: the dense strand count must be >= 1");
    BoundStrands g = BoundStrands::make(scalp, guidesRest, "grow guides");
    GuideTriangulation tri(g.uvs);
    const uint32_t P = g.samples;
    // Guide shapes in their rest root frames, relative to their first point.
    std::vector<Vec3d> local(g.count() * P);
    for (size_t s = 0; s < g.count(); ++s)
        for (uint32_t j = 0; j < P; ++j)
            local[s * P + j] = g.frames[s].vectorToLocal(Vec3d(g.strand(s)[j]) - Vec3d(g.strand(s)[0]));
    const auto& T = scalp.mesh().triangles;
    const auto& V = scalp.mesh().vertices;
    std::vector<double> cdf(T.size());
    double acc = 0;
    for (size_t t = 0; t < T.size(); ++t) {
        Vec3d a(V[T[t][0]]), b(V[T[t][1]]), c(V[T[t][2]]);
        acc += 0.5 * length(cross(b - a, c - a));
        cdf[t] = acc;
    }
    if (!(acc > 0)) throw ValueError("grow: the scalp has zero area");
    std::mt19937_64 rng(seed);
    StrandSet out;
    out.positions.reserve(count * P);
    out.roots.resize(count);
    out.rootUVs.resize(count);
    out.guideIds.assign(count, -1);
    out.isGuide.assign(count, 0);
    std::vector<Vec3f> pts(P);
    for (size_t s = 0; s < count; ++s) {
        double r = uniform01(rng) * acc;
        size_t t = std::min(size_t(std::lower_bound(cdf.begin(), cdf.end(), r) - cdf.begin()), T.size() - 1);
        double r1 = std::sqrt(uniform01(rng)), r2 = uniform01(rng);
        RootBinding b;
        b.triangle = int32_t(t);
        b.bary[0] = float(1 - r1); b.bary[1] = float(r1 * (1 - r2)); b.bary[2] = float(r1 * r2);
        Frame f = scalp.frameOf(b);
        Vec2f uv = scalp.uvOf(b);
        Stencil st = tri.stencil(uv);
        int best = 0;
        for (int k = 1; k < st.count; ++k) if (st.weight[k] > st.weight[best]) best = k;
        for (uint32_t j = 0; j < P; ++j) {
            Vec3d l(0, 0, 0);
            for (int k = 0; k < st.count; ++k) l += local[size_t(st.index[k]) * P + j] * double(st.weight[k]);
            pts[j] = Vec3f(f.origin + f.vectorToWorld(l));
        }
        out.addStrand(pts.data(), P);
        out.roots[s] = b;
        out.rootUVs[s] = uv;
        out.guideIds[s] = st.index[best];
    }
    out.computeRestLengths();
    return out;
}

StrandSet growFollowHairs(const StrandSet& guidesRest, uint32_t perGuide, double radius, uint64_t seed,
                          const Scalp* scalp) {
    guidesRest.validate("follow hairs: guides");
    if (!(radius >= 0 && std::isfinite(radius)))
        throw ValueError("follow hairs: radius must be >= 0 scene units, got " + std::to_string(radius));
    std::mt19937_64 rng(seed);
    StrandSet out;
    for (size_t g = 0; g < guidesRest.strandCount(); ++g) {
        const uint32_t n = guidesRest.pointsOf(g);
        if (n < 2) throw ValueError("follow hairs: guide " + std::to_string(g) + " has fewer than 2 points");
        const Vec3f* p = guidesRest.positions.data() + guidesRest.first(g);
        Vec3d dir = normalizedOr(Vec3d(p[1]) - Vec3d(p[0]), Vec3d(0, 0, 1));
        Vec3d axis = std::fabs(dir.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
        Vec3d t = normalizedOr(cross(dir, axis), Vec3d(1, 0, 0)), b = cross(dir, t);
        std::vector<Vec3f> pts(n);
        for (uint32_t k = 0; k < perGuide; ++k) {
            double rr = radius * std::sqrt(uniform01(rng)), phi = 2 * M_PI * uniform01(rng);
            Vec3d offset = t * (rr * std::cos(phi)) + b * (rr * std::sin(phi));
            for (uint32_t j = 0; j < n; ++j) pts[j] = Vec3f(Vec3d(p[j]) + offset);
            out.addStrand(pts.data(), n);
            out.guideIds.push_back(int32_t(g));
            out.isGuide.push_back(0);
        }
    }
    out.computeRestLengths();
    if (scalp && out.strandCount() > 0) scalp->bindRoots(out);
    return out;
}

}  // namespace hairsr
