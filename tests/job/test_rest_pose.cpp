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
#include <vector>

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

    SceneDesc d = ps.desc;
    // The head as a sphere inside its ellipsoid (an analytic collider: no level set to build,
    // which would cost seconds per bake); the groom's roots lie on the ellipsoid, outside it.
    ColliderDesc& head = d.colliders.at(0);
    head.shape = ColliderShape::Sphere;
    head.center = Vec3d(0, kHeadCentreY, 0);
    head.radius = 0.97 * std::min({ps.spec.groom.headRadii.x, ps.spec.groom.headRadii.y, ps.spec.groom.headRadii.z});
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
        EXPECT_NE(c.shape, ColliderShape::Mesh) << c.name;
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

/// Methods whose dense strand is its own rest shape plus the guides' motion: at rest they give
/// back the rest groom. follow (a guide's shape moved to the root), paper and paper-tri (the
/// guides' positions interpolated: the seed paper's position image) place other shapes by
/// definition; they must give the same strands in every unit and up axis (within 0.1 mm or 2% of
/// how far they are from the rest groom: their collision push-out converges a little differently).
bool restExact(Method m) { return m != Method::Follow && m != Method::Paper && m != Method::PaperTri; }

struct RestBake {
    std::vector<Vec3f> rest, frame1;  ///< scene units
};

/// Frame 1 of `scene` by `method`, with the rest groom as the method's strands hold it (the
/// dense set, resampled, in file order; the loaded groom for the full simulation).
RestBake bakeFrame1(const SceneDesc& scene, Method method) {
    BakeOptions o;
    o.method = method;
    o.threads = 2;
    BakeJob job(scene, planBake(scene, o));
    LastFrame sink;
    job.run(sink);
    RestBake b;
    b.rest = job.groom() ? job.groom()->dense.positions : job.data().groom.positions;
    b.frame1 = sink.frames.at(1);
    return b;
}

/// Every method at rest in `metresPerUnit` units with `up` up: the rest-exact methods within
/// 0.1 mm of the rest groom, every method within 0.1 mm of `reference` (the same method in
/// metres, +Y up) carried into this scene's units and axes.
void expectEveryMethodAtRest(double metresPerUnit, UpAxis up, const std::vector<Method>& methods,
                             const std::map<Method, RestBake>* reference, std::map<Method, RestBake>* out) {
    const std::string name = std::string(enumName(kUpAxisNames, up)) + " up, " + std::to_string(metresPerUnit) + " m/unit";
    const fs::path dir = fs::temp_directory_path() /
                         ("hairsr_test_rest_" + std::to_string(::getpid()) + "_" + std::to_string(int(up)) + "_" +
                          std::to_string(int(std::lround(1 / metresPerUnit))));
    fs::remove_all(dir);
    const SceneDesc scene = writeRestScene(metresPerUnit, up, dir);
    EXPECT_EQ(scene.upAxis, up);
    const double tol = 1e-4 / metresPerUnit;  // 0.1 mm in scene units
    const Turn t = turnTo(up);
    for (const Method method : methods) {
        const EnumName<Method> m{method, methodName(method), ""};
        const RestBake b = bakeFrame1(scene, m.value);
        ASSERT_EQ(b.frame1.size(), b.rest.size()) << name << " " << m.name;
        double worst = 0, worstRef = 0;
        size_t moved = 0;
        for (size_t i = 0; i < b.frame1.size(); ++i) {
            const double e = distance(Vec3d(b.frame1[i]), Vec3d(b.rest[i]));
            worst = std::max(worst, e);
            moved += e > tol;
        }
        if (restExact(m.value))
            EXPECT_LE(worst, tol) << name << " " << m.name << ": " << moved << " of " << b.frame1.size()
                                  << " samples moved, the farthest by " << worst * metresPerUnit * 1e3 << " mm";
        if (reference) {
            const RestBake& r = reference->at(m.value);
            ASSERT_EQ(r.frame1.size(), b.frame1.size()) << name << " " << m.name;
            double refRest = 0;  // how far the reference is from its rest groom, its units (m)
            for (size_t i = 0; i < b.frame1.size(); ++i) {
                worstRef = std::max(worstRef, distance(Vec3d(b.frame1[i]), t(Vec3d(r.frame1[i])) / metresPerUnit));
                refRest = std::max(refRest, distance(Vec3d(r.frame1[i]), Vec3d(r.rest[i])));
            }
            EXPECT_LE(worstRef, std::max(tol, 0.02 * refRest / metresPerUnit)) << name << " " << m.name << ": differs from the same bake in metres, +Y up, by "
                                     << worstRef * metresPerUnit * 1e3 << " mm";
        }
        std::printf("%-22s %-10s at rest: farthest sample %.4f mm from the rest groom, %.4f mm from metres +Y\n",
                    name.c_str(), m.name, worst * metresPerUnit * 1e3, worstRef * metresPerUnit * 1e3);
        if (out) (*out)[m.value] = b;
    }
    fs::remove_all(dir);
}

}  // namespace

const std::pair<double, UpAxis> kVariants[] = {{0.01, UpAxis::PosZ},  {0.001, UpAxis::PosX}, {1.0, UpAxis::NegX},
                                               {0.01, UpAxis::NegY}, {0.001, UpAxis::NegZ}, {0.001, UpAxis::PosY}};

// Metres with +Y up, then every up axis, each with another unit, against it.
TEST(RestPose, EveryMethodInEveryUnitAndUpAxis) {
    std::vector<Method> methods;
    for (const auto& m : kMethodNames)
        if (m.value != Method::Sr) methods.push_back(m.value);
    std::map<Method, RestBake> reference;
    expectEveryMethodAtRest(1.0, UpAxis::PosY, methods, nullptr, &reference);
    ASSERT_EQ(reference.size(), methods.size());
    for (const auto& [unit, up] : kVariants) expectEveryMethodAtRest(unit, up, methods, &reference, nullptr);
}

// sr with the shipped model (the per-strand decoder: with no guide motion every dense strand
// keeps its rest shape exactly, core/sr/sr_strand_features.h), the same checks.
TEST(RestPose, SrInEveryUnitAndUpAxis) {
    std::map<Method, RestBake> reference;
    expectEveryMethodAtRest(1.0, UpAxis::PosY, {Method::Sr}, nullptr, &reference);
    for (const auto& [unit, up] : kVariants) expectEveryMethodAtRest(unit, up, {Method::Sr}, &reference, nullptr);
}
