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
    Box3d bounds;
    for (int s : samples) {
        strands.push_back(reader.frame(s));
        const int frame = reader.info().firstFrame + s;
        std::vector<TriMesh> posedMeshes;
        for (size_t c = 0; c < desc.colliders.size(); ++c)
            if (desc.colliders[c].attach == ColliderAttach::Deforming)
                posedMeshes.push_back(readColliderFrame(desc, c, frame));  // that frame's mesh, world
            else if (desc.colliders[c].shape == ColliderShape::Mesh && c < scene.colliderMeshes.size())
                posedMeshes.push_back(posed(scene.colliderMeshes[c], desc.colliderTransform(desc.colliders[c], frame)));
        std::vector<const TriMesh*> ptrs;
        for (const TriMesh& m : posedMeshes) ptrs.push_back(&m);
        bounds.extend(previewBounds(strands.back(), {}));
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
