// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/upres/post_process.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/collide/collider_query.h"

namespace hairsr {

void PostProcessOptions::validate() const {
    if (!(margin >= 0 && std::isfinite(margin)))
        throw ValueError("post-process: margin must be >= 0 scene units, got " + std::to_string(margin));
    if (!(lengthTolerance > 0 && lengthTolerance < 1))
        throw ValueError("post-process: lengthTolerance must be in (0, 1) (relative), got " +
                         std::to_string(lengthTolerance));
    if (!(collisionTolerance >= 0 && std::isfinite(collisionTolerance)))
        throw ValueError("post-process: collisionTolerance must be >= 0 scene units");
    if (!(sdfLipschitz >= 0 && std::isfinite(sdfLipschitz)))
        throw ValueError("post-process: sdfLipschitz must be >= 0 (0 = query every sample), got " +
                         std::to_string(sdfLipschitz));
    if (maxIterations < 1 || maxIterations > 100)
        throw ValueError("post-process: maxIterations must be 1..100, got " + std::to_string(maxIterations));
}

std::vector<uint32_t> uniformOffsets(size_t strands, uint32_t samples) {
    std::vector<uint32_t> o(strands + 1);
    for (size_t s = 0; s <= strands; ++s) o[s] = uint32_t(s * samples);
    return o;
}

namespace {

void checkLayout(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                 const std::vector<float>* restLengths, const char* what) {
    if (offsets.empty() || offsets.front() != 0 || offsets.back() != positions.size())
        throw ValueError(std::string(what) + ": strand offsets do not match " +
                         std::to_string(positions.size()) + " positions");
    for (size_t s = 0; s + 1 < offsets.size(); ++s)
        if (offsets[s + 1] < offsets[s])
            throw ValueError(std::string(what) + ": strand " + std::to_string(s) + " has a negative point count");
    if (restLengths && restLengths->size() != positions.size())
        throw ValueError(std::string(what) + ": " + std::to_string(restLengths->size()) +
                         " rest lengths for " + std::to_string(positions.size()) + " points");
}

template <typename Fn>
void forStrands(size_t n, Fn&& fn) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t s = r.begin(); s != r.end(); ++s) fn(s);
    });
}

/// The smallest i < n with bad(i), or n: in parallel, the same answer on any thread count.
template <typename Bad>
size_t firstIndexWhere(size_t n, Bad&& bad) {
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 1 << 14), n,
        [&](const tbb::blocked_range<size_t>& r, size_t first) {
            for (size_t i = r.begin(); i != r.end() && i < first; ++i)
                if (bad(i)) return i;
            return first;
        },
        [](size_t a, size_t b) { return std::min(a, b); });
}

/// Places point i at rest length from its parent: direction from the parent to `target`.
inline Vec3d placeOnRay(const Vec3d& parent, const Vec3d& target, const Vec3d& fallback, double len) {
    return parent + normalizedOr(target - parent, fallback) * len;
}

/// Pushes a point out to SDF >= margin with a few gradient steps; returns true when moved.
template <typename Sdf>
bool pushOut(Vec3d& p, const Sdf& sdf, double margin) {
    bool moved = false;
    for (int k = 0; k < 4; ++k) {
        // Distance first: the gradient (costly for a level set) only for points inside.
        if (!(sdf(p, nullptr) < margin)) break;
        Vec3d n;
        double d = sdf(p, &n);
        if (!(d < margin)) break;
        n = normalizedOr(n, Vec3d(0, 0, 1));
        // Aim a hair beyond the margin so that round-off leaves the point outside.
        p += n * ((margin - d) + 1e-7 * (1.0 + std::fabs(margin - d)));
        moved = true;
    }
    return moved;
}

/// The point at distance `len` from `parent`, as close in direction to `p` as possible, that lies
/// on or above the plane through `q` with normal `n` (q: a point pushed out to the margin, n: the
/// SDF gradient there). For a convex collider that plane supports the margin-offset body, so the
/// result is outside it while the segment keeps its rest length exactly.
Vec3d placeAbovePlane(const Vec3d& parent, const Vec3d& p, const Vec3d& q, const Vec3d& n, double len,
                      const Vec3d& fallback) {
    Vec3d d = normalizedOr(p - parent, fallback);
    const double h = dot(parent - q, n);               // parent's height above the plane
    const double eps = 1e-7 * (1.0 + len);
    double sinD = dot(d, n);
    if (h + len * sinD >= eps) return parent + d * len;  // already above
    double sinT = std::clamp((eps - h) / std::max(len, 1e-300), -1.0, 1.0);
    double cosT = std::sqrt(std::max(0.0, 1 - sinT * sinT));
    Vec3d t = d - n * sinD;
    if (length(t) < 1e-12) {  // straight down the normal: any tangent direction
        Vec3d axis = std::fabs(n.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 1, 0);
        t = cross(n, axis);
    }
    t = normalizedOr(t, Vec3d(1, 0, 0));
    return parent + (t * cosT + n * sinT) * len;
}

/// What one pass over a strand found: samples pushed, and the state it left behind (the
/// smallest signed distance of its non-root samples, the largest relative length error), so
/// that convergence needs no second sweep of signed-distance queries.
struct StrandPass {
    size_t pushed = 0;
    size_t inside = 0;  ///< samples left with a signed distance below `margin - tolerance`
    double minDistance = 1e300;
    double maxLengthError = 0;
    int passes = 0;          ///< passes run (the most over strands, in a total)
    bool converged = true;   ///< lengths and collisions hold (for every strand, in a total)
};

/// What every strand of a pass shares.
template <typename Sdf>
struct PassSettings {
    const Sdf* sdf = nullptr;  ///< null: lengths only
    double margin = 0, tolerance = 0, lipschitz = 0;
    double lengthTolerance = 1;  ///< relative; a pass holds when every segment is within it
    int maxPasses = 1;           ///< passes over a strand until it holds
};

/// Adds one strand's pass to a running total.
inline void accumulate(StrandPass& acc, const StrandPass& one) {
    acc.pushed += one.pushed;
    acc.inside += one.inside;
    acc.minDistance = std::min(acc.minDistance, one.minDistance);
    acc.maxLengthError = std::max(acc.maxLengthError, one.maxLengthError);
    acc.passes = std::max(acc.passes, one.passes);
    acc.converged = acc.converged && one.converged;
}

/// How a pass asks its signed distance for a list of points. A ColliderQuery answers a list at
/// once (batch(), lowerBounds(): four points at a time in AVX2) and computes the normal from the
/// values the distance reads; a SignedDistance is asked point by point, the distance alone first.
template <typename Sdf>
struct Ask;

template <>
struct Ask<ColliderQuery> {
    static constexpr bool kLowerBound = true;
    static void lowerBounds(const ColliderQuery& q, const Vec3d* p, size_t n, double* out) { q.lowerBounds(p, n, out); }
    /// The distance and the normal at each point (the normal comes from the same corner values).
    static void distances(const ColliderQuery& q, const Vec3d* p, const int*, size_t n, double, double* d,
                          Vec3d* normal) {
        q.batch(p, n, d, normal);
    }
    static void normals(const ColliderQuery& q, const Vec3d* p, size_t n, double* scratch, Vec3d* normal) {
        q.batch(p, n, scratch, normal);
    }
};

template <>
struct Ask<SignedDistance> {
    static constexpr bool kLowerBound = false;
    static void lowerBounds(const SignedDistance&, const Vec3d*, size_t, double*) {}
    // Most samples are outside: the distance alone, and the gradient (costly for a level set)
    // only for a point inside. A sample already pushed once asks for both at once. A signed
    // distance returns the same distance with or without the normal.
    static void distances(const SignedDistance& sdf, const Vec3d* p, const int* k, size_t n, double margin,
                          double* d, Vec3d* normal) {
        for (size_t j = 0; j < n; ++j) {
            d[j] = sdf(p[j], k[j] > 0 ? &normal[j] : nullptr);
            if (k[j] == 0 && d[j] < margin) d[j] = sdf(p[j], &normal[j]);
        }
    }
    static void normals(const SignedDistance& sdf, const Vec3d* p, size_t n, double*, Vec3d* normal) {
        for (size_t j = 0; j < n; ++j) (void)sdf(p[j], &normal[j]);
    }
};

#if defined(__x86_64__) || defined(__i386__)
#define HAIRSR_FRONT_AVX2 1
#endif

std::atomic<bool> gVectorOn{true};  // setPostProcessVectorized()

/// The AVX2 path of StrandFront, where the processor has it and it is on.
/// (The processor check is ColliderQuery's: the same AVX2 the batched queries use.)
bool frontVectorized() { return ColliderQuery::vectorized() && gVectorOn.load(std::memory_order_relaxed); }

/// Up to kFront strands walked root to tip together: follow-the-leader, with collision handling
/// per particle when there is a signed distance. A strand's samples depend on each other (each
/// is placed from its parent), and each sample is a chain of square roots and divisions that the
/// processor must wait on; strands are independent. So each lane holds one strand, its state
/// laid out lane by lane (structure of arrays), and each stage of a sample runs for every lane:
/// placing a sample on the ray from its parent and storing it run four lanes at a time in AVX2
/// registers, the same operations in the same order as the scalar code (no fused multiply-add,
/// so every rounding is the same), and the signed-distance questions of a stage go to the
/// collider as one list. A lane whose strand is done takes the next one. Each strand is computed
/// exactly as it would be alone, so the order and the lanes change no bit.
template <typename Sdf>
class StrandFront {
public:
    static constexpr int kFront = 64;

    StrandFront(const PassSettings<Sdf>& ps, std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                const float* rest)
        : mPs(ps), mPositions(positions.data()), mOffsets(offsets.data()), mRestAll(rest), mVector(frontVectorized()) {}

    /// Strands `strand(k)` for k in [begin, end); returns their total. A strand whose pass left a
    /// sample inside the margin or a segment off its rest length gets another pass, up to
    /// ps.maxPasses (each strand is independent, so one that holds is not walked again).
    template <typename StrandOf>
    StrandPass run(size_t begin, size_t end, StrandOf&& strandOf) {
        StrandPass total;
        size_t next = begin;
        auto load = [&](int l) {
            while (next < end) {
                const size_t s = strandOf(next++);
                if (mOffsets[s + 1] - mOffsets[s] < 2) continue;  // nothing to place
                mStrand[l] = s;
                mPasses[l] = 1;
                mPushedAll[l] = 0;
                start(l);
                return true;
            }
            return false;
        };
        int active = 0;
        for (int l = 0; l < kFront; ++l) {
            mLive[l] = load(l);
            active += mLive[l];
            if (!mLive[l]) idle(l);
        }
        while (active > 0) {
            int lanes = kFront;  // one past the last live lane
            while (lanes > 0 && !mLive[lanes - 1]) --lanes;
            const int groups = (lanes + 3) / 4;
            for (int g = 0; g < groups; ++g) placeGroup(g);
            if (mPs.sdf) collide(lanes);
            for (int g = 0; g < groups; ++g) finishGroup(g);
            for (int l = 0; l < lanes; ++l) {
                if (!mLive[l] || mI[l] < mN[l]) continue;
                // The pass measured what it left: each sample was placed after its parent, so its
                // length and signed distance are final for this pass.
                StrandPass one;
                one.pushed = mPushed[l];
                one.inside = mInside[l];
                one.minDistance = mMinD[l];
                one.maxLengthError = mMaxErr[l];
                mPushedAll[l] += one.pushed;
                one.converged = (!mRestAll || one.maxLengthError <= mPs.lengthTolerance) &&
                                (!mPs.sdf || one.minDistance >= mPs.margin - mPs.tolerance);
                if (!one.converged && mPasses[l] < mPs.maxPasses) {
                    ++mPasses[l];
                    start(l);
                    continue;
                }
                one.pushed = mPushedAll[l];
                one.passes = mPasses[l];
                accumulate(total, one);
                if (!load(l)) {
                    mLive[l] = false;
                    idle(l);
                    --active;
                }
            }
        }
        return total;
    }

private:
    /// Lane l at the root of its strand, for a new pass.
    void start(int l) {
        const uint32_t o = mOffsets[mStrand[l]];
        mPts[l] = mPositions + o;
        mRest[l] = mRestAll ? mRestAll + o : nullptr;
        mN[l] = mOffsets[mStrand[l] + 1] - o;
        mI[l] = 1;
        const Vec3d root(mPts[l][0]);
        const Vec3d dir = normalizedOr(Vec3d(mPts[l][1]) - root, Vec3d(0, 0, 1));
        mParX[l] = root.x, mParY[l] = root.y, mParZ[l] = root.z;
        mDirX[l] = dir.x, mDirY[l] = dir.y, mDirZ[l] = dir.z;
        mBound[l] = -1e300;
        mPushed[l] = 0;
        mInside[l] = 0;
        mMinD[l] = 1e300;
        mMaxErr[l] = 0;
    }
    /// A lane with no strand: the vector stages read a harmless point for it and store nothing.
    void idle(int l) {
        static const Vec3f zero[2] = {};
        static const float one[2] = {1.0f, 1.0f};
        mPts[l] = const_cast<Vec3f*>(zero);
        mRest[l] = mRestAll ? one : nullptr;
        mN[l] = 2;
        mI[l] = 1;
        mParX[l] = mParY[l] = mParZ[l] = 0;
        mDirX[l] = mDirY[l] = 0, mDirZ[l] = 1;
        mBound[l] = -1e300;
    }

    // --- Placing: the sample on the ray from its parent (lengths), and whether to ask about it.

    /// Sample mI[l] of lane l placed, as the scalar expressions have it; sets mNeed[l] when the
    /// collider must be asked (no Lipschitz bound proves it beyond the margin).
    void placeLane(int l) {
        const uint32_t i = mI[l];
        const Vec3d parent(mParX[l], mParY[l], mParZ[l]);
        const Vec3d target(mPts[l][i]);
        double len;
        Vec3d p;
        if (mRest[l]) {
            len = double(mRest[l][i]);
            p = placeOnRay(parent, target, Vec3d(mDirX[l], mDirY[l], mDirZ[l]), len);
        } else {
            len = distance(target, parent);  // parent: the stored sample before, in double
            p = target;
        }
        mLen[l] = len;
        mPX[l] = p.x, mPY[l] = p.y, mPZ[l] = p.z;
        mNeed[l] = mPs.sdf != nullptr && mLive[l];
        // mBound: a lower bound of the signed distance at the last placed sample (-inf: none).
        // A sample placed at rest length `len` from it has at least that minus lipschitz * len
        // (plus the float rounding of the stored parent): when that is already beyond the margin
        // the sample would not be pushed, and its queries are skipped (it moves exactly as with
        // them). Else the collider's own cheap bound may tell (ColliderQuery: bounding boxes,
        // block minima).
        if (mNeed[l] && mRest[l] && mPs.lipschitz > 0) {
            const double slack = 1e-6 * (1.0 + len + std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}));
            const double lower = mBound[l] - mPs.lipschitz * (len + slack);
            if (lower > mPs.margin) {
                mBound[l] = lower;
                mNeed[l] = false;
            }
        }
    }
#if HAIRSR_FRONT_AVX2
    __attribute__((target("avx2"))) void placeGroupAvx2(int g);
    __attribute__((target("avx2"))) void finishGroupAvx2(int g);
#endif
    void placeGroup(int g) {
#if HAIRSR_FRONT_AVX2
        if (mVector) return placeGroupAvx2(g);
#endif
        for (int l = 4 * g; l < 4 * g + 4; ++l) placeLane(l);
    }

    // --- Collisions: the lanes that need it, their questions asked as lists.

    void collide(int lanes) {
        const double margin = mPs.margin;
        const Sdf& sdf = *mPs.sdf;
        int n = 0;
        for (int l = 0; l < lanes; ++l) {
            mQueried[l] = false;
            if (mNeed[l]) { mList[n] = l; mAt[n++] = Vec3d(mPX[l], mPY[l], mPZ[l]); }
        }
        if (n == 0) return;
        if constexpr (Ask<Sdf>::kLowerBound) {
            Ask<Sdf>::lowerBounds(sdf, mAt, size_t(n), mDist);
            int m = 0;
            for (int j = 0; j < n; ++j) {
                const int l = mList[j];
                if (mDist[j] > margin) { mBound[l] = mDist[j]; continue; }
                mList[m] = l;
                mAt[m++] = mAt[j];
            }
            n = m;
        }
        for (int j = 0; j < n; ++j) {
            const int l = mList[j];
            mQueried[l] = true;
            mKnown[l] = false;
            mK[l] = 0;
        }
        // Rounds: the lanes still inside are asked again after each lift, at most 8 times.
        while (n > 0) {
            for (int j = 0; j < n; ++j) mKs[j] = mK[mList[j]];
            Ask<Sdf>::distances(sdf, mAt, mKs, size_t(n), margin, mDist, mNrm);
            int lifting = 0;
            for (int j = 0; j < n; ++j) {
                const int l = mList[j];
                const double d = mDist[j];
                mD[l] = d;
                mKnown[l] = true;
                if (!(d < margin)) continue;
                if (mK[l] == 0) ++mPushed[l];
                const Vec3d normal = normalizedOr(mNrm[j], Vec3d(0, 0, 1));
                const Vec3d p(mPX[l], mPY[l], mPZ[l]);
                if (!mRest[l]) {
                    // Collisions alone: the sample pushed out along the gradient.
                    Vec3d q = p;
                    pushOut(q, sdf, margin);
                    mPX[l] = q.x, mPY[l] = q.y, mPZ[l] = q.z;
                    mKnown[l] = false;
                    continue;
                }
                mNormal[l] = normal;
                mQ[l] = p + normal * (margin - d);
                mList[lifting] = l;
                mAt[lifting++] = mQ[l];
            }
            if (lifting == 0) break;
            // Lifts: the sample above the plane of its pushed-out point, at its rest length.
            Ask<Sdf>::normals(sdf, mAt, size_t(lifting), mDist, mNrm);
            n = 0;
            for (int j = 0; j < lifting; ++j) {
                const int l = mList[j];
                const Vec3d parent(mParX[l], mParY[l], mParZ[l]);
                const Vec3d p = placeAbovePlane(parent, Vec3d(mPX[l], mPY[l], mPZ[l]), mQ[l],
                                                normalizedOr(mNrm[j], mNormal[l]), mLen[l],
                                                Vec3d(mDirX[l], mDirY[l], mDirZ[l]));
                mPX[l] = p.x, mPY[l] = p.y, mPZ[l] = p.z;
                mKnown[l] = false;
                if (++mK[l] < 8) { mList[n] = l; mAt[n++] = p; }
            }
        }
        // What a queried sample left: its distance (asked once more where the last move was not
        // followed by a question), the smallest over the strand, the samples left too close.
        for (int l = 0; l < lanes; ++l) {
            if (!mQueried[l]) continue;
            const Vec3d p(mPX[l], mPY[l], mPZ[l]);
            if (!mKnown[l]) mD[l] = sdf(Vec3d(roundToFloat(p)), nullptr);
            mBound[l] = mD[l];
            mMinD[l] = std::min(mMinD[l], mD[l]);
            if (mD[l] < margin - mPs.tolerance) ++mInside[l];
        }
    }

    // --- Finishing: the sample stored, the state moved on to it.

    void finishLane(int l) {
        const Vec3d p(mPX[l], mPY[l], mPZ[l]);
        const Vec3d parent(mParX[l], mParY[l], mParZ[l]);
        const double len = mLen[l];
        if (len > 0) {
            const Vec3d dir = normalizedOr(p - parent, Vec3d(mDirX[l], mDirY[l], mDirZ[l]));
            mDirX[l] = dir.x, mDirY[l] = dir.y, mDirZ[l] = dir.z;
        }
        // Follow the stored (float) point so that lengths hold as stored. roundToFloat(): GCC 12
        // would otherwise go on with the unrounded x and y here (core/base/vec.h).
        const Vec3f s = roundToFloat(p);
        if (mLive[l]) mPts[l][mI[l]] = s;
        if (mRest[l]) {
            const double L = distance(Vec3d(s), parent);
            mMaxErr[l] = std::max(mMaxErr[l], len > 0 ? std::fabs(L - len) / len : L);
        }
        mParX[l] = double(s.x), mParY[l] = double(s.y), mParZ[l] = double(s.z);
        mI[l] += mLive[l];  // an idle lane stays at its harmless point
    }
    void finishGroup(int g) {
#if HAIRSR_FRONT_AVX2
        if (mVector) return finishGroupAvx2(g);
#endif
        for (int l = 4 * g; l < 4 * g + 4; ++l) finishLane(l);
    }

    const PassSettings<Sdf>& mPs;
    Vec3f* mPositions;
    const uint32_t* mOffsets;
    const float* mRestAll;
    bool mVector;  // placeGroupAvx2() and finishGroupAvx2()
    // The strand of each lane.
    Vec3f* mPts[kFront];
    const float* mRest[kFront];
    uint32_t mN[kFront], mI[kFront];
    size_t mStrand[kFront], mPushedAll[kFront], mPushed[kFront], mInside[kFront];
    int mPasses[kFront], mK[kFront];
    bool mLive[kFront], mNeed[kFront], mQueried[kFront], mKnown[kFront];
    // Lane by lane: the parent (the stored sample before), the direction of the segment before,
    // the lower bound of the distance at the parent, the sample being placed and its length,
    // what the pass measured.
    alignas(32) double mParX[kFront], mParY[kFront], mParZ[kFront];
    alignas(32) double mDirX[kFront], mDirY[kFront], mDirZ[kFront];
    alignas(32) double mBound[kFront], mLen[kFront], mD[kFront];
    alignas(32) double mPX[kFront], mPY[kFront], mPZ[kFront];
    alignas(32) double mMinD[kFront], mMaxErr[kFront];
    Vec3d mQ[kFront], mNormal[kFront];
    // A stage's questions: the lanes, their points, the answers.
    int mList[kFront], mKs[kFront];
    Vec3d mAt[kFront], mNrm[kFront];
    double mDist[kFront];
};

#if HAIRSR_FRONT_AVX2
namespace front {
using V = __m256d;
__attribute__((target("avx2"))) inline V add(V a, V b) { return _mm256_add_pd(a, b); }
__attribute__((target("avx2"))) inline V sub(V a, V b) { return _mm256_sub_pd(a, b); }
__attribute__((target("avx2"))) inline V mul(V a, V b) { return _mm256_mul_pd(a, b); }
__attribute__((target("avx2"))) inline V div(V a, V b) { return _mm256_div_pd(a, b); }
__attribute__((target("avx2"))) inline V set1(double v) { return _mm256_set1_pd(v); }
/// m ? b : a, lane by lane.
__attribute__((target("avx2"))) inline V pick(V a, V b, V m) { return _mm256_blendv_pd(a, b, m); }
/// dot(a, b) = a.x * b.x + a.y * b.y + a.z * b.z, left to right.
__attribute__((target("avx2"))) inline V dot3(V ax, V ay, V az, V bx, V by, V bz) {
    return add(add(mul(ax, bx), mul(ay, by)), mul(az, bz));
}
__attribute__((target("avx2"))) inline V absv(V a) { return _mm256_andnot_pd(set1(-0.0), a); }
/// The floats at lanes' points, as doubles.
__attribute__((target("avx2"))) inline void loadPoints(Vec3f* const* pts, const uint32_t* i, V& x, V& y, V& z) {
    const Vec3f &a = pts[0][i[0]], &b = pts[1][i[1]], &c = pts[2][i[2]], &d = pts[3][i[3]];
    x = _mm256_cvtps_pd(_mm_setr_ps(a.x, b.x, c.x, d.x));
    y = _mm256_cvtps_pd(_mm_setr_ps(a.y, b.y, c.y, d.y));
    z = _mm256_cvtps_pd(_mm_setr_ps(a.z, b.z, c.z, d.z));
}
}  // namespace front

template <typename Sdf>
__attribute__((target("avx2"))) void StrandFront<Sdf>::placeGroupAvx2(int g) {
    using namespace front;
    const int l0 = 4 * g;
    // Lanes with and without rest lengths never mix in one pass (all or none have them).
    V tx, ty, tz;
    loadPoints(mPts + l0, mI + l0, tx, ty, tz);
    // The lanes' strands lie apart in memory (spatial order): ask for their next samples' cache
    // lines now, as no hardware prefetcher follows 64 strands at once.
    for (int k = 0; k < 4; ++k) {
        _mm_prefetch(reinterpret_cast<const char*>(mPts[l0 + k] + mI[l0 + k] + 8), _MM_HINT_T0);
        if (mRestAll) _mm_prefetch(reinterpret_cast<const char*>(mRest[l0 + k] + mI[l0 + k] + 16), _MM_HINT_T0);
    }
    const V px = _mm256_load_pd(mParX + l0), py = _mm256_load_pd(mParY + l0), pz = _mm256_load_pd(mParZ + l0);
    V len, ox, oy, oz;
    if (mRestAll) {
        // placeOnRay(): parent + normalizedOr(target - parent, prevDir) * len.
        len = _mm256_cvtps_pd(_mm_setr_ps(mRest[l0][mI[l0]], mRest[l0 + 1][mI[l0 + 1]], mRest[l0 + 2][mI[l0 + 2]],
                                          mRest[l0 + 3][mI[l0 + 3]]));
        const V vx = sub(tx, px), vy = sub(ty, py), vz = sub(tz, pz);
        const V l = _mm256_sqrt_pd(dot3(vx, vy, vz, vx, vy, vz));
        const V ok = _mm256_cmp_pd(l, set1(1e-30), _CMP_GT_OQ);
        const V dx = pick(_mm256_load_pd(mDirX + l0), div(vx, l), ok);
        const V dy = pick(_mm256_load_pd(mDirY + l0), div(vy, l), ok);
        const V dz = pick(_mm256_load_pd(mDirZ + l0), div(vz, l), ok);
        ox = add(px, mul(dx, len)), oy = add(py, mul(dy, len)), oz = add(pz, mul(dz, len));
    } else {
        // distance(target, parent) = length(target - parent); the sample stays where it is.
        const V vx = sub(tx, px), vy = sub(ty, py), vz = sub(tz, pz);
        len = _mm256_sqrt_pd(dot3(vx, vy, vz, vx, vy, vz));
        ox = tx, oy = ty, oz = tz;
    }
    _mm256_store_pd(mLen + l0, len);
    _mm256_store_pd(mPX + l0, ox);
    _mm256_store_pd(mPY + l0, oy);
    _mm256_store_pd(mPZ + l0, oz);
    bool need = mPs.sdf != nullptr;
    if (need && mRestAll && mPs.lipschitz > 0) {
        // 1e-6 * (1.0 + len + max(|x|, |y|, |z|)); lower = bound - lipschitz * (len + slack).
        const V m = _mm256_max_pd(_mm256_max_pd(absv(ox), absv(oy)), absv(oz));
        const V slack = mul(set1(1e-6), add(add(set1(1.0), len), m));
        const V b = _mm256_load_pd(mBound + l0);
        const V lower = sub(b, mul(set1(mPs.lipschitz), add(len, slack)));
        const V far = _mm256_cmp_pd(lower, set1(mPs.margin), _CMP_GT_OQ);
        _mm256_store_pd(mBound + l0, pick(b, lower, far));
        const int farMask = _mm256_movemask_pd(far);
        for (int k = 0; k < 4; ++k) mNeed[l0 + k] = mLive[l0 + k] && !(farMask >> k & 1);
        return;
    }
    for (int k = 0; k < 4; ++k) mNeed[l0 + k] = need && mLive[l0 + k];
}

template <typename Sdf>
__attribute__((target("avx2"))) void StrandFront<Sdf>::finishGroupAvx2(int g) {
    using namespace front;
    const int l0 = 4 * g;
    const V x = _mm256_load_pd(mPX + l0), y = _mm256_load_pd(mPY + l0), z = _mm256_load_pd(mPZ + l0);
    const V px = _mm256_load_pd(mParX + l0), py = _mm256_load_pd(mParY + l0), pz = _mm256_load_pd(mParZ + l0);
    const V len = _mm256_load_pd(mLen + l0);
    const V positive = _mm256_cmp_pd(len, set1(0.0), _CMP_GT_OQ);
    {
        // len > 0: prevDir = normalizedOr(p - parent, prevDir).
        const V vx = sub(x, px), vy = sub(y, py), vz = sub(z, pz);
        const V l = _mm256_sqrt_pd(dot3(vx, vy, vz, vx, vy, vz));
        const V ok = _mm256_and_pd(positive, _mm256_cmp_pd(l, set1(1e-30), _CMP_GT_OQ));
        _mm256_store_pd(mDirX + l0, pick(_mm256_load_pd(mDirX + l0), div(vx, l), ok));
        _mm256_store_pd(mDirY + l0, pick(_mm256_load_pd(mDirY + l0), div(vy, l), ok));
        _mm256_store_pd(mDirZ + l0, pick(_mm256_load_pd(mDirZ + l0), div(vz, l), ok));
    }
    // The stored float point, and the parent moved on to it.
    const __m128 fx = _mm256_cvtpd_ps(x), fy = _mm256_cvtpd_ps(y), fz = _mm256_cvtpd_ps(z);
    const V sx = _mm256_cvtps_pd(fx), sy = _mm256_cvtps_pd(fy), sz = _mm256_cvtps_pd(fz);
    alignas(16) float ax[4], ay[4], az[4];
    _mm_store_ps(ax, fx);
    _mm_store_ps(ay, fy);
    _mm_store_ps(az, fz);
    for (int k = 0; k < 4; ++k)
        if (mLive[l0 + k]) mPts[l0 + k][mI[l0 + k]] = Vec3f(ax[k], ay[k], az[k]);
    if (mRestAll) {
        // L = distance(Vec3d(s), parent); error = len > 0 ? |L - len| / len : L.
        const V vx = sub(sx, px), vy = sub(sy, py), vz = sub(sz, pz);
        const V L = _mm256_sqrt_pd(dot3(vx, vy, vz, vx, vy, vz));
        const V err = pick(L, div(absv(sub(L, len)), len), positive);
        const V worst = _mm256_load_pd(mMaxErr + l0);
        // std::max(worst, err) = worst < err ? err : worst.
        _mm256_store_pd(mMaxErr + l0, pick(worst, err, _mm256_cmp_pd(worst, err, _CMP_LT_OQ)));
    }
    _mm256_store_pd(mParX + l0, sx);
    _mm256_store_pd(mParY + l0, sy);
    _mm256_store_pd(mParZ + l0, sz);
    for (int k = 0; k < 4; ++k) mI[l0 + k] += mLive[l0 + k];
}
#endif

/// The grain of the parallel loops over strands that projectStrands() walks.
constexpr size_t kStrandsPerTask = 256;

/// Strands `strand(k)` for k in [begin, end) (StrandFront); returns their total. `rest` may be
/// null (no length projection).
template <typename Sdf, typename StrandOf>
StrandPass projectStrands(size_t begin, size_t end, StrandOf&& strand, std::vector<Vec3f>& positions,
                          const std::vector<uint32_t>& offsets, const float* rest, const PassSettings<Sdf>& ps) {
    StrandFront<Sdf> front(ps, positions, offsets, rest);
    return front.run(begin, end, strand);
}

/// Every non-root sample with a signed distance below `margin` pushed out (pushOut()).
template <typename Sdf>
size_t pushOutAll(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets, const Sdf& sdf,
                  double margin) {
    std::atomic<size_t> pushed{0};
    forStrands(offsets.size() - 1, [&](size_t s) {
        size_t local = 0;
        for (uint32_t i = offsets[s] + 1; i < offsets[s + 1]; ++i) {
            Vec3d p(positions[i]);
            if (pushOut(p, sdf, margin)) { positions[i] = Vec3f(p); ++local; }
        }
        pushed += local;
    });
    return pushed;
}

/// Spreads the low 10 bits of v so that there are two zero bits between each.
inline uint32_t spreadBits10(uint32_t v) {
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x030000ffu;
    v = (v | (v << 8)) & 0x0300f00fu;
    v = (v | (v << 4)) & 0x030c30c3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

/// Strand indices sorted by the Morton code of their roots: strands next to each other in this
/// order lie next to each other on the scalp, so their samples ask the signed distance about the
/// same neighbourhood one after the other and find its voxels in the cache (at 100k strands a
/// level set does not fit in the cache; in file order each query missed it). Each strand is
/// processed independently, so the order changes no result.
}  // namespace

std::vector<uint32_t> spatialOrder(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets) {
    checkLayout(positions, offsets, nullptr, "spatial order");
    const size_t n = offsets.size() - 1;
    Box3d box;
    for (size_t s = 0; s < n; ++s)
        if (offsets[s + 1] > offsets[s]) box.extend(Vec3d(positions[offsets[s]]));
    std::vector<std::pair<uint32_t, uint32_t>> keyed(n);
    const Vec3d lo = box.empty() ? Vec3d() : box.min;
    const Vec3d size = box.empty() ? Vec3d(1, 1, 1) : box.size();
    const double extent = std::max({size.x, size.y, size.z, 1e-30});
    for (size_t s = 0; s < n; ++s) {
        uint32_t key = 0;
        if (offsets[s + 1] > offsets[s]) {
            const Vec3d q = (Vec3d(positions[offsets[s]]) - lo) * (1023.0 / extent);
            auto cell = [](double x) { return uint32_t(std::clamp(x, 0.0, 1023.0)); };
            key = spreadBits10(cell(q.x)) | (spreadBits10(cell(q.y)) << 1) | (spreadBits10(cell(q.z)) << 2);
        }
        keyed[s] = {key, uint32_t(s)};
    }
    std::sort(keyed.begin(), keyed.end());
    std::vector<uint32_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
    return order;
}

bool postProcessVectorized() { return frontVectorized(); }
void setPostProcessVectorized(bool on) { gVectorOn.store(on); }

void lengthProjection(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                      const std::vector<float>& restLengths) {
    checkLayout(positions, offsets, &restLengths, "length projection");
    PassSettings<SignedDistance> ps;  // one pass: every segment at its rest length
    tbb::parallel_for(tbb::blocked_range<size_t>(0, offsets.size() - 1, kStrandsPerTask), [&](const tbb::blocked_range<size_t>& r) {
        (void)projectStrands(r.begin(), r.end(), [](size_t k) { return k; }, positions, offsets, restLengths.data(), ps);
    });
}

size_t collisionProjection(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                           const SignedDistance& sdf, double margin) {
    checkLayout(positions, offsets, nullptr, "collision projection");
    if (!sdf) return 0;
    return pushOutAll(positions, offsets, sdf, margin);
}

double maxLengthError(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                      const std::vector<float>& restLengths) {
    checkLayout(positions, offsets, &restLengths, "length error");
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, offsets.size() - 1, 256), 0.0,
        [&](const tbb::blocked_range<size_t>& r, double worst) {
            for (size_t s = r.begin(); s != r.end(); ++s)
                for (uint32_t i = offsets[s] + 1; i < offsets[s + 1]; ++i) {
                    double L = distance(Vec3d(positions[i]), Vec3d(positions[i - 1]));
                    double L0 = restLengths[i];
                    worst = std::max(worst, L0 > 0 ? std::fabs(L - L0) / L0 : L);
                }
            return worst;
        },
        [](double a, double b) { return std::max(a, b); });
}

namespace {

/// postProcess() for any signed distance callable as `(*sdf)(p, normal)`; `hasSdf`: it is set
/// (a SignedDistance may be empty).
template <typename Sdf>
PostProcessReport postProcessWith(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                                  const std::vector<float>& restLengths, const Sdf* sdf, bool hasSdf,
                                  const PostProcessOptions& options, Progress* progress) {
    options.validate();
    PostProcessReport rep;
    rep.lengthsRun = options.lengths && !restLengths.empty();
    rep.collisionsRun = options.collisions && sdf && hasSdf;
    checkLayout(positions, offsets, rep.lengthsRun ? &restLengths : nullptr, "post-process");
    if (rep.lengthsRun) {
        const size_t bad = firstIndexWhere(restLengths.size(), [&](size_t i) {
            return !(restLengths[i] >= 0 && std::isfinite(restLengths[i]));
        });
        if (bad < restLengths.size())
            throw ValueError("post-process: rest length of point " + std::to_string(bad) + " is negative or not finite");
    }
    const size_t bad = firstIndexWhere(positions.size(), [&](size_t i) { return !isFinite(positions[i]); });
    if (bad < positions.size()) throw ValueError("post-process: point " + std::to_string(bad) + " is not finite");
    const size_t n = offsets.size() - 1;
    if (!rep.lengthsRun && !rep.collisionsRun) return rep;
    const Sdf* query = rep.collisionsRun ? sdf : nullptr;

    // The state left behind: smallest signed distance and samples still too close.
    auto measureDistances = [&]() {
        return tbb::parallel_reduce(
            tbb::blocked_range<size_t>(0, n, 64), StrandPass{},
            [&](const tbb::blocked_range<size_t>& r, StrandPass acc) {
                for (size_t s = r.begin(); s != r.end(); ++s)
                    for (uint32_t i = offsets[s] + 1; i < offsets[s + 1]; ++i) {
                        const double d = (*query)(Vec3d(positions[i]), nullptr);
                        acc.minDistance = std::min(acc.minDistance, d);
                        if (d < options.margin - options.collisionTolerance) ++acc.inside;
                    }
                return acc;
            },
            [](StrandPass a, const StrandPass& b) {
                a.minDistance = std::min(a.minDistance, b.minDistance);
                a.inside += b.inside;
                return a;
            });
    };

    // Only the signed-distance queries profit from a spatial order; lengths alone run in
    // file order (contiguous memory).
    std::vector<uint32_t> own;
    const std::vector<uint32_t>* order = nullptr;
    if (query && options.order) {
        if (options.order->size() != n)
            throw ValueError("post-process: the strand order has " + std::to_string(options.order->size()) +
                             " entries for " + std::to_string(n) + " strands");
        std::vector<uint8_t> seen(n, 0);
        for (uint32_t s : *options.order)
            if (s >= n || seen[s]++)
                throw ValueError("post-process: the strand order is not a permutation (strand " + std::to_string(s) + ")");
        order = options.order;
    } else if (query) {
        own = spatialOrder(positions, offsets);
        order = &own;
    }
    PassSettings<Sdf> ps;
    ps.sdf = query;
    ps.margin = options.margin;
    ps.tolerance = options.collisionTolerance;
    ps.lipschitz = options.sdfLipschitz;
    ps.lengthTolerance = rep.lengthsRun ? options.lengthTolerance : 1e300;
    ps.maxPasses = options.maxIterations;
    checkCancelled(progress);
    // Ranges of a few fronts (StrandFront::kFront strands) each, so that lanes refill.
    const StrandPass total = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, kStrandsPerTask), StrandPass{},
        [&](const tbb::blocked_range<size_t>& r, StrandPass acc) {
            accumulate(acc, projectStrands(
                                r.begin(), r.end(), [&](size_t k) { return order ? size_t((*order)[k]) : k; },
                                positions, offsets, rep.lengthsRun ? restLengths.data() : nullptr, ps));
            return acc;
        },
        [](StrandPass a, const StrandPass& b) {
            accumulate(a, b);
            return a;
        });
    rep.samplesPushed = total.pushed;
    rep.iterations = std::max(1, total.passes);
    rep.maxLengthError = rep.lengthsRun ? total.maxLengthError : 0;
    if (query) {
        rep.minSignedDistance = total.minDistance;
        rep.samplesInside = total.inside;
    }
    rep.converged = total.converged;
    reportProgress(progress, "post-process", 1, 1);
    if (!rep.converged && query) {
        rep.samplesPushed += pushOutAll(positions, offsets, *query, options.margin);
        const StrandPass left = measureDistances();
        rep.minSignedDistance = left.minDistance;
        rep.samplesInside = left.inside;
        if (rep.lengthsRun) rep.maxLengthError = maxLengthError(positions, offsets, restLengths);
    }
    return rep;
}

}  // namespace

PostProcessReport postProcess(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                              const std::vector<float>& restLengths, const SignedDistance* sdf,
                              const PostProcessOptions& options, Progress* progress) {
    return postProcessWith(positions, offsets, restLengths, sdf, sdf && *sdf, options, progress);
}

PostProcessReport postProcess(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                              const std::vector<float>& restLengths, std::nullptr_t,
                              const PostProcessOptions& options, Progress* progress) {
    return postProcess(positions, offsets, restLengths, static_cast<const SignedDistance*>(nullptr), options,
                       progress);
}

PostProcessReport postProcess(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                              const std::vector<float>& restLengths, const ColliderQuery* colliders,
                              const PostProcessOptions& options, Progress* progress) {
    return postProcessWith(positions, offsets, restLengths, colliders, colliders && !colliders->empty(), options,
                           progress);
}

}  // namespace hairsr
