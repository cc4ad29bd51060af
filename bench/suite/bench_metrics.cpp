// SPDX-License-Identifier: GPL-3.0-or-later
#include "bench/suite/bench_metrics.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"
#include "core/pipeline/colliders.h"
#include "io/alembic/curve_cache.h"

namespace hairsr {

namespace fs = std::filesystem;

namespace {

struct Partial {
    explicit Partial(const PositionErrorAccumulator& empty) : pos(empty) {}
    PositionErrorAccumulator pos;
    double lenSum = 0, lenMax = 0;
    uint64_t inside = 0, strandsInside = 0;
    double jitSum = 0;
};

}  // namespace

CacheMetrics compareCaches(const fs::path& cache, const fs::path& reference, const std::vector<double>& restLengths,
                           const SceneDesc* scene, ColliderSet* colliders, const MetricsOptions& options,
                           Progress* progress) {
    CurveCacheReader a(cache);
    const bool self = fs::equivalent(cache, reference);
    std::unique_ptr<CurveCacheReader> bHolder;
    if (!self) bHolder = std::make_unique<CurveCacheReader>(reference);
    const CurveCacheReader& b = self ? a : *bHolder;
    const CurveCacheInfo& ia = a.info();
    const CurveCacheInfo& ib = b.info();
    const std::string pair = cache.string() + " against " + reference.string();
    if (ia.nVertices != ib.nVertices)
        throw ValueError(pair + ": the caches differ in topology (" + std::to_string(ia.nVertices.size()) + " vs " +
                         std::to_string(ib.nVertices.size()) + " curves)");
    if (ia.frames != ib.frames)
        throw ValueError(pair + ": the caches differ in frame count (" + std::to_string(ia.frames) + " vs " +
                         std::to_string(ib.frames) + ")");
    if (restLengths.size() != ia.nVertices.size())
        throw ValueError(pair + ": " + std::to_string(restLengths.size()) + " rest lengths for " +
                         std::to_string(ia.nVertices.size()) + " strands");
    const size_t strands = ia.nVertices.size();
    std::vector<uint32_t> offsets(strands + 1, 0);
    for (size_t s = 0; s < strands; ++s) {
        if (!(restLengths[s] > 0) || !std::isfinite(restLengths[s]))
            throw ValueError(pair + ": strand " + std::to_string(s) + ": rest length must be > 0 scene units");
        offsets[s + 1] = offsets[s] + uint32_t(ia.nVertices[s]);
    }
    const size_t points = offsets.back();
    const bool pen = scene && colliders && !colliders->empty();

    CacheMetrics m;
    m.strands = strands;
    m.points = points;
    m.frames = ia.frames;
    std::vector<Vec3f> x0, x1, x2, ref;  // x2 = frame f, x1 = f-1, x0 = f-2
    const PositionErrorAccumulator empty(restLengths, {}, offsets);
    tbb::enumerable_thread_specific<Partial> parts([&] { return Partial(empty); });
    double lenCount = 0;
    uint64_t jitCount = 0;
    for (int f = 0; f < ia.frames; ++f) {
        checkCancelled(progress);
        std::swap(x0, x1);
        std::swap(x1, x2);
        a.readPositions(f, x2);
        if (!self) b.readPositions(f, ref);
        const std::vector<Vec3f>& r = self ? x2 : ref;
        if (pen) colliders->setTransforms(colliderTransforms(*scene, double(ia.firstFrame + f)));
        const bool jit = f >= 2;
        tbb::parallel_for(tbb::blocked_range<size_t>(0, strands, 256), [&](const tbb::blocked_range<size_t>& rg) {
            Partial& p = parts.local();
            for (size_t s = rg.begin(); s != rg.end(); ++s) {
                const uint32_t o = offsets[s], e = offsets[s + 1];
                const double inv = 1.0 / restLengths[s];
                double len = 0;
                uint32_t in = 0;
                p.pos.addStrand(s, x2.data(), r.data());
                for (uint32_t i = o; i < e; ++i) {
                    if (i > o) len += double(length(x2[i] - x2[i - 1]));
                    if (jit) p.jitSum += double(length(x2[i] - x1[i] * 2.f + x0[i]));
                    if (pen && colliders->signedDistance(Vec3d(x2[i])) < -options.penetrationTolerance) ++in;
                }
                const double le = std::abs(len - restLengths[s]) * inv;
                p.lenSum += le;
                p.lenMax = std::max(p.lenMax, le);
                p.inside += in;
                if (e > o && double(in) > options.insideStrandFraction * double(e - o)) ++p.strandsInside;
            }
        });
        lenCount += double(strands);
        if (jit) jitCount += points;
        reportProgress(progress, "metrics", f + 1, ia.frames);
    }
    Partial t(empty);
    for (const Partial& p : parts) {
        t.pos.merge(p.pos);
        t.lenSum += p.lenSum;
        t.lenMax = std::max(t.lenMax, p.lenMax);
        t.inside += p.inside;
        t.strandsInside += p.strandsInside;
        t.jitSum += p.jitSum;
    }
    const double samples = double(points) * ia.frames;
    if (samples > 0) m.penetration = double(t.inside) / samples;
    const PositionError pe = t.pos.result();
    m.posErrMean = pe.mean;
    m.posErrMeanRel = pe.meanPercent / 100;
    m.posErrMax = pe.max;
    m.posErrP95 = pe.p95;
    if (lenCount > 0) {
        m.lenErrMean = t.lenSum / lenCount;
        m.penetrationStrands = double(t.strandsInside) / lenCount;
    }
    m.lenErrMax = t.lenMax;
    m.jitter = jitCount ? t.jitSum / double(jitCount) : 0;
    return m;
}

}  // namespace hairsr
