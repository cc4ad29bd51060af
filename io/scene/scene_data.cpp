// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/scene/scene_data.h"

#include "core/base/error.h"
#include "core/scene/up_axis.h"
#include "core/strand/resample.h"
#include "io/curves/curve_formats.h"
#include "io/mesh/mesh_import.h"

namespace hairsr {

namespace {

/// File units -> scene units.
void scaleMesh(TriMesh& m, double unitScale) {
    if (unitScale == 1.0) return;
    for (Vec3f& v : m.vertices) v = Vec3f(Vec3d(v) * unitScale);
}

}  // namespace

SceneData loadSceneData(const SceneDesc& desc, Progress* progress) {
    SceneData d;
    d.desc = desc;
    reportProgress(progress, "load", 0, 2 + int64_t(desc.colliders.size()));
    d.groom = readCurves(desc.groom.path, parseCurveFormat(desc.groom.format), desc.groom.unitScale);
    if (d.groom.strandCount() == 0)
        throw ValueError(desc.groom.path.string() + ": the groom has no strands");
    for (size_t s = 0; s < d.groom.strandCount(); ++s)
        if (d.groom.pointsOf(s) < 2)
            throw ValueError(desc.groom.path.string() + ": strand " + std::to_string(s) + " has " +
                             std::to_string(d.groom.pointsOf(s)) + " point(s); a strand needs at least 2");
    if (desc.samples) d.groom = resampleByArcLength(d.groom, desc.samples);
    d.groom.validate(desc.groom.path.string());
    if (d.groom.restLengths.empty()) d.groom.computeRestLengths();
    if (progress) {
        const std::string w = upAxisWarning(d.groom, desc.upAxis);
        if (!w.empty()) progress->warn(desc.groom.path.filename().string() + ": " + w);
    }
    reportProgress(progress, "load", 1, 2 + int64_t(desc.colliders.size()));
    checkCancelled(progress);
    if (!desc.scalp.empty()) {
        d.scalp = readMesh(desc.scalp.path, desc.scalp.object);
        scaleMesh(d.scalp, desc.scalp.unitScale);
        d.scalp.validate(desc.scalp.path.string());
    }
    reportProgress(progress, "load", 2, 2 + int64_t(desc.colliders.size()));
    d.colliderMeshes.resize(desc.colliders.size());
    for (size_t i = 0; i < desc.colliders.size(); ++i) {
        checkCancelled(progress);
        const ColliderDesc& c = desc.colliders[i];
        if (c.shape == ColliderShape::Mesh) {
            d.colliderMeshes[i] = readMesh(c.mesh.path, c.mesh.object);
            scaleMesh(d.colliderMeshes[i], c.mesh.unitScale);
            d.colliderMeshes[i].validate(c.mesh.path.string());
        }
        reportProgress(progress, "load", 3 + int64_t(i), 2 + int64_t(desc.colliders.size()));
    }
    return d;
}

}  // namespace hairsr
