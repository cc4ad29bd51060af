// SPDX-License-Identifier: GPL-3.0-or-later
// The benchmark's own scene family (see bench_scenes.h).
#include "plugin/cli/bench_scenes.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <system_error>

#include "core/base/error.h"
#include "core/base/tri_mesh.h"
#include "core/learn/procedural.h"
#include "core/strand/resample.h"
#include "io/curves/curve_formats.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_file.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCapAngle = 1.25;  // scalp cap: polar angle from +y, radians

// The seed family of benchmark scenes, hashed into every seed so that no training set
// (which hashes its own family) can draw the same grooms.
constexpr uint64_t kBenchFamily = 0xbe7c4a11d0e5ull;

uint64_t mixSeed(uint64_t a, uint64_t b) {
    uint64_t z = a * 0x9e3779b97f4a7c15ull + b + 0x632be59bd9b4e019ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

Vec3d centre() { return {0, kBenchHeadCentreY, 0}; }

// The scalp: a cap of the head sphere, a UV-sphere patch around +y with outward winding.
TriMesh scalpCap(int rings, int segments) {
    TriMesh m;
    m.name = "scalp";
    const Vec3d c = centre();
    m.vertices.push_back(Vec3f(float(c.x), float(c.y + kBenchHeadRadius), float(c.z)));
    for (int r = 1; r <= rings; ++r) {
        const double th = kCapAngle * r / rings;
        for (int s = 0; s < segments; ++s) {
            const double ph = 2 * kPi * s / segments;
            const Vec3d p = c + Vec3d(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)) *
                                    kBenchHeadRadius;
            m.vertices.push_back(Vec3f(float(p.x), float(p.y), float(p.z)));
        }
    }
    auto idx = [&](int r, int s) { return int32_t(1 + (r - 1) * segments + (s % segments)); };
    // Outward (counter-clockwise seen from outside): with phi increasing from +x toward +z, the
    // outward normal of (pole, ring s+1, ring s) points up.
    for (int s = 0; s < segments; ++s) m.triangles.push_back({0, idx(1, s + 1), idx(1, s)});
    for (int r = 1; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            m.triangles.push_back({idx(r, s), idx(r, s + 1), idx(r + 1, s + 1)});
            m.triangles.push_back({idx(r, s), idx(r + 1, s + 1), idx(r + 1, s)});
        }
    return m;
}

// One strand: leaves the scalp along the normal and bends toward a downward-backward
// direction; pushed out of the head and resampled to equal segments.
void growStrand(const Vec3d& root, const Vec3d& n, double len, double bend, uint32_t samples,
                std::vector<Vec3d>& out) {
    const Vec3d fall = normalizedOr(Vec3d(n.x * 0.8, -1.2, n.z * 0.8 - 0.35), Vec3d(0, -1, 0));
    const int fine = int(samples) * 4;
    const double ds = len / fine;
    out.assign(1, root);
    Vec3d p = root;
    for (int i = 0; i < fine; ++i) {
        const double t = (i + 0.5) / fine;
        const double w = bend * std::pow(t, 0.6);
        const Vec3d d = normalizedOr(n * (1 - w) + fall * w, n);
        p = p + d * ds;
        // Keep the rest pose 2 mm outside the head.
        Vec3d r = p - centre();
        const double rl = length(r);
        if (rl < kBenchHeadRadius + 0.002) p = centre() + r * ((kBenchHeadRadius + 0.002) / std::max(rl, 1e-9));
        out.push_back(p);
    }
}

}  // namespace

void BenchSceneSpec::validate() const {
    auto bad = [&](const std::string& field, const std::string& what) {
        throw ValueError("bench scene " + name + ": " + field + " " + what);
    };
    if (name.empty() || name.find_first_of("/\\ ") != std::string::npos) bad("name", "must be a plain non-empty word");
    if (strands < 16 || strands > 10000000) bad("strands", "must be in [16, 1e7]");
    if (samples < 4 || samples > 256) bad("samples", "must be in [4, 256] points per strand");
    if (guides < 4 || guides > strands) bad("guides", "must be in [4, strands]");
    if (frames < 3 || frames > 100000) bad("frames", "must be >= 3 (the jitter needs three frames)");
    if (!(fps > 0) || !std::isfinite(fps)) bad("fps", "must be > 0 frames/s");
    if (motion != "shake" && motion != "nod" && motion != "tilt") bad("motion", "must be shake, nod or tilt");
    if (!std::isfinite(amplitude) || std::abs(amplitude) > 3) bad("amplitude", "must be within [-3, 3] rad");
    if (!(frequency > 0) || frequency > 20) bad("frequency", "must be in (0, 20] Hz");
    if (!(length > 0.005) || length > 2) bad("length", "must be in (0.005, 2] m");
    if (!(bend >= 0) || bend >= 1) bad("bend", "must be in [0, 1)");
    if (lrSize < 2 || hrSize < lrSize) bad("lr_size/hr_size", "must be >= 2 and hr >= lr texels");
}

BenchScene buildBenchScene(const BenchSceneSpec& spec) {
    spec.validate();
    BenchScene sc;
    sc.spec = spec;
    std::mt19937_64 rng(mixSeed(kBenchFamily, spec.seed));
    std::uniform_real_distribution<double> uni(0, 1);

    // Roots: a Fibonacci spiral over the cap (even coverage), each jittered a little in angle.
    const double golden = kPi * (3 - std::sqrt(5.0));
    const double cosCap = std::cos(kCapAngle * 0.97);
    std::vector<Vec3d> fine;
    StrandSet g;
    g.positions.reserve(size_t(spec.strands) * spec.samples);
    for (uint32_t i = 0; i < spec.strands; ++i) {
        const double y = 1 - (1 - cosCap) * (i + 0.5) / spec.strands;
        const double rad = std::sqrt(std::max(0.0, 1 - y * y));
        const double ph = golden * i + 0.3 * (uni(rng) - 0.5) / std::sqrt(double(i + 1));
        const Vec3d n(rad * std::cos(ph), y, rad * std::sin(ph));
        const double len = spec.length * (1 + 0.4 * (uni(rng) - 0.5));
        const double bend = spec.bend * (0.85 + 0.3 * uni(rng));
        growStrand(centre() + n * kBenchHeadRadius, n, len, bend, spec.samples, fine);
        std::vector<Vec3f> pts(fine.size());
        for (size_t k = 0; k < fine.size(); ++k) pts[k] = Vec3f(float(fine[k].x), float(fine[k].y), float(fine[k].z));
        g.addStrand(pts.data(), uint32_t(pts.size()));
    }
    sc.groom = resampleByArcLength(g, spec.samples);
    sc.groom.sourcePointCounts.clear();
    sc.groom.widths.assign(sc.groom.pointCount(), 6e-5f);
    sc.groom.computeRestLengths();

    SceneDesc& d = sc.desc;
    d.frameStart = 1;
    d.frameEnd = spec.frames;
    d.fps = spec.fps;
    d.metresPerUnit = 1;
    d.samples = spec.samples;
    ColliderDesc head;
    head.name = "head";
    head.shape = ColliderShape::Sphere;
    head.center = centre();
    head.radius = kBenchHeadRadius;
    head.attach = ColliderAttach::Head;
    ColliderDesc neck;
    neck.name = "neck";
    neck.shape = ColliderShape::Capsule;
    neck.a = Vec3d(0, 1.5, -0.01);
    neck.b = Vec3d(0, 1.28, -0.01);
    neck.radius = 0.055;
    neck.attach = ColliderAttach::Static;
    d.colliders = {head, neck};

    // Head motion: a sinusoidal rotation about the neck, eased in over the first quarter
    // second so the groom starts at rest.
    std::vector<RigidKey> keys;
    const Vec3d axis = spec.motion == "shake" ? Vec3d(0, 1, 0) : spec.motion == "nod" ? Vec3d(1, 0, 0) : Vec3d(0, 0, 1);
    for (int f = d.frameStart; f <= d.frameEnd; ++f) {
        const double t = (f - d.frameStart) / spec.fps;
        const double ease = std::min(1.0, t / 0.25);
        RigidKey k;
        k.frame = f;
        k.rotation = Quatd::fromAxisAngle(axis, spec.amplitude * ease * std::sin(2 * kPi * spec.frequency * t));
        keys.push_back(k);
    }
    d.headMotion = RigidMotion(keys, Vec3d(0, kBenchPivotY, 0));
    d.upres.groomRole = "dense";
    d.upres.guideRatio = double(spec.guides) / spec.strands;
    d.upres.guideSelection = "farthest";
    d.upres.lrSize = spec.lrSize;
    d.upres.hrSize = spec.hrSize;
    d.upres.method = "sr";
    d.upres.seed = spec.seed;
    return sc;
}

namespace {

/// Writes a bench scene's files into `dir` (scalp, groom, the given collider meshes, the scene
/// file) and points the scene at them.
void writeSceneFiles(BenchScene& sc, const TriMesh& scalp, const std::vector<TriMesh>* colliderMeshes,
                     const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir.string() + ": cannot create the bench scene folder: " + ec.message());
    const fs::path abs = fs::absolute(dir);
    writeObjMesh(abs / "scalp.obj", scalp);
    writeCurves(abs / "groom.hair", sc.groom, CurveFormat::CyHair);
    if (colliderMeshes)
        for (size_t i = 0; i < sc.desc.colliders.size(); ++i) {
            ColliderDesc& c = sc.desc.colliders[i];
            if (c.shape != ColliderShape::Mesh) continue;
            const fs::path mesh = abs / (c.name + ".obj");
            writeObjMesh(mesh, colliderMeshes->at(i));
            c.mesh.path = mesh;
        }
    sc.desc.scalp.path = abs / "scalp.obj";
    sc.desc.groom.path = abs / "groom.hair";
    sc.desc.groom.format = "hair";
    sc.desc.output = abs / "out.abc";
    sc.file = abs / "scene.json";
    sc.desc.file = sc.file;
    saveScene(sc.desc, sc.file);
}

}  // namespace

BenchScene writeBenchScene(const BenchSceneSpec& spec, const fs::path& dir) {
    BenchScene sc = buildBenchScene(spec);
    writeSceneFiles(sc, scalpCap(12, 48), nullptr, dir);
    return sc;
}

BenchScene writeProceduralBenchScene(const BenchSceneSpec& spec, int index, const fs::path& dir) {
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
    sc.spec.name = ps.spec.name;
    sc.desc = ps.desc;
    sc.groom = ps.groom;
    sc.desc.upres.guideRatio = double(spec.guides) / spec.strands;
    writeSceneFiles(sc, ps.scalp, &ps.colliderMeshes, dir);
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

}  // namespace hairsr::cli
