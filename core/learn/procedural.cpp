// SPDX-License-Identifier: GPL-3.0-or-later
// Procedural heads, grooms and motions (see procedural.h for the family and its split).
#include "core/learn/procedural.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/base/error.h"

namespace hairsr {

namespace {

const char* const kKindNames[] = {"nod", "shake", "tilt", "turn", "walk", "jump", "random"};
const char* const kSplitNames[] = {"train", "val", "bench"};
const char* const kRangeNames[] = {"in", "edge", "beyond", "novel"};
constexpr double kDeg = M_PI / 180.0;

uint64_t mix(uint64_t a, uint64_t b) {
    // splitmix64 of a combination: decorrelates nearby seeds and indices.
    uint64_t z = a * 0x9E3779B97F4A7C15ull + b + 0x632BE59BD9B4E019ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

double smoothstep(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x * x * (3 - 2 * x);
}

Vec3d ellipsoidPoint(const Vec3d& c, const Vec3d& r, double theta, double phi) {
    // Polar angle theta from +y, azimuth phi in the x-z plane.
    return c + Vec3d(r.x * std::sin(theta) * std::cos(phi), r.y * std::cos(theta), r.z * std::sin(theta) * std::sin(phi));
}

Vec3d ellipsoidNormal(const Vec3d& c, const Vec3d& r, const Vec3d& p) {
    Vec3d d = p - c;
    return normalizedOr(Vec3d(d.x / (r.x * r.x), d.y / (r.y * r.y), d.z / (r.z * r.z)), Vec3d(0, 1, 0));
}

}  // namespace

const char* motionKindName(MotionKind k) { return kKindNames[int(k)]; }
MotionKind parseMotionKind(const std::string& name) {
    for (int i = 0; i < 7; ++i)
        if (name == kKindNames[i]) return MotionKind(i);
    throw ValueError("motion kind '" + name + "': one of nod, shake, tilt, turn, walk, jump, random");
}
const char* splitName(DataSplit s) { return kSplitNames[int(s)]; }
DataSplit parseSplit(const std::string& name) {
    for (int i = 0; i < 3; ++i)
        if (name == kSplitNames[i]) return DataSplit(i);
    throw ValueError("split '" + name + "': one of train, val, bench");
}
const char* motionRangeName(MotionRange r) { return kRangeNames[int(r)]; }
MotionRange parseMotionRange(const std::string& name) {
    for (int i = 0; i < 4; ++i)
        if (name == kRangeNames[i]) return MotionRange(i);
    throw ValueError("motion range '" + name + "': one of in, edge, beyond, novel");
}

void ProceduralOptions::validate() const {
    if (denseStrands < 16 || denseStrands > 2000000)
        throw ValueError("procedural scenes: dense strands = " + std::to_string(denseStrands) + " must be in [16, 2e6]");
    if (samples < 4 || samples > 128)
        throw ValueError("procedural scenes: samples = " + std::to_string(samples) + " must be in [4, 128]");
    if (frames < 2 || frames > 100000)
        throw ValueError("procedural scenes: frames = " + std::to_string(frames) + " must be in [2, 1e5]");
    if (lrSize < 2 || lrSize > 1024) throw ValueError("procedural scenes: lr = " + std::to_string(lrSize) + " texels must be in [2, 1024]");
    if (substeps < 1 || substeps > 1000)
        throw ValueError("procedural scenes: substeps = " + std::to_string(substeps) + " must be in [1, 1000]");
    if (hrSize != 2 * lrSize && hrSize != 4 * lrSize)
        throw ValueError("procedural scenes: hr = " + std::to_string(hrSize) + " texels must be 2 or 4 x lr (" +
                         std::to_string(lrSize) + ")");
}

MotionSpec sampleMotion(DataSplit split, MotionRange range, uint64_t seed) {
    std::mt19937_64 rng(mix(seed, 0x4d4f54ull));
    std::uniform_real_distribution<double> U(0, 1);
    auto in = [&](double a, double b) { return a + (b - a) * U(rng); };
    static const MotionKind trainKinds[] = {MotionKind::Nod, MotionKind::Shake, MotionKind::Tilt, MotionKind::Walk,
                                            MotionKind::Random};
    MotionSpec m;
    m.seed = mix(seed, 0x52414eull);
    const MotionRange r = split == DataSplit::Bench ? range : MotionRange::InRange;
    if (r == MotionRange::Novel) {
        m.kind = U(rng) < 0.5 ? MotionKind::Turn : MotionKind::Jump;
    } else {
        m.kind = trainKinds[std::min<size_t>(4, size_t(U(rng) * 5))];
    }
    switch (r) {
        case MotionRange::InRange:
        case MotionRange::Novel: m.amplitude = in(0.2, 0.8); m.speed = in(0.6, 1.0); break;
        case MotionRange::Edge: m.amplitude = in(0.8, 1.0); m.speed = in(1.0, 1.25); break;
        case MotionRange::Beyond: m.amplitude = in(1.0, 1.5); m.speed = in(1.25, 1.6); break;
    }
    return m;
}

MotionSpec sampleMotionUpTo(DataSplit split, MotionRange upTo, uint64_t seed) {
    if (split == DataSplit::Bench) throw ValueError("motions: the benchmark split's ranges are fixed");
    if (upTo == MotionRange::Novel) throw ValueError("motions: \"novel\" is a motion kind, not a range to train up to");
    MotionSpec m = sampleMotion(split, MotionRange::InRange, seed);
    if (upTo == MotionRange::InRange) return m;
    // Stretch the in-range draw onto the wider interval (the same draw order, so the motion
    // kinds and phases are those of the in-range motion with this seed).
    const double ampHi = upTo == MotionRange::Edge ? 1.0 : 1.5, speedHi = upTo == MotionRange::Edge ? 1.25 : 1.6;
    m.amplitude = 0.2 + (m.amplitude - 0.2) / 0.6 * (ampHi - 0.2);
    m.speed = 0.6 + (m.speed - 0.6) / 0.4 * (speedHi - 0.6);
    return m;
}

ProceduralSceneSpec sampleSceneSpec(DataSplit split, MotionRange range, int index, uint64_t seed,
                                    const ProceduralOptions& o) {
    o.validate();
    if (index < 0) throw ValueError("procedural scenes: index " + std::to_string(index) + " must be >= 0");
    // Family 1 / 2 / 3: disjoint groom and motion seeds per split.
    const uint64_t family = uint64_t(split) + 1;
    const uint64_t s = mix(mix(seed, family * 1000003ull), uint64_t(index));
    std::mt19937_64 rng(s);
    std::uniform_real_distribution<double> U(0, 1);
    auto in = [&](double a, double b) { return a + (b - a) * U(rng); };
    ProceduralSceneSpec p;
    p.name = std::string(splitName(split)) + (split == DataSplit::Bench ? std::string("-") + motionRangeName(range) : "") +
             "-" + std::to_string(index);
    GroomSpec& g = p.groom;
    const double r = in(0.08, 0.105);
    if (U(rng) < 0.25) g.headRadii = {r, r, r};
    else g.headRadii = {r * in(0.85, 1.0), r * in(1.0, 1.2), r * in(1.0, 1.15)};
    g.capAngle = in(1.0, 1.45);
    g.strands = o.denseStrands;
    g.samples = o.samples;
    g.length = 0.02 * std::pow(30.0, U(rng));  // log-uniform 2 cm .. 60 cm
    g.lengthJitter = in(0.05, 0.3);
    g.bend = in(0.0, 1.0);
    g.curl = U(rng) < 0.5 ? 0.0 : in(0.01, 0.08);
    g.curlTurns = in(1.0, 4.0);
    g.seed = mix(s, 0x47524full);
    p.motion = sampleMotion(split, range, mix(s, 0x4d4full));
    if (U(rng) < 0.4) {
        const double a = in(0, 2 * M_PI), w = in(0.5, 3.0);
        p.wind = {w * std::cos(a), 0, w * std::sin(a)};
        if (U(rng) < 0.5) p.turbulence = in(0.0, 0.5);
    }
    p.frames = o.frames;
    p.lrSize = o.lrSize;
    p.hrSize = o.hrSize;
    p.substeps = o.substeps;
    if (o.variety) {
        // A generator of its own: the draws above are those of the plain family.
        std::mt19937_64 vr(mix(s, 0x564152ull));
        std::uniform_real_distribution<double> V(0, 1);
        p.groom.strands = std::max<uint32_t>(64, uint32_t(std::lround(o.denseStrands * std::pow(2.0, 2 * V(vr) - 1))));
        p.guideRatio = 0.05 + 0.15 * V(vr);
        p.hairHair = V(vr) < 0.3;
        p.body = V(vr) < 0.5;
    }
    return p;
}

RigidMotion makeMotion(const MotionSpec& m, int first, int last, double fps, const Vec3d& pivot) {
    if (!(m.amplitude >= 0) || !(m.speed > 0) || !std::isfinite(m.amplitude) || !std::isfinite(m.speed))
        throw ValueError("motion: amplitude (" + std::to_string(m.amplitude) + ") must be >= 0 and speed (" +
                         std::to_string(m.speed) + ") > 0");
    if (last < first || !(fps > 0)) throw ValueError("motion: empty frame range or fps <= 0");
    std::mt19937_64 rng(m.seed);
    std::uniform_real_distribution<double> U(0, 1);
    double amp[6][3], freq[6][3], phase[6][3];
    for (int a = 0; a < 6; ++a)
        for (int k = 0; k < 3; ++k) {
            amp[a][k] = U(rng);
            freq[a][k] = 0.4 + 1.2 * U(rng);
            phase[a][k] = 2 * M_PI * U(rng);
        }
    const double A = m.amplitude, s = m.speed;
    std::vector<RigidKey> keys;
    for (int f = first; f <= last; ++f) {
        const double t = (f - first) / fps;
        Vec3d euler, trans;
        switch (m.kind) {
            case MotionKind::Nod: euler.x = 40 * kDeg * A * std::sin(2 * M_PI * 1.0 * s * t); break;
            case MotionKind::Shake: euler.y = 60 * kDeg * A * std::sin(2 * M_PI * 1.2 * s * t); break;
            case MotionKind::Tilt: euler.z = 35 * kDeg * A * std::sin(2 * M_PI * 0.8 * s * t); break;
            case MotionKind::Turn: euler.y = 120 * kDeg * A * smoothstep(t * s / 0.8); break;
            case MotionKind::Walk:
                trans.z = 1.4 * A * s * t;
                trans.y = 0.04 * A * 0.5 * (1 - std::cos(4 * M_PI * s * t));
                euler.z = 5 * kDeg * A * std::sin(2 * M_PI * s * t);
                break;
            case MotionKind::Jump: {
                const double T = 0.8 / s, u = std::fmod(t, T) / T;
                trans.y = 4 * 0.35 * A * u * (1 - u);
                break;
            }
            case MotionKind::Random:
                for (int a = 0; a < 6; ++a) {
                    double v = 0, norm = 0;
                    for (int k = 0; k < 3; ++k) {
                        v += amp[a][k] * (std::sin(2 * M_PI * freq[a][k] * s * t + phase[a][k]) - std::sin(phase[a][k]));
                        norm += amp[a][k];
                    }
                    v /= std::max(norm, 1e-9);
                    if (a < 3) euler[size_t(a)] = 30 * kDeg * A * v;
                    else trans[size_t(a - 3)] = 0.06 * A * v;
                }
                break;
        }
        RigidKey k;
        k.frame = f;
        k.rotation = Quatd::fromEulerXYZ(euler);
        k.translation = trans;
        keys.push_back(k);
    }
    return RigidMotion(std::move(keys), pivot);
}

TriMesh ellipsoidMesh(const Vec3d& c, const Vec3d& radii, int rings, int segments, double maxAngle) {
    TriMesh m;
    const bool closed = maxAngle >= M_PI - 1e-12;
    m.vertices.push_back(Vec3f(ellipsoidPoint(c, radii, 0, 0)));
    const int ringCount = closed ? rings - 1 : rings;
    for (int r = 1; r <= ringCount; ++r)
        for (int s = 0; s < segments; ++s)
            m.vertices.push_back(Vec3f(ellipsoidPoint(c, radii, maxAngle * r / rings, 2 * M_PI * s / segments)));
    auto id = [&](int r, int s) { return int32_t(1 + (r - 1) * segments + ((s % segments) + segments) % segments); };
    // Outward winding: with phi running x -> z about +y, (pole, ring(s+1), ring(s)) faces out.
    for (int s = 0; s < segments; ++s) m.triangles.push_back({0, id(1, s + 1), id(1, s)});
    for (int r = 1; r < ringCount; ++r)
        for (int s = 0; s < segments; ++s) {
            m.triangles.push_back({id(r, s), id(r + 1, s + 1), id(r + 1, s)});
            m.triangles.push_back({id(r, s), id(r, s + 1), id(r + 1, s + 1)});
        }
    if (closed) {
        const int32_t south = int32_t(m.vertices.size());
        m.vertices.push_back(Vec3f(ellipsoidPoint(c, radii, M_PI, 0)));
        for (int s = 0; s < segments; ++s) m.triangles.push_back({id(ringCount, s), id(ringCount, s + 1), south});
    }
    return m;
}

ProceduralScene buildScene(const ProceduralSceneSpec& spec) {
    const GroomSpec& g = spec.groom;
    if (!(g.headRadii.x > 0 && g.headRadii.y > 0 && g.headRadii.z > 0))
        throw ValueError("procedural scene " + spec.name + ": head radii must be > 0 m");
    if (!(g.capAngle > 0.2 && g.capAngle < 2.5))
        throw ValueError("procedural scene " + spec.name + ": capAngle = " + std::to_string(g.capAngle) +
                         " rad must be in (0.2, 2.5)");
    if (!(g.length > 0) || g.samples < 2 || g.strands < 1)
        throw ValueError("procedural scene " + spec.name + ": groom length must be > 0 m, samples >= 2, strands >= 1");
    if (spec.frames < 2) throw ValueError("procedural scene " + spec.name + ": frames must be >= 2");
    ProceduralScene out;
    out.spec = spec;
    const Vec3d centre(0, kHeadCentreY, 0);
    const Vec3d& R = g.headRadii;
    out.scalp = ellipsoidMesh(centre, R, 14, 40, g.capAngle);
    out.scalp.name = "scalp";
    TriMesh head = ellipsoidMesh(centre, R, 28, 48, M_PI);
    head.name = "head";

    // Groom: roots uniform in area over the cap (inside 94% of its polar angle), grown along
    // the normal and bent toward "down and out", with an optional helix (curl).
    std::mt19937_64 rng(g.seed);
    std::uniform_real_distribution<double> U(0, 1);
    const double zmin = std::cos(0.94 * g.capAngle);
    std::vector<Vec3f> pts(g.samples);
    StrandSet groom;
    for (uint32_t i = 0; i < g.strands; ++i) {
        const double cz = zmin + (1 - zmin) * U(rng), phi = 2 * M_PI * U(rng);
        const double theta = std::acos(std::clamp(cz, -1.0, 1.0));
        const Vec3d root = ellipsoidPoint(centre, R, theta, phi);
        const Vec3d n = ellipsoidNormal(centre, R, root);
        const Vec3d horiz = normalizedOr(Vec3d(n.x, 0, n.z), Vec3d(0, 0, -1));
        const Vec3d down = normalizedOr(Vec3d(0, -1, 0) + horiz * 0.35, Vec3d(0, -1, 0));
        const double L = g.length * std::max(0.2, 1 + g.lengthJitter * (2 * U(rng) - 1));
        const double bend = std::clamp(g.bend * (0.8 + 0.4 * U(rng)), 0.0, 1.0);
        const double h = L / double(g.samples - 1);
        const double curlR = g.curl * L * (0.7 + 0.6 * U(rng));
        const double curlPhase = 2 * M_PI * U(rng);
        Vec3d p = root;
        std::vector<Vec3d> base(g.samples), dirs(g.samples);
        base[0] = root;
        dirs[0] = n;
        for (uint32_t j = 1; j < g.samples; ++j) {
            const double t = double(j) / double(g.samples - 1);
            const Vec3d d = normalizedOr(n * (1 - bend * std::pow(t, 0.6)) + down * (bend * std::pow(t, 0.6) * 1.5), n);
            p += d * h;
            base[j] = p;
            dirs[j] = d;
        }
        for (uint32_t j = 0; j < g.samples; ++j) {
            Vec3d q = base[j];
            if (curlR > 0) {
                const double t = double(j) / double(g.samples - 1);
                const Vec3d e1 = normalizedOr(cross(dirs[j], Vec3d(0, 1, 0.3)), Vec3d(1, 0, 0));
                const Vec3d e2 = cross(dirs[j], e1);
                const double a = curlPhase + 2 * M_PI * g.curlTurns * t;
                const double ramp = smoothstep(t * 4);
                q += (e1 * (std::cos(a) - std::cos(curlPhase)) + e2 * (std::sin(a) - std::sin(curlPhase))) * (curlR * ramp);
            }
            pts[j] = Vec3f(q);
        }
        groom.addStrand(pts.data(), g.samples);
    }
    groom.computeRestLengths();
    out.groom = std::move(groom);

    SceneDesc& d = out.desc;
    d.frameStart = 1;
    d.frameEnd = spec.frames;
    d.fps = spec.fps;
    d.metresPerUnit = 1.0;
    d.samples = g.samples;
    d.headMotion = makeMotion(spec.motion, d.frameStart, d.frameEnd, d.fps, Vec3d(0, kNeckPivotY, 0));
    d.sim.wind = spec.wind;
    d.sim.turbulence = spec.turbulence;
    d.upres.lrSize = spec.lrSize;
    d.upres.hrSize = spec.hrSize;
    d.upres.groomRole = GroomRole::Dense;
    d.upres.guideRatio = spec.guideRatio;
    d.sim.substeps = spec.substeps;
    d.sim.hairHair = spec.hairHair;
    d.upres.method = Method::Sr;
    ColliderDesc hc;
    hc.name = "head";
    hc.shape = ColliderShape::Mesh;
    hc.attach = ColliderAttach::Head;
    ColliderDesc neck;
    neck.name = "neck";
    neck.shape = ColliderShape::Capsule;
    neck.a = {0, kHeadCentreY - 0.25, -0.01};
    neck.b = {0, kHeadCentreY - 0.6 * R.y, -0.01};
    neck.radius = 0.05;
    neck.attach = ColliderAttach::Head;
    d.colliders = {hc, neck};
    out.colliderMeshes = {std::move(head), TriMesh{}};
    if (spec.body) {
        // Shoulders: a capsule across the body below the neck, carried by the head's translation
        // only (the body does not nod or shake with the head).
        ColliderDesc sh;
        sh.name = "shoulders";
        sh.shape = ColliderShape::Capsule;
        sh.a = {-0.16, kHeadCentreY - 0.3, -0.02};
        sh.b = {0.16, kHeadCentreY - 0.3, -0.02};
        sh.radius = 0.07;
        sh.attach = ColliderAttach::Own;
        std::vector<RigidKey> keys = d.headMotion.keys();
        for (RigidKey& k : keys) k.rotation = Quatd();
        sh.motion = RigidMotion(std::move(keys), d.headMotion.pivot());
        d.colliders.push_back(sh);
        out.colliderMeshes.push_back(TriMesh{});
    }
    return out;
}

}  // namespace hairsr
