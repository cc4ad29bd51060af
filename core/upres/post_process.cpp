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

#include "core/base/error.h"
#include "core/base/progress.h"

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

/// Places point i at rest length from its parent: direction from the parent to `target`.
inline Vec3d placeOnRay(const Vec3d& parent, const Vec3d& target, const Vec3d& fallback, double len) {
    return parent + normalizedOr(target - parent, fallback) * len;
}

/// Pushes a point out to SDF >= margin with a few gradient steps; returns true when moved.
bool pushOut(Vec3d& p, const SignedDistance& sdf, double margin) {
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
};

/// One strand: follow-the-leader, with collision handling per particle when `sdf` is given.
StrandPass projectStrand(Vec3f* pts, const float* rest, uint32_t n, const SignedDistance* sdf, double margin,
                         double tolerance, double lipschitz) {
    StrandPass out;
    if (n < 2) return out;
    Vec3d parent(pts[0]);
    Vec3d prevDir = normalizedOr(Vec3d(pts[1]) - parent, Vec3d(0, 0, 1));
    // A lower bound of the signed distance at the last placed sample (-inf: none). A sample
    // placed at rest length `len` from it has at least that minus lipschitz * len (plus the
    // float rounding of the stored parent): when that is already beyond the margin the sample
    // would not be pushed, and its queries are skipped (it moves exactly as with them).
    double bound = -1e300;
    const bool canSkip = rest && sdf && lipschitz > 0;
    for (uint32_t i = 1; i < n; ++i) {
        const double len = rest ? double(rest[i]) : distance(Vec3d(pts[i]), Vec3d(pts[i - 1]));
        Vec3d p = rest ? placeOnRay(parent, Vec3d(pts[i]), prevDir, len) : Vec3d(pts[i]);
        if (canSkip) {
            const double slack = 1e-6 * (1.0 + len + std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)}));
            const double lower = bound - lipschitz * (len + slack);
            if (lower > margin) {
                bound = lower;
                if (len > 0) prevDir = normalizedOr(p - parent, prevDir);
                pts[i] = Vec3f(p);
                const double L = distance(Vec3d(pts[i]), parent);
                out.maxLengthError = std::max(out.maxLengthError, len > 0 ? std::fabs(L - len) / len : L);
                parent = Vec3d(pts[i]);
                continue;
            }
        }
        if (sdf) {
            double d = 0;
            bool known = false;  // d is the distance at the final p
            for (int k = 0; k < 8; ++k) {
                // Most samples are outside: ask for the distance alone. Once a sample was found
                // inside, its next check asks for the gradient at once (a level set computes it
                // from the same corner values), saving a query per push. A SignedDistance
                // returns the same distance with or without the normal.
                Vec3d nrm;
                d = (*sdf)(p, k > 0 ? &nrm : nullptr);
                known = true;
                if (!(d < margin)) break;
                if (k == 0) d = (*sdf)(p, &nrm);
                if (k == 0) ++out.pushed;
                nrm = normalizedOr(nrm, Vec3d(0, 0, 1));
                Vec3d q = p + nrm * (margin - d);
                if (!rest) { pushOut(p, *sdf, margin); known = false; break; }
                Vec3d nq;
                (*sdf)(q, &nq);
                p = placeAbovePlane(parent, p, q, normalizedOr(nq, nrm), len, prevDir);
                known = false;
            }
            if (!known) d = (*sdf)(Vec3d(Vec3f(p)), nullptr);
            bound = d;
            out.minDistance = std::min(out.minDistance, d);
            if (d < margin - tolerance) ++out.inside;
        }
        if (len > 0) prevDir = normalizedOr(p - parent, prevDir);
        pts[i] = Vec3f(p);
        if (rest) {
            const double L = distance(Vec3d(pts[i]), parent);
            out.maxLengthError = std::max(out.maxLengthError, len > 0 ? std::fabs(L - len) / len : L);
        }
        parent = Vec3d(pts[i]);  // follow the stored (float) point so lengths hold as stored
    }
    return out;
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
    forStrands(offsets.size() - 1, [&](size_t s) {
        (void)projectStrand(positions.data() + offsets[s], restLengths.data() + offsets[s],
                            offsets[s + 1] - offsets[s], nullptr, 0, 0, 0);
    });
}

size_t collisionProjection(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                           const SignedDistance& sdf, double margin) {
    checkLayout(positions, offsets, nullptr, "collision projection");
    if (!sdf) return 0;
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

PostProcessReport postProcess(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                              const std::vector<float>& restLengths, const SignedDistance* sdf,
                              const PostProcessOptions& options, Progress* progress) {
    options.validate();
    PostProcessReport rep;
    rep.lengthsRun = options.lengths && !restLengths.empty();
    rep.collisionsRun = options.collisions && sdf && *sdf;
    checkLayout(positions, offsets, rep.lengthsRun ? &restLengths : nullptr, "post-process");
    if (rep.lengthsRun)
        for (size_t i = 0; i < restLengths.size(); ++i)
            if (!(restLengths[i] >= 0 && std::isfinite(restLengths[i])))
                throw ValueError("post-process: rest length of point " + std::to_string(i) +
                                 " is negative or not finite");
    for (size_t i = 0; i < positions.size(); ++i)
        if (!isFinite(positions[i]))
            throw ValueError("post-process: point " + std::to_string(i) + " is not finite");
    const size_t n = offsets.size() - 1;
    if (!rep.lengthsRun && !rep.collisionsRun) return rep;
    const SignedDistance* query = rep.collisionsRun ? sdf : nullptr;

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
    auto lengthsHold = [&](double err) { return err <= options.lengthTolerance; };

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
    rep.converged = false;
    for (int it = 0; it < options.maxIterations; ++it) {
        checkCancelled(progress);
        StrandPass total = tbb::parallel_reduce(
            tbb::blocked_range<size_t>(0, n, 64), StrandPass{},
            [&](const tbb::blocked_range<size_t>& r, StrandPass acc) {
                for (size_t k = r.begin(); k != r.end(); ++k) {
                    const size_t s = order ? (*order)[k] : k;
                    StrandPass one = projectStrand(positions.data() + offsets[s],
                                                   rep.lengthsRun ? restLengths.data() + offsets[s] : nullptr,
                                                   offsets[s + 1] - offsets[s], query, options.margin,
                                                   options.collisionTolerance, options.sdfLipschitz);
                    acc.pushed += one.pushed;
                    acc.inside += one.inside;
                    acc.minDistance = std::min(acc.minDistance, one.minDistance);
                    acc.maxLengthError = std::max(acc.maxLengthError, one.maxLengthError);
                }
                return acc;
            },
            [](StrandPass a, const StrandPass& b) {
                a.pushed += b.pushed;
                a.inside += b.inside;
                a.minDistance = std::min(a.minDistance, b.minDistance);
                a.maxLengthError = std::max(a.maxLengthError, b.maxLengthError);
                return a;
            });
        rep.samplesPushed += total.pushed;
        rep.iterations = it + 1;
        // The pass measured what it left: each sample was placed after its parent, so its
        // length and signed distance are final for this pass.
        rep.maxLengthError = rep.lengthsRun ? total.maxLengthError : 0;
        if (query) {
            rep.minSignedDistance = total.minDistance;
            rep.samplesInside = total.inside;
        }
        bool ok = (!rep.lengthsRun || lengthsHold(rep.maxLengthError)) &&
                  (!query || rep.minSignedDistance >= options.margin - options.collisionTolerance);
        reportProgress(progress, "post-process", it + 1, options.maxIterations);
        if (ok) { rep.converged = true; break; }
    }
    if (!rep.converged && query) {
        rep.samplesPushed += collisionProjection(positions, offsets, *query, options.margin);
        const StrandPass left = measureDistances();
        rep.minSignedDistance = left.minDistance;
        rep.samplesInside = left.inside;
        if (rep.lengthsRun) rep.maxLengthError = maxLengthError(positions, offsets, restLengths);
    }
    return rep;
}

}  // namespace hairsr
