// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/upres/post_process.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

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

/// A lower bound of the signed distance at `p` that is cheaper than asking it: none for a
/// SignedDistance, the boxes and block minima of a ColliderQuery.
inline double lowerBoundOf(const SignedDistance&, const Vec3d&) { return -1e300; }
inline double lowerBoundOf(const ColliderQuery& q, const Vec3d& p) { return q.lowerBound(p); }

/// True when asking a signed distance for its normal costs about nothing more than the distance:
/// a ColliderQuery computes the gradient from the corner values the distance reads.
template <typename Sdf>
constexpr bool kNormalIsCheap = std::is_same_v<Sdf, ColliderQuery>;

/// What every strand of a pass shares.
template <typename Sdf>
struct PassSettings {
    const Sdf* sdf = nullptr;  ///< null: lengths only
    double margin = 0, tolerance = 0, lipschitz = 0;
    double lengthTolerance = 1;  ///< relative; a pass holds when every segment is within it
    int maxPasses = 1;           ///< passes over a strand until it holds
};

/// One strand walked root to tip: follow-the-leader, with collision handling per particle when
/// there is a signed distance. A strand's samples depend on each other (each is placed from its
/// parent), and a sample pushed out of a collider is a long chain of queries, square roots and
/// divisions that the processor must wait on. So a sample is placed in stages (begin(), then
/// query() and lift() while it is inside, then finish()), and projectStrands() runs each stage
/// for several strands in turn: their chains are independent and overlap in the processor. Each
/// strand is computed exactly as it would be alone, so the order changes no bit.
template <typename Sdf>
class StrandWalker {
public:
    enum class Stage { Query, Lift, Finish };

    void start(Vec3f* pts, const float* rest, uint32_t n) {
        mPts = pts;
        mRest = rest;
        mN = n;
        mI = 1;
        mOut = StrandPass{};
        if (n < 2) { mI = n; return; }
        mParent = Vec3d(pts[0]);
        mPrevDir = normalizedOr(Vec3d(pts[1]) - mParent, Vec3d(0, 0, 1));
        mBound = -1e300;
    }
    bool done() const { return mI >= mN; }
    const StrandPass& result() const { return mOut; }
    Stage stage() const { return mStage; }

    /// Places sample mI on the ray from its parent; decides whether it needs a query.
    void begin(const PassSettings<Sdf>& ps) {
        if (place(ps)) bound(ps, lowerBoundOf(*ps.sdf, mP));
    }
    /// begin() up to the collider's own lower bound: true when it needs it (at point()).
    bool place(const PassSettings<Sdf>& ps) {
        const uint32_t i = mI;
        const Sdf* sdf = ps.sdf;
        const double margin = ps.margin;
        mLen = mRest ? double(mRest[i]) : distance(Vec3d(mPts[i]), Vec3d(mPts[i - 1]));
        mP = mRest ? placeOnRay(mParent, Vec3d(mPts[i]), mPrevDir, mLen) : Vec3d(mPts[i]);
        mQueried = false;
        mStage = Stage::Finish;
        if (!sdf) return false;
        // mBound: a lower bound of the signed distance at the last placed sample (-inf: none).
        // A sample placed at rest length `len` from it has at least that minus lipschitz * len
        // (plus the float rounding of the stored parent): when that is already beyond the
        // margin the sample would not be pushed, and its queries are skipped (it moves exactly
        // as with them). Else the collider's own cheap bound may tell (ColliderQuery: bounding
        // boxes, block minima).
        if (mRest && ps.lipschitz > 0) {
            const double slack =
                1e-6 * (1.0 + mLen + std::max({std::fabs(mP.x), std::fabs(mP.y), std::fabs(mP.z)}));
            const double lower = mBound - ps.lipschitz * (mLen + slack);
            if (lower > margin) { mBound = lower; return false; }
        }
        return true;
    }
    /// The rest of begin(), given the collider's lower bound at point().
    void bound(const PassSettings<Sdf>& ps, double lower) {
        if (lower > ps.margin) { mBound = lower; return; }
        mQueried = true;
        mK = 0;
        mKnown = false;
        mStage = Stage::Query;
    }
    /// The sample being placed (what begin()'s lower bound and query() ask about).
    const Vec3d& point() const { return mP; }
    /// The pushed-out point that lift() asks about.
    const Vec3d& liftPoint() const { return mQ; }

    /// Asks the signed distance at the sample; inside the margin, finds the point pushed out.
    void query(const PassSettings<Sdf>& ps) {
        const Sdf& sdf = *ps.sdf;
        const double margin = ps.margin;
        // Most samples are outside: ask for the distance alone (unless the normal comes for
        // free). Once a sample was found inside, its next check asks for the gradient at once
        // (a level set computes it from the same corner values), saving a query per push. A
        // signed distance returns the same distance with or without the normal.
        const int k = mK;
        Vec3d nrm;
        mD = sdf(mP, k > 0 || kNormalIsCheap<Sdf> ? &nrm : nullptr);
        if (kNormalIsCheap<Sdf>) return queried(ps, mD, nrm);
        mKnown = true;
        if (!(mD < margin)) { mStage = Stage::Finish; return; }
        if (k == 0) mD = sdf(mP, &nrm);
        queried(ps, mD, nrm);
    }
    /// The rest of query() given the distance `d` and the normal `nrm` at point().
    void queried(const PassSettings<Sdf>& ps, double d, const Vec3d& nrm) {
        const Sdf& sdf = *ps.sdf;
        const double margin = ps.margin;
        mD = d;
        mKnown = true;
        if (!(mD < margin)) { mStage = Stage::Finish; return; }
        if (mK == 0) ++mOut.pushed;
        mNormal = normalizedOr(nrm, Vec3d(0, 0, 1));
        mQ = mP + mNormal * (margin - mD);
        if (!mRest) {
            pushOut(mP, sdf, margin);
            mKnown = false;
            mStage = Stage::Finish;
            return;
        }
        mStage = Stage::Lift;
    }

    /// Lifts the sample above the plane of the pushed-out point, keeping its rest length.
    void lift(const PassSettings<Sdf>& ps) {
        Vec3d nq;
        (*ps.sdf)(mQ, &nq);
        lifted(nq);
    }
    /// The rest of lift() given the normal `nq` at liftPoint().
    void lifted(const Vec3d& nq) {
        mP = placeAbovePlane(mParent, mP, mQ, normalizedOr(nq, mNormal), mLen, mPrevDir);
        mKnown = false;
        mStage = ++mK < 8 ? Stage::Query : Stage::Finish;
    }

    /// Stores the sample and records what it left.
    void finish(const PassSettings<Sdf>& ps) {
        const uint32_t i = mI++;
        const Vec3d p = mP;
        if (mQueried) {
            if (!mKnown) mD = (*ps.sdf)(Vec3d(roundToFloat(p)), nullptr);
            mBound = mD;
            mOut.minDistance = std::min(mOut.minDistance, mD);
            if (mD < ps.margin - ps.tolerance) ++mOut.inside;
        }
        if (mLen > 0) mPrevDir = normalizedOr(p - mParent, mPrevDir);
        // Follow the stored (float) point so that lengths hold as stored. roundToFloat(): GCC
        // 12 would otherwise go on with the unrounded x and y here (core/base/vec.h).
        const Vec3f s = roundToFloat(p);
        mPts[i] = s;
        if (mRest) {
            const double L = distance(Vec3d(s), mParent);
            mOut.maxLengthError = std::max(mOut.maxLengthError, mLen > 0 ? std::fabs(L - mLen) / mLen : L);
        }
        mParent = Vec3d(s);
    }

private:
    Vec3f* mPts = nullptr;
    const float* mRest = nullptr;
    uint32_t mN = 0, mI = 0;
    Vec3d mParent, mPrevDir;
    double mBound = -1e300;
    StrandPass mOut;
    // The sample being placed.
    Stage mStage = Stage::Finish;
    double mLen = 0, mD = 0;
    Vec3d mP, mQ, mNormal;
    int mK = 0;
    bool mQueried = false, mKnown = false;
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

/// Strands `strand(k)` for k in [begin, end), kLanes at a time, each stage of a sample run for
/// every lane in turn (StrandWalker); returns their total. A strand whose pass left a sample
/// inside the margin or a segment off its rest length gets another pass, up to ps.maxPasses
/// (each strand is independent, so one that holds is not walked again). `rest` may be null (no
/// length projection).
template <typename Sdf, typename StrandOf>
StrandPass projectStrands(size_t begin, size_t end, StrandOf&& strand, std::vector<Vec3f>& positions,
                          const std::vector<uint32_t>& offsets, const float* rest, const PassSettings<Sdf>& ps) {
    using Walker = StrandWalker<Sdf>;
    constexpr int kLanes = 8;
    Walker lane[kLanes];
    bool live[kLanes];
    size_t strandOf[kLanes];
    int passes[kLanes];
    size_t pushed[kLanes];
    StrandPass total;
    size_t next = begin;
    auto startOn = [&](int l, size_t s) {
        lane[l].start(positions.data() + offsets[s], rest ? rest + offsets[s] : nullptr, offsets[s + 1] - offsets[s]);
    };
    auto load = [&](int l) {
        while (next < end) {
            const size_t s = strand(next++);
            startOn(l, s);
            strandOf[l] = s;
            passes[l] = 1;
            pushed[l] = 0;
            if (!lane[l].done()) return true;
        }
        return false;
    };
    int active = 0;
    for (int l = 0; l < kLanes; ++l) active += (live[l] = load(l));
    // A ColliderQuery answers the lanes' questions of one stage together (batch(), AVX2).
    constexpr bool kBatched = std::is_same_v<Sdf, ColliderQuery>;
    static_assert(!kBatched || kLanes <= int(ColliderQuery::kBatch));
    int ask[kLanes];
    Vec3d at[kLanes], nrm[kLanes];
    double dist[kLanes];
    while (active > 0) {
        if constexpr (kBatched) {
            int n = 0;
            for (int l = 0; l < kLanes; ++l)
                if (live[l] && lane[l].place(ps)) { ask[n] = l; at[n++] = lane[l].point(); }
            if (n > 0) ps.sdf->lowerBounds(at, size_t(n), dist);
            for (int k = 0; k < n; ++k) lane[ask[k]].bound(ps, dist[k]);
            // The lanes at `stage`, each with the point it asks about, answered in one batch.
            auto askAt = [&](typename Walker::Stage stage) {
                int m = 0;
                for (int l = 0; l < kLanes; ++l)
                    if (live[l] && lane[l].stage() == stage) {
                        ask[m] = l;
                        at[m++] = stage == Walker::Stage::Query ? lane[l].point() : lane[l].liftPoint();
                    }
                if (m > 0) ps.sdf->batch(at, size_t(m), dist, nrm);
                return m;
            };
            for (bool busy = true; busy;) {
                n = askAt(Walker::Stage::Query);
                for (int k = 0; k < n; ++k) lane[ask[k]].queried(ps, dist[k], nrm[k]);
                const int lifting = askAt(Walker::Stage::Lift);
                for (int k = 0; k < lifting; ++k) lane[ask[k]].lifted(nrm[k]);
                busy = n > 0 || lifting > 0;
            }
        } else {
            for (int l = 0; l < kLanes; ++l)
                if (live[l]) lane[l].begin(ps);
            for (bool busy = true; busy;) {
                busy = false;
                for (int l = 0; l < kLanes; ++l)
                    if (live[l] && lane[l].stage() == Walker::Stage::Query) { lane[l].query(ps); busy = true; }
                for (int l = 0; l < kLanes; ++l)
                    if (live[l] && lane[l].stage() == Walker::Stage::Lift) { lane[l].lift(ps); busy = true; }
            }
        }
        for (int l = 0; l < kLanes; ++l) {
            if (!live[l]) continue;
            lane[l].finish(ps);
            if (!lane[l].done()) continue;
            // The pass measured what it left: each sample was placed after its parent, so its
            // length and signed distance are final for this pass.
            StrandPass one = lane[l].result();
            pushed[l] += one.pushed;
            one.converged = (!rest || one.maxLengthError <= ps.lengthTolerance) &&
                            (!ps.sdf || one.minDistance >= ps.margin - ps.tolerance);
            if (!one.converged && passes[l] < ps.maxPasses) {
                ++passes[l];
                startOn(l, strandOf[l]);
                continue;
            }
            one.pushed = pushed[l];
            one.passes = passes[l];
            accumulate(total, one);
            if (!load(l)) { live[l] = false; --active; }
        }
    }
    return total;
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

void lengthProjection(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                      const std::vector<float>& restLengths) {
    checkLayout(positions, offsets, &restLengths, "length projection");
    PassSettings<SignedDistance> ps;  // one pass: every segment at its rest length
    tbb::parallel_for(tbb::blocked_range<size_t>(0, offsets.size() - 1, 64), [&](const tbb::blocked_range<size_t>& r) {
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
    const StrandPass total = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, 64), StrandPass{},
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
