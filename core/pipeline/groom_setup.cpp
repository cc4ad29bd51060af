// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/pipeline/groom_setup.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/base/error.h"
#include "core/gi/guide_select.h"
#include "core/strand/resample.h"
#include "core/upres/grow.h"

namespace hairsr {

int headMeshCollider(const SceneDesc& scene) {
    for (size_t i = 0; i < scene.colliders.size(); ++i)
        if (scene.colliders[i].shape == ColliderShape::Mesh && scene.colliders[i].attach != ColliderAttach::Own)
            return int(i);
    return -1;
}

namespace {

std::vector<Vec3f> rootsOf(const StrandSet& s) {
    std::vector<Vec3f> r(s.strandCount());
    for (size_t i = 0; i < r.size(); ++i) r[i] = s.positions[s.first(i)];
    return r;
}

/// The automatic scalp radius: the largest root-to-head distance (roots may float above the
/// skin) plus 3% of the roots' spread, so every root finds faces.
double autoScalpRadius(const TriMesh& head, const std::vector<Vec3f>& roots) {
    Box3f rb;
    for (const Vec3f& r : roots) rb.extend(r);
    const double spread = length(Vec3d(rb.size()));
    // Distance of roots to the head's vertices is an upper bound of the distance to its faces;
    // use a sparse subset of roots to keep this cheap.
    double worst = 0;
    const size_t step = std::max<size_t>(1, roots.size() / 512);
    for (size_t i = 0; i < roots.size(); i += step) {
        double best = 1e300;
        for (const Vec3f& v : head.vertices) best = std::min(best, double(lengthSquared(v - roots[i])));
        worst = std::max(worst, std::sqrt(best));
    }
    return worst + 0.03 * spread;
}

}  // namespace

GroomSetup prepareGroom(const SceneDesc& scene, const StrandSet& groomIn, const TriMesh& scalpMesh,
                        const TriMesh* headMesh, bool buildUpres, Progress* progress) {
    const std::string where = scene.file.empty() ? std::string("scene") : scene.file.string();
    const UpresSettings& up = scene.upres;
    GroomSetup g;

    StrandSet groom = groomIn;
    uint32_t samples = 0;
    if (!groom.uniform(&samples) || samples < 2) {
        if (progress) progress->warn("the groom's strands differ in point count; resampled to 16 points (set groom.samples)");
        groom = resampleByArcLength(groom, 16);
    }

    // Scalp.
    TriMesh patch;
    if (!scalpMesh.triangles.empty()) {
        patch = scalpMesh;
        g.scalpSource = scene.scalp.path.filename().string();
    } else {
        if (!headMesh || headMesh->triangles.empty())
            throw ParameterizationError(where + ": the scene has no scalp mesh and no head mesh collider to find the scalp on; "
                                        "add \"scalp\": {\"mesh\": ...}");
        const std::vector<Vec3f> roots = rootsOf(groom);
        const double radius = up.scalpRadius > 0 ? up.scalpRadius : autoScalpRadius(*headMesh, roots);
        patch = Scalp::extractPatch(*headMesh, roots, radius);
        g.scalpSource = "faces of the head mesh within " + std::to_string(radius) + " units of the roots";
    }
    ScalpOptions so;
    so.method = up.parameterization;
    try {
        g.scalp = Scalp::build(patch, so);
    } catch (const ParameterizationError& e) {
        throw ParameterizationError(where + ": scalp (" + g.scalpSource + "): " + e.what());
    }
    g.scalpPatch = std::move(patch);
    if (g.scalp.quality().flippedTriangles > 0 && progress)
        progress->warn("the scalp parameterisation has " + std::to_string(g.scalp.quality().flippedTriangles) +
                       " flipped triangle(s); try \"upres\": {\"parameterization\": \"arap\"}");
    checkCancelled(progress);

    if (up.groomRole == GroomRole::Guides) {
        g.guides = groom;
        g.scalp.bindRoots(g.guides);
        g.guides.isGuide.assign(g.guides.strandCount(), 1);
        g.guides.guideIds.assign(g.guides.strandCount(), -1);
        g.dense = growFromGuides(g.scalp, g.guides, up.denseCount, up.seed);
        g.grown = true;
    } else {
        g.dense = groom;
        g.scalp.bindRoots(g.dense);
        g.guideIndices = selectGuides(g.dense.rootUVs, up.guideRatio, up.guideSelection, up.seed);
        g.guides = extractGuides(g.dense, g.guideIndices);
    }
    if (g.dense.restLengths.empty()) g.dense.computeRestLengths();
    if (g.guides.restLengths.empty()) g.guides.computeRestLengths();
    checkCancelled(progress);

    if (buildUpres) {
        UpresOptions uo;
        std::tie(uo.lr, uo.hr) = adaptGrids(g.dense.rootUVs, up.lrSize, up.hrSize, up.grid);
        uo.fieldMode = up.field;
        g.upres = std::make_unique<Upres>(g.scalp, g.guides, g.dense, uo, progress);
    }
    return g;
}

ScalpReport reportScalp(const GroomSetup& setup) {
    ScalpReport r;
    r.triangles = setup.scalpPatch.triangleCount();
    r.area = setup.scalp.area();
    const StrandSet& fromFile = setup.grown ? setup.guides : setup.dense;
    r.roots = fromFile.strandCount();
    for (size_t s = 0; s < r.roots && s < fromFile.roots.size(); ++s) {
        const RootBinding& b = fromFile.roots[s];
        if (!b.bound() || fromFile.pointsOf(s) == 0) continue;
        ++r.rootsBound;
        const double d = distance(Vec3d(fromFile.positions[fromFile.first(s)]), setup.scalp.positionOf(b));
        if (d > r.farthestRoot) {
            r.farthestRoot = d;
            r.farthestStrand = s;
        }
    }
    return r;
}

}  // namespace hairsr
