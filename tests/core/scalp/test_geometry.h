// SPDX-License-Identifier: GPL-3.0-or-later
// Test geometry built in code: spherical caps (the scalp), full spheres (a head), straight
// grooms grown along the normals, an analytic sphere signed distance.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "core/base/tri_mesh.h"
#include "core/strand/strand_set.h"

namespace hairsr::testgeo {

/// A UV-sphere cap about +z: pole vertex, `rings` rings of `segments` vertices down to polar
/// angle `maxAngle` (pi/2 = hemisphere, pi = full sphere with a south pole). Outward winding.
inline TriMesh sphereCap(double radius, int rings, int segments, double maxAngle,
                         const Vec3d& centre = {0, 0, 0}) {
    TriMesh m;
    m.name = "cap";
    const bool closed = maxAngle >= M_PI - 1e-12;
    m.vertices.push_back(Vec3f(centre + Vec3d(0, 0, radius)));
    const int ringCount = closed ? rings - 1 : rings;
    for (int r = 1; r <= ringCount; ++r) {
        double th = maxAngle * r / rings;
        for (int s = 0; s < segments; ++s) {
            double ph = 2 * M_PI * s / segments;
            m.vertices.push_back(Vec3f(centre + Vec3d(radius * std::sin(th) * std::cos(ph),
                                                      radius * std::sin(th) * std::sin(ph),
                                                      radius * std::cos(th))));
        }
    }
    auto id = [&](int r, int s) { return int32_t(1 + (r - 1) * segments + ((s % segments) + segments) % segments); };
    for (int s = 0; s < segments; ++s) m.triangles.push_back({0, id(1, s), id(1, s + 1)});
    for (int r = 1; r < ringCount; ++r)
        for (int s = 0; s < segments; ++s) {
            m.triangles.push_back({id(r, s), id(r + 1, s), id(r + 1, s + 1)});
            m.triangles.push_back({id(r, s), id(r + 1, s + 1), id(r, s + 1)});
        }
    if (closed) {
        int32_t south = int32_t(m.vertices.size());
        m.vertices.push_back(Vec3f(centre + Vec3d(0, 0, -radius)));
        for (int s = 0; s < segments; ++s) m.triangles.push_back({id(ringCount, s), south, id(ringCount, s + 1)});
    }
    return m;
}

/// Straight strands of `samples` points and `length` along the outward normal of a sphere
/// (centre, radius), roots at random directions within polar angle `maxAngle` of +z.
inline StrandSet radialGroom(size_t count, uint32_t samples, double length, double radius, double maxAngle,
                             uint64_t seed, const Vec3d& centre = {0, 0, 0}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    StrandSet s;
    std::vector<Vec3f> pts(samples);
    const double zmin = std::cos(maxAngle);
    for (size_t i = 0; i < count; ++i) {
        double z = zmin + (1 - zmin) * U(rng), ph = 2 * M_PI * U(rng), r = std::sqrt(std::max(0.0, 1 - z * z));
        Vec3d n(r * std::cos(ph), r * std::sin(ph), z);
        for (uint32_t j = 0; j < samples; ++j)
            pts[j] = Vec3f(centre + n * (radius + length * j / (samples - 1)));
        s.addStrand(pts.data(), samples);
    }
    s.computeRestLengths();
    return s;
}

/// Signed distance of a sphere, negative inside, with its outward gradient.
struct SphereSdf {
    Vec3d centre;
    double radius = 1;
    double operator()(const Vec3d& p, Vec3d* normal) const {
        Vec3d d = p - centre;
        double l = length(d);
        if (normal) *normal = normalizedOr(d, Vec3d(0, 0, 1));
        return l - radius;
    }
};

}  // namespace hairsr::testgeo
