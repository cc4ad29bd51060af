// SPDX-License-Identifier: GPL-3.0-or-later
// Dynamic follow-the-leader solver (Mueller, Kim & Chentanez 2012); see solver.h for the step.
#include "core/sim/solver.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

// The shape kernel in 256- and 512-bit forms needs GCC's target pragmas; elsewhere only the
// generic (128-bit vector extension) kernel is built.
#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && !defined(__clang__)
#include <immintrin.h>
#define HAIRSR_SIM_X86 1
#endif

#include "core/base/error.h"
#include "core/collide/collider_query.h"
#include "core/sim/hair_grid.h"

namespace hairsr {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// The half turn used for the shortest rotation between opposite unit vectors: about an axis
// perpendicular to `a`.
Quatd halfTurnAbout(const Vec3d& a) {
    Vec3d axis = cross(a, Vec3d(1, 0, 0));
    if (lengthSquared(axis) < 1e-12) axis = cross(a, Vec3d(0, 1, 0));
    return Quatd::fromAxisAngle(axis, M_PI);
}

Vec3d clampLength(const Vec3d& v, double maxLen) {
    const double l2 = lengthSquared(v);
    if (l2 > maxLen * maxLen) return v * (maxLen / std::sqrt(l2));
    return v;
}

// Smooth, deterministic turbulence in [-1, 1]^3 per component: products of travelling waves
// about 0.4 m long. `p` in metres, `t` in seconds, `f` in Hz.
Vec3d turbulenceField(const Vec3d& p, double t, double f) {
    constexpr double k = 2 * M_PI / 0.4;
    const double w = 2 * M_PI * f * t;
    const double a = std::sin(k * (0.80 * p.x + 0.53 * p.y - 0.27 * p.z) + w + 0.3);
    const double b = std::sin(k * (-0.31 * p.x + 0.72 * p.y + 0.62 * p.z) - 1.3 * w + 1.7);
    const double c = std::sin(k * (0.45 * p.x - 0.37 * p.y + 0.81 * p.z) + 0.7 * w + 4.1);
    const double d = std::cos(k * 0.6 * (p.x + p.y + p.z) - 0.9 * w + 2.3);
    return {a * d, b * a, c * b};
}

bool finiteTransform(const RigidTransform& t) { return isFiniteTransform(t); }

RigidTransform normalizedTransform(RigidTransform t) {
    t.rotation = t.rotation.normalized();
    return t;
}

// ---- The shape stage, kPackLanes strands at a time ------------------------------------------
//
// Per strand (root = point 0), with frames carried from the root rotation by parallel
// transport (carry: the frame turned by the shortest rotation taking the rest direction it
// predicts to the current segment; kept for a zero-length rest segment or a current segment
// no longer than kDegenerateSegment):
//  - damping pre-sweep (bend_damping > 0): C0_i = (x_i - x_(i-1)) - R_(i-1) s_i along the
//    start-of-substep shape, s_i the rest segment;
//  - `sweeps` times: for each segment with L_i > 0, c = p_i - p_(i-1) - R_(i-1) s_i,
//    dl = (-c - lambda_i at - gamma (c - C0_i)) / ((1 + gamma)(1 + w) + at) with w = 0 for
//    the first segment (its parent is the root) and 1 otherwise; p_i += dl, p_(i-1) -= w dl,
//    lambda_i += dl; then the length projection (projectChain);
//  - projectChain: up to `chainIterations` Newton steps on C_k = |p_k - p_(k-1)| - L_k with
//    unit inverse masses and a kinematic root, the tridiagonal system solved by the Thomas
//    algorithm; it stops when every |C_k|/L_k < 1e-13, and a strand with a zero rest length,
//    a segment shorter than 1e-9 L_k, a pivot <= 1e-12 or a non-finite step is restored to
//    its state before the projection (follow-the-leader then makes the lengths exact).
// The solver gathers each pack into lane-major arrays (element (k, lane) of a per-point
// quantity at [k].v[lane], components of a vector at [3k + c]), runs the kernel of the best
// instruction set the processor has, and scatters the positions back.

constexpr int kPackLanes = 8;
/// A segment no longer than this (scene units) carries no frame: it has no direction.
constexpr double kDegenerateSegment = 1e-140;

struct alignas(64) Lane8 { double v[kPackLanes]; };
struct alignas(64) Lane8i { int64_t v[kPackLanes]; };

/// A pack of up to kPackLanes consecutive strands.
struct ShapePack {
    uint32_t first = 0;     // first strand
    uint32_t lanes = 0;     // strands in the pack (the rest of the lanes are empty)
    uint32_t points = 0;    // points of its longest strand
    size_t restBase = 0;    // index of its point 0 in the per-point pack arrays
    Lane8i counts{};        // points per lane (0 for an empty lane)
    bool full = false;      // every lane a strand of `points` points, no zero rest length
};

/// Arrays of one pack for the kernel: rest data (precomputed) and per-thread scratch.
struct ShapeWork {
    Lane8* p;               // [3 points] predicted positions (in/out)
    Lane8* cur;             // [3 points] x_i - x_(i-1) on entry, C0 after the pre-sweep
    Lane8* lambda;          // [3 points] XPBD multipliers of the local shape constraints
    Lane8* backup;          // [3 points] positions before a projection
    Lane8* dir;             // [3 points] segment directions of a Newton step
    Lane8* cp;              // [points] Thomas coefficients
    Lane8* dp;              // [points] Thomas right-hand sides, then the multipliers
    const Lane8* restSeg;   // [3 points] rest segment ending at each point
    const Lane8* restLen;   // [points] its length (0 at roots and past a strand's end)
    const Lane8* invRestLen;  // [points] 1 / restLen, 0 where restLen is 0
};

/// Per-substep constants of the shape stage.
struct ShapeStep {
    Quatd rootRotation;
    double alphaTilde = 0;       // XPBD compliance / dt^2 of the bend constraints
    double gamma = 0;            // alphaTilde beta dt (XPBD damping)
    double invDenominator1 = 1;  // 1 / ((1 + gamma) + alphaTilde): first segment
    double invDenominator2 = 1;  // 1 / ((1 + gamma) 2 + alphaTilde): the others
    int sweeps = 1;
    int chainIterations = 0;
    bool bend = false;
    bool damped = false;
};

using ShapeKernel = void (*)(const ShapePack&, const ShapeWork&, const ShapeStep&);

namespace generic {
#if defined(HAIRSR_SIM_X86)
typedef double VD __attribute__((vector_size(16)));
typedef decltype(VD{} < VD{}) VM;
constexpr int kW = 2;
static inline VD vsqrtV(VD a) { return (VD)_mm_sqrt_pd((__m128d)a); }
#else
typedef double VD __attribute__((vector_size(16)));
typedef decltype(VD{} < VD{}) VM;
constexpr int kW = 2;
static inline VD vsqrtV(VD a) { return VD{std::sqrt(a[0]), std::sqrt(a[1])}; }
#endif
#include "core/sim/solver_shape.inc"
void kernel(const ShapePack& pk_, const ShapeWork& w, const ShapeStep& s) { shapePack(pk_, w, s); }
}  // namespace generic

// FMA would round differently from the separate multiply and add of the generic kernel:
// contraction stays off in the wider kernels, so all of them give the same bits.
#if defined(HAIRSR_SIM_X86)
#pragma GCC push_options
#pragma GCC target("avx2")
#pragma GCC optimize("fp-contract=off")
namespace avx2 {
typedef double VD __attribute__((vector_size(32)));
typedef decltype(VD{} < VD{}) VM;
constexpr int kW = 4;
static inline VD vsqrtV(VD a) { return (VD)_mm256_sqrt_pd((__m256d)a); }
#include "core/sim/solver_shape.inc"
void kernel(const ShapePack& pk_, const ShapeWork& w, const ShapeStep& s) { shapePack(pk_, w, s); }
}  // namespace avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f")
#pragma GCC optimize("fp-contract=off")
namespace avx512 {
typedef double VD __attribute__((vector_size(64)));
typedef decltype(VD{} < VD{}) VM;
constexpr int kW = 8;
// _mm512_sqrt_pd passes an undefined vector as the unused merge source (GCC 12 warns).
static inline VD vsqrtV(VD a) {
    return (VD)__builtin_ia32_sqrtpd512_mask((__v8df)a, (__v8df)a, (__mmask8)-1,
                                             _MM_FROUND_CUR_DIRECTION);
}
#include "core/sim/solver_shape.inc"
void kernel(const ShapePack& pk_, const ShapeWork& w, const ShapeStep& s) { shapePack(pk_, w, s); }
}  // namespace avx512
#pragma GCC pop_options
#endif

// The kernel for this processor; HAIRSR_SIM_SIMD=generic or =avx2 forces a narrower one (the
// results are bit-identical either way).
ShapeKernel chooseShapeKernel() {
#if defined(HAIRSR_SIM_X86)
    const char* env = std::getenv("HAIRSR_SIM_SIMD");
    const std::string want = env ? env : "";
    if (want == "generic") return &generic::kernel;
    if (want != "avx2" && __builtin_cpu_supports("avx512f")) return &avx512::kernel;
    if (__builtin_cpu_supports("avx2")) return &avx2::kernel;
#endif
    return &generic::kernel;
}

/// Scratch of one pack's substep, reused for the packs of one task and grown to the longest of
/// them. Per-point quantities of a lane are at [k * kPackLanes + lane].
struct PackScratch {
    std::vector<Lane8> buf;
    std::vector<Vec3d> corr;           // FTL corrections
    std::vector<Vec3d> contactN;       // contact normals
    std::vector<double> contactPush;   // normal distance the contact push moved a point / dt
    std::vector<int32_t> contactWhich; // collider index, -1 = no contact this substep
    ShapeWork bind(uint32_t points) {
        const size_t n = points;
        if (buf.size() < 17 * n) buf.resize(17 * n);
        if (corr.size() < n * kPackLanes) {
            corr.resize(n * kPackLanes);
            contactN.resize(n * kPackLanes);
            contactPush.resize(n * kPackLanes);
            contactWhich.resize(n * kPackLanes);
        }
        Lane8* b = buf.data();
        ShapeWork w{};
        w.p = b; w.cur = b + 3 * n; w.lambda = b + 6 * n; w.backup = b + 9 * n;
        w.dir = b + 12 * n; w.cp = b + 15 * n; w.dp = b + 16 * n;
        return w;
    }
};

/// Constants of one substep.
struct SubstepConsts {
    RigidTransform rootT;
    double dt = 0, ease = 1, tNow = 0;
    bool collide = false, hairHair = false;
    double dragFactor = 1;     // implicit drag per substep
    double keep = 1;           // damping: fraction of the relative velocity kept per substep
    bool dftl = false;         // pure DFTL velocity correction (no length projection)
    bool shape = false;        // any shape term or the length projection
    bool local = false;        // local shape or length projection (the kernel runs)
    ShapeStep step;
};

}  // namespace

struct Solver::Impl {
    SimParams params;
    double mpu = 1, fps = 24, frameDt = 1.0 / 24;
    std::vector<uint32_t> offsets;
    std::vector<Vec3d> rest;        // [points] rest pose, scene units
    std::vector<Vec3d> restSeg;     // [points] rest segment vector ending at the point
    std::vector<double> restLen;    // [points]
    std::vector<Vec3d> x, v, vOut;  // state: positions, internal velocities, reported velocities
    std::vector<uint8_t> easing;    // 1 while a point that started inside a collider eases out
    bool easeChecked = false;
    RigidTransform root;
    ColliderSet* colliders = nullptr;
    // The colliders as posed in the current substep, queried inline (collider_query.h), each
    // behind its box grown by the margin: below the margin, where a contact is made, it answers
    // what the set answers, bit for bit.
    ColliderQuery colliderQuery;
    std::unique_ptr<tbb::task_arena> arena;
    HairGrid grid;
    // Shape stage in packs of kPackLanes strands (see ShapePack): rest data in lane-major order.
    std::vector<ShapePack> packs;
    std::vector<Lane8> packRestSeg;     // [3 pack points]
    std::vector<Lane8> packRestLen;     // [pack points]
    std::vector<Lane8> packInvRestLen;  // [pack points]
    ShapeKernel shapeKernel = nullptr;
    int shapeIterations = 1;        // shape sweeps per substep
    int64_t frame = 0, step = 0;
    double time = 0;
    SolverStats stats;

    // Converted parameters, scene units.
    Vec3d gravity, wind;
    double turbulence = 0, margin = 0, maxSpeed = 1, teleportDist = 1, gridCell = 1;
    double hairRepulsion = 0;
    bool bend = false;
    double bendAlphaTilde = 0;      // XPBD compliance / dt^2 of the bend constraints
    double bendDamping = 0;         // 1/s: XPBD damping coefficient beta of the bend joints
    double globalWeight = 0;        // per-substep weight of the global shape pull
    double hairFrictionStep = 0;    // per-substep blend toward the grid velocity

    size_t strands() const { return offsets.size() - 1; }

    template <class F>
    void forStrands(F&& f) {
        arena->execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, strands(), 64),
                              [&](const tbb::blocked_range<size_t>& r) {
                                  for (size_t s = r.begin(); s != r.end(); ++s) f(s);
                              });
        });
    }

    /// f(j, scratch) for every pack j, in parallel; `scratch` belongs to the task (a run of
    /// packs on one thread), so nothing a pack calls can reach another pack's scratch.
    template <class F>
    void forPacks(F&& f) {
        arena->execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, packs.size(), 8),
                              [&](const tbb::blocked_range<size_t>& r) {
                                  PackScratch scratch;
                                  for (size_t j = r.begin(); j != r.end(); ++j) f(j, scratch);
                              });
        });
    }
    /// Point k of lane l of lane-major positions P.
    static Vec3d getP(const Lane8* P, uint32_t k, uint32_t l) {
        const Lane8* e = P + 3 * size_t(k);
        return {e[0].v[l], e[1].v[l], e[2].v[l]};
    }
    static void setP(Lane8* P, uint32_t k, uint32_t l, const Vec3d& q) {
        Lane8* e = P + 3 * size_t(k);
        e[0].v[l] = q.x;
        e[1].v[l] = q.y;
        e[2].v[l] = q.z;
    }

    void buildPacks();
    void substep(const RigidTransform& rootT, double dt, double ease, Progress* progress);
    // The stages of one substep for one pack (PackScratch holds what they pass on).
    void predictPack(const ShapePack& pk, const ShapeWork& w, PackScratch& sc,
                     const SubstepConsts& c);
    void shapePackStage(const ShapePack& pk, const ShapeWork& w, const SubstepConsts& c);
    Vec3d freePosition(const Lane8* Pp, uint32_t pt, uint32_t l, double L, const Vec3d* X, uint32_t i,
                       const RigidTransform& rootT) const;
    int64_t followPack(const ShapePack& pk, const ShapeWork& w, PackScratch& sc,
                       const SubstepConsts& c);
    void velocityPack(const ShapePack& pk, const ShapeWork& w, const PackScratch& sc,
                      const SubstepConsts& c);
};

// Packs of kPackLanes consecutive strands and their rest data in lane-major order. The
// packing depends on the strand index only, never on the threads.
void Solver::Impl::buildPacks() {
    const size_t S = strands();
    packs.clear();
    size_t base = 0;
    for (size_t first = 0; first < S; first += kPackLanes) {
        ShapePack pk;
        pk.first = uint32_t(first);
        pk.lanes = uint32_t(std::min<size_t>(kPackLanes, S - first));
        pk.restBase = base;
        for (uint32_t l = 0; l < pk.lanes; ++l) {
            const uint32_t n = offsets[first + l + 1] - offsets[first + l];
            pk.counts.v[l] = n;
            pk.points = std::max(pk.points, n);
        }
        pk.full = pk.lanes == uint32_t(kPackLanes);
        for (uint32_t l = 0; l < pk.lanes; ++l) {
            const uint32_t a = offsets[first + l], b = offsets[first + l + 1];
            if (b - a != pk.points) pk.full = false;
            for (uint32_t i = a + 1; i < b; ++i)
                if (!(restLen[i] > 0)) pk.full = false;
        }
        base += pk.points;
        packs.push_back(pk);
    }
    packRestSeg.assign(3 * base, Lane8{});
    packRestLen.assign(base, Lane8{});
    packInvRestLen.assign(base, Lane8{});
    for (const ShapePack& pk : packs)
        for (uint32_t l = 0; l < pk.lanes; ++l) {
            const uint32_t a = offsets[pk.first + l], n = offsets[pk.first + l + 1] - a;
            for (uint32_t k = 1; k < n; ++k) {
                const size_t e = pk.restBase + k;
                const double L = restLen[a + k];
                packRestSeg[3 * e + 0].v[l] = restSeg[a + k].x;
                packRestSeg[3 * e + 1].v[l] = restSeg[a + k].y;
                packRestSeg[3 * e + 2].v[l] = restSeg[a + k].z;
                packRestLen[e].v[l] = L;
                packInvRestLen[e].v[l] = L > 0 ? 1.0 / L : 0.0;
            }
        }
    shapeKernel = chooseShapeKernel();
}

Solver::Solver(const StrandSet& restSet, const SimParams& params, double metresPerUnit,
               double fps, const RigidTransform& initialRoot)
    : mImpl(std::make_unique<Impl>()) {
    Impl& m = *mImpl;
    params.validate();
    if (!(std::isfinite(metresPerUnit) && metresPerUnit > 0))
        throw ValueError("sim: metres per unit = " + std::to_string(metresPerUnit) +
                         " must be finite and > 0");
    if (!(std::isfinite(fps) && fps > 0 && fps <= 1e5))
        throw ValueError("sim: fps = " + std::to_string(fps) + " frames/s must be in (0, 1e5]");
    if (!finiteTransform(initialRoot)) throw ValueError("sim: initial root transform is not finite");
    restSet.validate("sim: rest groom");
    for (size_t s = 0; s < restSet.strandCount(); ++s)
        if (restSet.pointsOf(s) == 0)
            throw ValueError("sim: rest groom: strand " + std::to_string(s) + " has no points");
    m.params = params;
    m.mpu = metresPerUnit;
    m.fps = fps;
    m.frameDt = 1.0 / fps;
    m.offsets = restSet.offsets;
    const size_t n = restSet.pointCount();
    m.rest.resize(n);
    m.restSeg.assign(n, Vec3d());
    m.restLen.assign(n, 0.0);
    for (size_t i = 0; i < n; ++i) m.rest[i] = Vec3d(restSet.positions[i]);
    for (size_t s = 0; s < m.strands(); ++s)
        for (uint32_t i = m.offsets[s] + 1; i < m.offsets[s + 1]; ++i) {
            m.restSeg[i] = m.rest[i] - m.rest[i - 1];
            m.restLen[i] = length(m.restSeg[i]);
        }
    m.root = normalizedTransform(initialRoot);
    m.x.resize(n);
    for (size_t i = 0; i < n; ++i) m.x[i] = m.root.apply(m.rest[i]);
    m.v.assign(n, Vec3d());
    m.vOut.assign(n, Vec3d());

    const double u = 1.0 / metresPerUnit;  // scene units per metre
    m.gravity = params.gravity * u;
    m.wind = params.wind * u;
    m.turbulence = params.turbulence * u;
    m.margin = params.collisionMargin * u;
    m.maxSpeed = params.maxSpeed * u;
    m.teleportDist = params.teleportSpeed * u * m.frameDt;
    m.gridCell = params.gridCell * u;
    m.hairRepulsion = params.hairRepulsion * u;
    // Shape stiffnesses are fractions per reference step h; as XPBD compliances alpha =
    // h^2 (1 - k) / k, the per-substep weight dt^2 / (dt^2 + alpha) equals k at dt = h and
    // tends to dt^2 / alpha (a spring of fixed stiffness) as dt shrinks, so refining the
    // substeps converges instead of stiffening the hair.
    const double h = kShapeReferenceStep, dt = m.frameDt / params.substeps;
    auto alphaOf = [h](double k) { return k >= 1 ? 0.0 : h * h * (1 - k) / k; };
    if (params.bendStiffness > 0) {
        m.bendAlphaTilde = alphaOf(params.bendStiffness) / (dt * dt);
        m.bend = true;
    }
    // Damping of the bend constraint (XPBD, Macklin et al. 2016, eq. 26): coefficient beta =
    // 2 zeta / sqrt(alpha), i.e. the damping ratio zeta at the joint's own stiffness.
    if (m.bend && params.bendStiffness < 1 && params.bendDamping > 0)
        m.bendDamping = 2 * params.bendDamping / std::sqrt(alphaOf(params.bendStiffness));
    if (params.globalShape > 0)
        m.globalWeight = dt * dt / (dt * dt + alphaOf(params.globalShape));
    // A substep longer than the reference step is stiffer per step: it gets proportionally
    // more sweeps (without them a stiff strand at one step per frame keeps a limit cycle).
    m.shapeIterations = std::max(params.iterations,
                                 int(std::ceil(params.iterations * dt / h - 1e-9)));
    // A velocity blend is a rate: the fraction per reference step becomes one per substep.
    m.hairFrictionStep = 1 - std::pow(1 - params.hairFriction, dt / h);
    m.arena = params.threads > 0 ? std::make_unique<tbb::task_arena>(params.threads)
                                 : std::make_unique<tbb::task_arena>();
    m.buildPacks();
}

Solver::~Solver() = default;

void Solver::setColliders(ColliderSet* colliders) {
    mImpl->colliders = colliders;
    if (colliders) colliders->resetPrevious();
}

void Solver::stepFrame(const RigidTransform& rootTransformIn,
                       const std::vector<RigidTransform>& colliderTransforms, Progress* progress) {
    Impl& m = *mImpl;
    const auto tFrame = Clock::now();
    const int64_t frameNo = m.frame + 1;
    if (!finiteTransform(rootTransformIn))
        throw ValueError("sim: frame " + std::to_string(frameNo) + ": root transform is not finite");
    ColliderSet* cs = m.colliders;
    if (!colliderTransforms.empty()) {
        if (!cs || colliderTransforms.size() != cs->size())
            throw ValueError("sim: frame " + std::to_string(frameNo) + ": " +
                             std::to_string(colliderTransforms.size()) +
                             " collider transforms given for " +
                             std::to_string(cs ? cs->size() : 0) + " colliders");
        for (size_t i = 0; i < colliderTransforms.size(); ++i)
            if (!finiteTransform(colliderTransforms[i]))
                throw ValueError("sim: frame " + std::to_string(frameNo) + ": collider " +
                                 std::to_string(i) + " ('" + (*cs)[i].name() +
                                 "'): transform is not finite");
    }
    checkCancelled(progress);
    auto t0 = Clock::now();
    const RigidTransform target = normalizedTransform(rootTransformIn);
    RigidTransform from = m.root;

    // Teleport of the groom: a root jumping farther than teleportSpeed allows in one frame.
    // The whole state is carried rigidly, so nothing is dragged or launched.
    double maxJump = 0;
    for (size_t s = 0; s < m.strands(); ++s) {
        const Vec3d& r = m.rest[m.offsets[s]];
        maxJump = std::max(maxJump, distance(target.apply(r), from.apply(r)));
    }
    if (maxJump > m.teleportDist) {
        const RigidTransform delta = target * from.inverse();
        for (size_t i = 0; i < m.x.size(); ++i) {
            m.x[i] = delta.apply(m.x[i]);
            m.v[i] = delta.applyVector(m.v[i]);
        }
        from = target;
        ++m.stats.teleports;
    }

    // Colliders: start and end of the frame; a collider that teleports snaps at once.
    std::vector<RigidTransform> cStart, cEnd;
    if (cs && !cs->empty()) {
        cStart.resize(cs->size());
        for (size_t i = 0; i < cs->size(); ++i) cStart[i] = (*cs)[i].transform();
        cEnd = colliderTransforms.empty() ? cStart : colliderTransforms;
        for (size_t i = 0; i < cs->size(); ++i) {
            cEnd[i] = normalizedTransform(cEnd[i]);
            Box3d b = (*cs)[i].restBounds();
            if (b.empty()) { b.extend(Vec3d()); }
            double jump = 0;
            for (int c = 0; c < 8; ++c) {
                const Vec3d corner((c & 1) ? b.max.x : b.min.x, (c & 2) ? b.max.y : b.min.y,
                                   (c & 4) ? b.max.z : b.min.z);
                jump = std::max(jump, distance(cEnd[i].apply(corner), cStart[i].apply(corner)));
            }
            if (jump > m.teleportDist) cStart[i] = cEnd[i];
        }
        cs->setTransforms(cStart);
        cs->resetPrevious();
    }
    m.stats.rootsMs += msSince(t0);

    // A groom that starts inside a collider: mark those points, they are eased out.
    if (!m.easeChecked && cs && !cs->empty()) {
        m.easeChecked = true;
        m.easing.assign(m.x.size(), 0);
        if (m.params.easeInFrames > 0)
            m.forStrands([&](size_t s) {
                for (uint32_t i = m.offsets[s] + 1; i < m.offsets[s + 1]; ++i)
                    m.easing[i] = cs->signedDistance(m.x[i]) < m.margin ? 1 : 0;
            });
    }
    const int S = m.params.substeps;
    const double dt = m.frameDt / S;
    const double easeSteps = m.params.easeInFrames * S;
    std::vector<RigidTransform> cNow(cStart.size());
    for (int k = 0; k < S; ++k) {
        checkCancelled(progress);
        const double t = double(k + 1) / S;
        t0 = Clock::now();
        if (!cStart.empty()) {
            for (size_t i = 0; i < cNow.size(); ++i) cNow[i] = interpolate(cStart[i], cEnd[i], t);
            cs->setTransforms(cNow);
        }
        m.stats.rootsMs += msSince(t0);
        const double ease = easeSteps > 0 ? std::min(1.0, double(m.step + 1) / easeSteps) : 1.0;
        m.substep(interpolate(from, target, t), dt, ease, progress);
        ++m.step;
        ++m.stats.steps;
        m.time += dt;
    }
    m.root = target;
    ++m.frame;
    ++m.stats.frames;
    m.stats.totalMs += msSince(tFrame);
}

// One substep: the hair-hair grid from the start-of-substep state, then, pack by pack in one
// parallel pass (nothing couples strands within a substep once the grid is built), forces and
// prediction, shape, follow-the-leader with collisions, velocities. The stage times are taken
// per pack and thread and scaled so that they add up to the pass's wall time.
void Solver::Impl::substep(const RigidTransform& rootT, double dt, double ease,
                           Progress* progress) {
    const SimParams& P = params;
    SubstepConsts c;
    c.rootT = rootT;
    c.dt = dt;
    c.ease = ease;
    c.tNow = time + dt;
    c.hairHair = P.hairHair && (P.hairFriction > 0 || P.hairRepulsion > 0);
    c.collide = colliders && !colliders->empty();
    if (c.collide) {
        colliderQuery = ColliderQuery(*colliders);
        std::vector<Box3d> boxes(colliders->size());
        for (size_t i = 0; i < boxes.size(); ++i) boxes[i] = worldBounds((*colliders)[i]);
        colliderQuery.setBounds(boxes, margin);
    }
    c.dragFactor = 1.0 / (1.0 + P.drag * dt);
    c.keep = std::pow(P.damping, 1.0 / P.substeps);
    c.dftl = P.constraintIterations == 0;
    const int chainIters = P.constraintIterations;
    c.shape = globalWeight > 0 || bend || chainIters > 0;
    c.local = bend || chainIters > 0;
    ShapeStep& st = c.step;
    st.rootRotation = rootT.rotation;
    st.bend = bend;
    st.damped = bend && bendDamping > 0;
    st.alphaTilde = bendAlphaTilde;
    st.gamma = bendAlphaTilde * bendDamping * dt;  // alpha beta / dt (Macklin 2016)
    st.invDenominator1 = 1.0 / ((1 + st.gamma) * 1.0 + st.alphaTilde);
    st.invDenominator2 = 1.0 / ((1 + st.gamma) * 2.0 + st.alphaTilde);
    st.sweeps = shapeIterations;
    st.chainIterations = chainIters;

    // Hair-hair grid from the state at the start of the substep.
    auto t0 = Clock::now();
    if (c.hairHair) {
        bool grew = false;
        arena->execute([&] { grew = grid.build(x, vOut, gridCell, maxSpeed, int64_t(2) << 20); });
        if (grew && progress)
            progress->warn("sim: hair-hair grid cell enlarged to " +
                           std::to_string(grid.cell() * mpu) + " m to fit the groom's bounds");
        stats.gridCells = grid.nodeCount();
    }
    stats.hairHairMs += msSince(t0);

    t0 = Clock::now();
    std::atomic<int64_t> stageNs[4] = {};
    std::atomic<int64_t> contacts{0};
    forPacks([&](size_t j, PackScratch& scratch) {
        const ShapePack& pk = packs[j];
        const ShapeWork w = scratch.bind(pk.points);
        const auto c0 = Clock::now();
        predictPack(pk, w, scratch, c);
        const auto c1 = Clock::now();
        if (c.shape) shapePackStage(pk, w, c);
        const auto c2 = Clock::now();
        const int64_t n = followPack(pk, w, scratch, c);
        const auto c3 = Clock::now();
        velocityPack(pk, w, scratch, c);
        const auto c4 = Clock::now();
        auto ns = [](Clock::duration d) {
            return int64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(d).count());
        };
        stageNs[0].fetch_add(ns(c1 - c0), std::memory_order_relaxed);
        stageNs[1].fetch_add(ns(c2 - c1), std::memory_order_relaxed);
        stageNs[2].fetch_add(ns(c3 - c2), std::memory_order_relaxed);
        stageNs[3].fetch_add(ns(c4 - c3), std::memory_order_relaxed);
        if (n) contacts.fetch_add(n, std::memory_order_relaxed);
    });
    const double wall = msSince(t0);
    double sum = 0;
    for (auto& t : stageNs) sum += double(t.load());
    const double scale = sum > 0 ? wall / sum : 0;
    stats.predictMs += double(stageNs[0].load()) * scale;
    stats.shapeMs += double(stageNs[1].load()) * scale;
    stats.projectMs += double(stageNs[2].load()) * scale;
    stats.velocityMs += double(stageNs[3].load()) * scale;
    stats.contacts += contacts.load();
}

// 1-2. Roots, forces, prediction: velocities into v, predicted positions into w.p (and, for
// the bend damping, the start-of-substep segments into w.cur).
void Solver::Impl::predictPack(const ShapePack& pk, const ShapeWork& w, PackScratch& sc,
                               const SubstepConsts& c) {
    // Constants in locals and restrict pointers: the stores below cannot alias them.
    const double dt = c.dt, dragFactor = c.dragFactor, maxSp = maxSpeed, turb = turbulence;
    const Vec3d g = gravity, wnd = wind;
    const bool hh = c.hairHair;
    const Vec3d* __restrict X = x.data();
    Vec3d* __restrict V = v.data();
    Lane8* __restrict Pw = w.p;
    const uint32_t np = pk.points;
    if (!pk.full) {
        std::fill(w.p, w.p + 3 * np, Lane8{});
        if (c.step.damped) std::fill(w.cur, w.cur + 3 * np, Lane8{});
    }
    for (uint32_t l = 0; l < pk.lanes; ++l) {
        const uint32_t a = offsets[pk.first + l], b = offsets[pk.first + l + 1];
        if (a == b) continue;
        setP(Pw, 0, l, c.rootT.apply(rest[a]));
        sc.corr[l] = Vec3d();
        for (uint32_t i = a + 1; i < b; ++i) {
            Vec3d vi = V[i] + g * dt;
            Vec3d air = wnd;
            if (turb > 0)
                air += turbulenceField(X[i] * mpu, c.tNow, params.turbulenceFrequency) * turb;
            vi = air + (vi - air) * dragFactor;
            if (hh) {
                double rho;
                Vec3d gv, grad;
                grid.sample(X[i], &rho, &gv, &grad);
                if (rho > 1e-9) {
                    vi += (gv - vi) * hairFrictionStep;
                    if (hairRepulsion > 0) {
                        // Move down the density gradient at up to hairRepulsion; the relative
                        // density change per cell sets how fast.
                        const Vec3d rel = grad * (grid.cell() / (rho + 1.0));
                        const double rl = length(rel);
                        if (rl > 1e-12) {
                            const Vec3d dir = rel / -rl;
                            const double want = hairRepulsion * std::min(1.0, rl);
                            const double along = dot(vi, dir);
                            if (along < want) vi += dir * (want - along);
                        }
                    }
                }
            }
            vi = clampLength(vi, maxSp);
            V[i] = vi;
            setP(Pw, i - a, l, X[i] + vi * dt);
        }
        if (c.step.damped)
            for (uint32_t i = a + 1; i < b; ++i) setP(w.cur, i - a, l, X[i] - X[i - 1]);
    }
}

// 3. Shape: global pull toward the carried rest pose, then sweeps of local constraints in the
// parent segment's frame, both compliant (XPBD), each sweep followed by the mass-weighted
// length projection (the scheme is described above ShapePack).
void Solver::Impl::shapePackStage(const ShapePack& pk, const ShapeWork& wIn,
                                  const SubstepConsts& c) {
    if (globalWeight > 0)
        for (uint32_t l = 0; l < pk.lanes; ++l) {
            const uint32_t a = offsets[pk.first + l], b = offsets[pk.first + l + 1];
            for (uint32_t k = 1; k < b - a; ++k) {
                const Vec3d q = getP(wIn.p, k, l);
                setP(wIn.p, k, l, q + (c.rootT.apply(rest[a + k]) - q) * globalWeight);
            }
        }
    if (!c.local || pk.points < 2) return;
    ShapeWork w = wIn;
    w.restSeg = packRestSeg.data() + 3 * pk.restBase;
    w.restLen = packRestLen.data() + pk.restBase;
    w.invRestLen = packInvRestLen.data() + pk.restBase;
    shapeKernel(pk, w, c.step);
}

// The particle placed at rest length `L` from its parent along its segment, before collisions.
// Fallback direction for a particle that landed on its parent: the old segment, then the rest
// segment carried by the root (each tried only when needed).
Vec3d Solver::Impl::freePosition(const Lane8* Pp, uint32_t pt, uint32_t l, double L, const Vec3d* X, uint32_t i,
                                 const RigidTransform& rootT) const {
    const Vec3d parent = getP(Pp, pt - 1, l);
    const Vec3d seg = getP(Pp, pt, l) - parent;
    const double segLen = length(seg);
    if (segLen > 1e-30) return parent + seg * (L / segLen);
    Vec3d dir = normalizedOr(X[i] - X[i - 1], Vec3d());
    if (dir == Vec3d()) dir = normalizedOr(rootT.applyVector(restSeg[i]), Vec3d(0, -1, 0));
    return parent + dir * L;
}

// 4. Follow-the-leader with collision response inside the sweep. The strands of a pack go
// point by point side by side: each strand's chain is sequential, eight of them overlap.
// Returns the particles in contact.
int64_t Solver::Impl::followPack(const ShapePack& pk, const ShapeWork& w, PackScratch& sc,
                                 const SubstepConsts& c) {
    Lane8* __restrict Pp = w.p;
    const RigidTransform rootT = c.rootT;
    const bool collide = c.collide;
    const Vec3d* __restrict X = x.data();
    const double* __restrict RL = restLen.data();
    Vec3d* __restrict corrOut = sc.corr.data();
    int32_t* __restrict contactOf = sc.contactWhich.data();
    int64_t contacts = 0;
    uint32_t first[kPackLanes], count[kPackLanes];
    for (uint32_t l = 0; l < pk.lanes; ++l) {
        first[l] = offsets[pk.first + l];
        count[l] = offsets[pk.first + l + 1] - first[l];
        contactOf[l] = -1;
    }
    static_assert(kPackLanes <= ColliderQuery::kBatch, "one batch of collider queries per pack point");
    // Each point's first collider query, for the pack's lanes together (ColliderQuery::batch(),
    // AVX2): the same answers as one at a time.
    Vec3d qFirst[kPackLanes], nFirst[kPackLanes];
    double dFirst[kPackLanes];
    int wFirst[kPackLanes], slot[kPackLanes];
    for (uint32_t pt = 1; pt < pk.points; ++pt) {
        int asked = 0;
        for (uint32_t l = 0; l < pk.lanes; ++l) {
            slot[l] = -1;
            if (pt >= count[l]) continue;
            const uint32_t i = first[l] + pt;
            const double L = RL[i];
            if (collide && L > 0) {
                slot[l] = asked;
                qFirst[asked++] = freePosition(Pp, pt, l, L, X, i, rootT);
            }
        }
        if (asked > 0) colliderQuery.batch(qFirst, size_t(asked), dFirst, nFirst, wFirst);
        for (uint32_t l = 0; l < pk.lanes; ++l) {
            if (pt >= count[l]) continue;
            const uint32_t i = first[l] + pt;
            const size_t e = size_t(pt) * kPackLanes + l;
            const Vec3d parent = getP(Pp, pt - 1, l);
            const double L = RL[i];
            const Vec3d before = getP(Pp, pt, l);
            Vec3d q = slot[l] >= 0 ? qFirst[slot[l]] : freePosition(Pp, pt, l, L, X, i, rootT);
            const Vec3d qFree = q;
            contactOf[e] = -1;
            if (collide) {
                const bool eased = c.ease < 1 && !easing.empty() && easing[i];
                const double w = eased ? c.ease : 1.0;
                // Project onto the part of the length sphere about the parent that lies outside
                // the collider's tangent plane (offset by the margin); repeat for curvature.
                const int tries = L > 0 ? (eased ? 1 : 6) : 0;
                for (int k = 0; k < tries; ++k) {
                    Vec3d n;
                    int which;
                    double d;
                    if (k == 0) {
                        d = dFirst[slot[l]];
                        n = nFirst[slot[l]];
                        which = wFirst[slot[l]];
                    } else {
                        d = colliderQuery(q, &n, &which);
                    }
                    if (!(d < margin)) {
                        if (k == 0 && eased) easing[i] = 0;  // out: an ordinary point again
                        break;
                    }
                    contactOf[e] = which;
                    sc.contactN[e] = n;
                    const Vec3d onPlane = q + n * ((margin - d) * w);
                    const double h = dot(n, onPlane - parent) / L;  // needed cos(u, n)
                    const Vec3d u = (q - parent) / L;
                    if (h >= 1) { q = parent + n * L; continue; }   // parent itself is too deep
                    Vec3d ut = u - n * dot(u, n);
                    if (lengthSquared(ut) < 1e-24)
                        ut = cross(n, std::fabs(n.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 0, 1));
                    ut = normalizedOr(ut, Vec3d(1, 0, 0));
                    const double hh = std::max(h, -1.0);
                    // Nudge a hair past the plane so the next query sees it outside.
                    const double cosU = std::min(1.0, hh + 1e-9);
                    q = parent + (ut * std::sqrt(std::max(0.0, 1 - cosU * cosU)) + n * cosU) * L;
                }
                if (contactOf[e] >= 0) {
                    ++contacts;
                    sc.contactPush[e] = std::max(0.0, dot(q - qFree, sc.contactN[e])) / c.dt;
                }
            }
            setP(Pp, pt, l, q);
            corrOut[e] = q - before;
        }
    }
    return contacts;
}

// 5. Velocities, damping, contact friction; the state moves to the new positions.
void Solver::Impl::velocityPack(const ShapePack& pk, const ShapeWork& w, const PackScratch& sc,
                                const SubstepConsts& c) {
    const double dt = c.dt, invDt = 1.0 / c.dt, keep = c.keep, mu = params.friction;
    const double maxSp = maxSpeed;
    const bool dftl = c.dftl;
    Vec3d* __restrict X = x.data();
    Vec3d* __restrict V = v.data();
    Vec3d* __restrict VO = vOut.data();
    const Lane8* __restrict Pw = w.p;
    const int32_t* __restrict contactOf = sc.contactWhich.data();
    for (uint32_t l = 0; l < pk.lanes; ++l) {
        const uint32_t a = offsets[pk.first + l], cnt = offsets[pk.first + l + 1] - a;
        if (cnt == 0) continue;
        const Vec3d pa = getP(Pw, 0, l);
        VO[a] = (pa - X[a]) * invDt;
        V[a] = VO[a];
        X[a] = pa;
        Vec3d parentV = V[a];  // the parent's new velocity, carried along the strand
        for (uint32_t k = 1; k < cnt; ++k) {
            const uint32_t i = a + k;
            const size_t e = size_t(k) * kPackLanes + l;
            const Vec3d pi = getP(Pw, k, l);
            const Vec3d moved = (pi - X[i]) * invDt;
            Vec3d vi = moved;
            // Pure DFTL: what FTL gave the child, the parent loses (with the mass-weighted
            // projection first, FTL's correction is round-off or a collider's push).
            if (dftl && k + 1 < cnt) vi -= sc.corr[e + kPackLanes] * invDt;
            if (contactOf[e] >= 0) {
                const Vec3d& n = sc.contactN[e];
                const Vec3d vc = colliders->surfaceVelocity(contactOf[e], pi, dt);
                const Vec3d rel = vi - vc;
                const double vn = dot(rel, n);
                Vec3d vt = rel - n * vn;
                const double vtl = length(vt);
                // Coulomb: the tangential speed lost is at most mu times the normal speed
                // the push removed (approach speed), whatever the substep.
                const double jn = sc.contactPush[e] + std::max(0.0, -vn);
                if (vtl > 1e-300) vt *= std::max(0.0, 1.0 - mu * jn / vtl);
                // Normal component: move with the surface (no bounce, no launch).
                vi = vc + vt;
            }
            // Damping: velocity relative to the parent keeps a fraction s_damping per frame.
            if (keep < 1) vi = parentV + (vi - parentV) * keep;
            parentV = clampLength(vi, maxSp);
            V[i] = parentV;
            VO[i] = clampLength(moved, maxSp);
            X[i] = pi;
        }
    }
}

const std::vector<Vec3d>& Solver::positions() const { return mImpl->x; }
const std::vector<Vec3d>& Solver::velocities() const { return mImpl->vOut; }
void Solver::positionsFloat(std::vector<Vec3f>& out) const {
    out.resize(mImpl->x.size());
    for (size_t i = 0; i < out.size(); ++i) out[i] = Vec3f(mImpl->x[i]);
}
const std::vector<uint32_t>& Solver::offsets() const { return mImpl->offsets; }
size_t Solver::strandCount() const { return mImpl->strands(); }
size_t Solver::pointCount() const { return mImpl->x.size(); }
const std::vector<double>& Solver::restLengths() const { return mImpl->restLen; }
const RigidTransform& Solver::rootTransform() const { return mImpl->root; }
int64_t Solver::frame() const { return mImpl->frame; }
double Solver::time() const { return mImpl->time; }
const SimParams& Solver::params() const { return mImpl->params; }
const SolverStats& Solver::stats() const { return mImpl->stats; }
void Solver::resetStats() { mImpl->stats = SolverStats(); }

}  // namespace hairsr
