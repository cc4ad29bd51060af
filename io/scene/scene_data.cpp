// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/scene/scene_data.h"

#include <cstdio>
#include <filesystem>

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

std::filesystem::path sequenceFramePath(const std::filesystem::path& pattern, int frame) {
    const std::string name = pattern.filename().string();
    const size_t a = name.find('#');
    if (a == std::string::npos) return pattern;
    size_t b = name.find_first_not_of('#', a);
    if (b == std::string::npos) b = name.size();
    char num[32];
    std::snprintf(num, sizeof num, "%0*d", int(b - a), frame);
    return pattern.parent_path() / (name.substr(0, a) + num + name.substr(b));
}

TriMesh readColliderFrame(const SceneDesc& desc, size_t index, int frame) {
    if (index >= desc.colliders.size())
        throw ValueError("collider " + std::to_string(index) + ": no such collider");
    const ColliderDesc& c = desc.colliders[index];
    if (c.sequence.empty())
        throw ValueError("colliders[" + std::to_string(index) + "]: has no mesh sequence");
    const std::filesystem::path file = sequenceFramePath(c.sequence, frame);
    TriMesh m = readMesh(file, c.mesh.object);
    scaleMesh(m, c.mesh.unitScale);
    m.validate(file.string());
    if (m.name.empty()) m.name = c.name;
    return m;
}

void checkColliderSequences(const SceneDesc& desc, int first, int last) {
    std::string message;
    for (size_t i = 0; i < desc.colliders.size(); ++i) {
        const ColliderDesc& c = desc.colliders[i];
        if (c.attach != ColliderAttach::Deforming) continue;
        std::vector<int> missing;
        for (int f = first; f <= last; ++f)
            if (!std::filesystem::exists(sequenceFramePath(c.sequence, f))) missing.push_back(f);
        if (missing.empty()) continue;
        std::string list;
        for (size_t k = 0; k < missing.size() && k < 5; ++k)
            list += (k ? ", " : "") + sequenceFramePath(c.sequence, missing[k]).string();
        if (missing.size() > 5) list += ", ...";
        if (!message.empty()) message += "; ";
        message += "colliders[" + std::to_string(i) + "].sequence (" + c.sequence.string() + "): " +
                   std::to_string(missing.size()) + " of frames " + std::to_string(first) + "-" +
                   std::to_string(last) + " missing: " + list;
    }
    if (!message.empty()) throw IoError(message);
}

}  // namespace hairsr
