// SPDX-License-Identifier: GPL-3.0-or-later
// At rest (no head motion, the first frame) every method gives back the rest groom within
// 0.1 mm, whatever the scene's units (metres, centimetres, millimetres) and up axis: the same
// procedural head and groom written in each unit and turned so that the scene's up axis is the
// groom's up, baked from its scene file by every method through the job layer.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/learn/procedural.h"
#include "core/pipeline/groom_setup.h"
#include "core/scene/scene.h"
#include "io/curves/curve_formats.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_data.h"
#include "io/scene/scene_file.h"
#include "job/bake_job.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {

/// A proper rotation taking +Y to `up` (x, y, z columns: a, up, a x up).
struct Turn {
    Vec3d ex, ey, ez;
    Vec3d operator()(const Vec3d& p) const { return ex * p.x + ey * p.y + ez * p.z; }
};

Turn turnTo(UpAxis axis) {
    const Vec3d u = upVector(axis);
    const Vec3d a = std::fabs(u.x) > 0.5 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
    return {a, u, cross(a, u)};
}

/// The procedural scene in `metresPerUnit` units with its +Y turned to `up`, written to `dir`.
SceneDesc writeRestScene(double metresPerUnit, UpAxis up, const fs::path& dir) {
    ProceduralOptions o;
    o.denseStrands = 400;
    o.samples = 8;
    o.frames = 2;
    ProceduralScene ps = buildScene(sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, 0, 1, o));
    const Turn t = turnTo(up);
    const double k = 1.0 / metresPerUnit;
    auto map = [&](const Vec3d& p) { return t(p) * k; };
    for (Vec3f& p : ps.groom.positions) p = Vec3f(map(Vec3d(p)));
    ps.groom.computeRestLengths();
    for (Vec3f& p : ps.scalp.vertices) p = Vec3f(map(Vec3d(p)));
    for (TriMesh& m : ps.colliderMeshes)
        for (Vec3f& p : m.vertices) p = Vec3f(map(Vec3d(p)));

    SceneDesc d = ps.desc;
    d.metresPerUnit = metresPerUnit;
    d.upAxis = up;
    d.sim.gravity = defaultGravity(up);
    d.headMotion = RigidMotion();
    d.frameStart = d.frameEnd = 1;
    fs::create_directories(dir);
    writeObjMesh(dir / "scalp.obj", ps.scalp);
    writeCurves(dir / "groom.hair", ps.groom, CurveFormat::CyHair);
    d.scalp.path = dir / "scalp.obj";
    d.groom.path = dir / "groom.hair";
    d.groom.format = "hair";
    for (size_t i = 0; i < d.colliders.size(); ++i) {
        ColliderDesc& c = d.colliders[i];
        c.center = map(c.center);
        c.a = map(c.a);
        c.b = map(c.b);
        c.radius *= k;
        if (c.shape == ColliderShape::Mesh) {
            c.mesh.path = dir / (c.name + ".obj");
            writeObjMesh(c.mesh.path, ps.colliderMeshes.at(i));
        }
    }
    d.output = dir / "out.abc";
    d.file = dir / "scene.json";
    saveScene(d, d.file);
    return loadScene(d.file);
}

struct LastFrame : FrameSink {
    std::map<int, std::vector<Vec3f>> frames;
    void begin(const BakeLayout&) override {}
    void write(int f, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) override { frames[f] = p; }
    void finish() override {}
};

/// Bakes frame 1 of `scene` by every method; expects each within 0.1 mm of the rest groom.
void expectEveryMethodAtRest(double metresPerUnit, UpAxis up) {
    const std::string name = std::string(enumName(kUpAxisNames, up)) + "_" + std::to_string(metresPerUnit);
    const fs::path dir = fs::temp_directory_path() /
                         ("hairsr_test_rest_" + std::to_string(::getpid()) + "_" + std::to_string(int(up)) + "_" +
                          std::to_string(int(std::lround(1 / metresPerUnit))));
    fs::remove_all(dir);
    const SceneDesc scene = writeRestScene(metresPerUnit, up, dir);
    EXPECT_EQ(scene.upAxis, up);
    const double tol = 1e-4 / metresPerUnit;  // 0.1 mm in scene units
    for (const auto& m : kMethodNames) {
        BakeOptions o;
        o.method = m.value;
        o.threads = 2;
        BakeJob job(scene, planBake(scene, o));
        LastFrame sink;
        job.run(sink);
        ASSERT_EQ(sink.frames.count(1), 1u) << name << " " << m.name;
        const std::vector<Vec3f>& p = sink.frames.at(1);
        // The rest groom as the method's strands hold it: the dense set (resampled, in file
        // order) for guide methods, the loaded groom for the full simulation.
        const std::vector<Vec3f>& rest = job.groom() ? job.groom()->dense.positions : job.data().groom.positions;
        ASSERT_EQ(p.size(), rest.size()) << name << " " << m.name;
        double worst = 0;
        size_t moved = 0;
        for (size_t i = 0; i < p.size(); ++i) {
            const double e = distance(Vec3d(p[i]), Vec3d(rest[i]));
            worst = std::max(worst, e);
            moved += e > tol;
        }
        EXPECT_LE(worst, tol) << name << " " << m.name << ": " << moved << " of " << p.size()
                              << " samples moved, the farthest by " << worst * metresPerUnit * 1e3 << " mm";
    }
    fs::remove_all(dir);
}

}  // namespace

// Every unit and every up axis, each unit with two axes.
TEST(RestPose, MetresUpY) { expectEveryMethodAtRest(1.0, UpAxis::PosY); }
TEST(RestPose, CentimetresUpZ) { expectEveryMethodAtRest(0.01, UpAxis::PosZ); }
TEST(RestPose, MillimetresUpX) { expectEveryMethodAtRest(0.001, UpAxis::PosX); }
TEST(RestPose, MetresUpMinusX) { expectEveryMethodAtRest(1.0, UpAxis::NegX); }
TEST(RestPose, CentimetresUpMinusY) { expectEveryMethodAtRest(0.01, UpAxis::NegY); }
TEST(RestPose, MillimetresUpMinusZ) { expectEveryMethodAtRest(0.001, UpAxis::NegZ); }
