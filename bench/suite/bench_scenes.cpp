// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench/suite/bench_scenes.h"

#include <system_error>

#include "core/base/error.h"
#include "core/learn/procedural.h"
#include "io/curves/curve_formats.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_file.h"

namespace hairsr {

namespace fs = std::filesystem;

void BenchSceneSpec::validate() const {
    auto bad = [&](const std::string& field, const std::string& what) { throw ValueError("bench scene: " + field + " " + what); };
    if (strands < 16 || strands > 10000000) bad("strands", "must be in [16, 1e7]");
    if (samples < 4 || samples > 256) bad("samples", "must be in [4, 256] points per strand");
    if (guides < 4 || guides > strands) bad("guides", "must be in [4, strands]");
    if (frames < 3 || frames > 100000) bad("frames", "must be >= 3 (the jitter needs three frames)");
    if (lrSize < 2 || hrSize < lrSize) bad("lr_size/hr_size", "must be >= 2 and hr >= lr texels");
}

BenchScene writeBenchScene(const BenchSceneSpec& spec, int index, const fs::path& dir) {
    spec.validate();
    ProceduralOptions o;
    o.denseStrands = spec.strands;
    o.samples = spec.samples;
    o.frames = spec.frames;
    o.lrSize = spec.lrSize;
    o.hrSize = spec.hrSize;
    ProceduralScene ps = buildScene(sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, index, 1, o));
    BenchScene sc;
    sc.spec = spec;
    sc.name = ps.spec.name;
    sc.desc = ps.desc;
    sc.groom = ps.groom;
    sc.desc.upres.guideRatio = double(spec.guides) / spec.strands;

    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir.string() + ": cannot create the bench scene folder: " + ec.message());
    const fs::path abs = fs::absolute(dir);
    writeObjMesh(abs / "scalp.obj", ps.scalp);
    writeCurves(abs / "groom.hair", sc.groom, CurveFormat::CyHair);
    for (size_t i = 0; i < sc.desc.colliders.size(); ++i) {
        ColliderDesc& c = sc.desc.colliders[i];
        if (c.shape != ColliderShape::Mesh) continue;
        const fs::path mesh = abs / (c.name + ".obj");
        writeObjMesh(mesh, ps.colliderMeshes.at(i));
        c.mesh.path = mesh;
    }
    sc.desc.scalp.path = abs / "scalp.obj";
    sc.desc.groom.path = abs / "groom.hair";
    sc.desc.groom.format = "hair";
    sc.desc.output = abs / "out.abc";
    sc.file = abs / "scene.json";
    sc.desc.file = sc.file;
    saveScene(sc.desc, sc.file);
    return sc;
}

fs::path writeSceneVariant(const BenchScene& scene, int substeps, int iterations, const fs::path& file) {
    SceneDesc d = scene.desc;
    d.sim.substeps = substeps;
    d.sim.iterations = iterations;
    d.file = file;
    saveScene(d, file);
    return file;
}

fs::path writeGuideVariant(const BenchScene& scene, int guideSubsteps, const fs::path& file) {
    SceneDesc d = scene.desc;
    d.guideSubsteps = guideSubsteps;
    d.file = file;
    saveScene(d, file);
    return file;
}

}  // namespace hairsr
