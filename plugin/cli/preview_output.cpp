// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/preview_output.h"

#include <algorithm>

#include "core/base/error.h"
#include "core/render/strand_preview.h"
#include "io/alembic/curve_cache.h"
#include "io/image/png.h"
#include "io/scene/scene_data.h"

namespace hairsr::cli {

namespace {
TriMesh posed(const TriMesh& m, const RigidTransform& t) {
    TriMesh out = m;
    for (Vec3f& v : out.vertices) v = Vec3f(t.apply(Vec3d(v)));
    return out;
}

// A capsule as a closed mesh: an icosphere of its radius whose vertices on the b side of the
// middle plane move to b and the others to a (the band between is its cylinder).
TriMesh capsuleMesh(const Vec3d& a, const Vec3d& b, double radius, int levels) {
    TriMesh m = icosphereMesh(Vec3d(0, 0, 0), radius, levels);
    const Vec3d axis = b - a;
    for (Vec3f& v : m.vertices) v = Vec3f(Vec3d(v) + (dot(Vec3d(v), axis) >= 0 ? b : a));
    m.name = "capsule";
    return m;
}

// The collider `c` at rest as a mesh to draw: the mesh itself, or a tessellated sphere or
// capsule (shaded like a mesh); empty when there is nothing to draw.
TriMesh colliderShape(const ColliderDesc& c, size_t index, const SceneData& scene) {
    switch (c.shape) {
        case ColliderShape::Mesh:
            return index < scene.colliderMeshes.size() ? scene.colliderMeshes[index] : TriMesh{};
        case ColliderShape::Sphere:
            return c.radius > 0 ? icosphereMesh(c.center, c.radius, 3) : TriMesh{};
        case ColliderShape::Capsule:
            return c.radius > 0 ? capsuleMesh(c.a, c.b, c.radius, 3) : TriMesh{};
    }
    return {};
}
}  // namespace

void writePreview(const std::filesystem::path& cache, const std::filesystem::path& png, const SceneData& scene,
                  int firstFrame, int lastFrame) {
    CurveCacheReader reader(cache);
    const int frames = reader.info().frames;
    if (frames < 1) throw ValueError(cache.string() + ": no frames to preview");
    const int panels = std::min(4, frames);
    std::vector<int> samples;
    for (int i = 0; i < panels; ++i)
        samples.push_back(panels == 1 ? 0 : int(std::lround(double(i) * (frames - 1) / (panels - 1))));

    // Frame the union of every shown frame so that the panels line up.
    const SceneDesc& desc = scene.desc;
    std::vector<StrandSet> strands;
    std::vector<std::vector<TriMesh>> meshes;
    std::vector<TriMesh> rest;  // every collider at rest, [colliders]
    for (size_t c = 0; c < desc.colliders.size(); ++c) rest.push_back(colliderShape(desc.colliders[c], c, scene));
    Box3d bounds;  // hair and colliders together, so that the head is in the picture
    for (int s : samples) {
        strands.push_back(reader.frame(s));
        const int frame = reader.info().firstFrame + s;
        std::vector<TriMesh> posedMeshes;
        for (size_t c = 0; c < desc.colliders.size(); ++c)
            if (desc.colliders[c].attach == ColliderAttach::Deforming)
                posedMeshes.push_back(readColliderFrame(desc, c, frame));  // that frame's mesh, world
            else if (!rest[c].vertices.empty())
                posedMeshes.push_back(posed(rest[c], desc.colliderTransform(desc.colliders[c], frame)));
        std::vector<const TriMesh*> ptrs;
        for (const TriMesh& m : posedMeshes) ptrs.push_back(&m);
        bounds.extend(previewBounds(strands.back(), ptrs));
        meshes.push_back(std::move(posedMeshes));
    }
    std::vector<Image8> images;
    for (size_t i = 0; i < samples.size(); ++i) {
        StrandPreviewOptions o;
        o.width = 360;
        o.height = 420;
        o.textScale = 2;
        o.fitBounds = bounds;
        o.camera.up = desc.up();  // the front view of the scene's up axis
        o.maxStrands = 60000;
        o.caption = "frame " + std::to_string(reader.info().firstFrame + samples[i]);
        std::vector<const TriMesh*> ptrs;
        for (const TriMesh& m : meshes[i]) ptrs.push_back(&m);
        images.push_back(renderStrands(strands[i], ptrs, o));
    }
    (void)firstFrame;
    (void)lastFrame;
    writePng(png, contactSheet(images, int(images.size())));
}

}  // namespace hairsr::cli
