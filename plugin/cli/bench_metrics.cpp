// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/bench_metrics.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"
#include "core/pipeline/colliders.h"
#include "io/alembic/curve_cache.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {
constexpr double kHistLo = -9, kHistHi = 3;  // log10 range
constexpr int kPerDecade = 100;
constexpr int kLogBins = int((kHistHi - kHistLo) * kPerDecade);
}  // namespace

LogHistogram::LogHistogram() : mBins(size_t(kLogBins) + 2, 0) {}

void LogHistogram::add(double v) {
    ++mCount;
    if (!(v >= 1e-9)) {  // zero, tiny and NaN values
        ++mBins[0];
        return;
    }
    const int b = int(std::floor((std::log10(v) - kHistLo) * kPerDecade));
    ++mBins[size_t(std::clamp(b, 0, kLogBins) + 1)];
}

void LogHistogram::merge(const LogHistogram& o) {
    for (size_t i = 0; i < mBins.size(); ++i) mBins[i] += o.mBins[i];
    mCount += o.mCount;
}

double LogHistogram::percentile(double q) const {
    if (mCount == 0) return 0;
    const double target = std::clamp(q, 0.0, 1.0) * double(mCount);
    uint64_t cum = 0;
    for (size_t i = 0; i < mBins.size(); ++i) {
        cum += mBins[i];
        if (double(cum) >= target && mBins[i] > 0) {
            if (i == 0) return 0;
            if (i == mBins.size() - 1) return std::pow(10.0, kHistHi);
            // Geometric centre of the bin.
            return std::pow(10.0, kHistLo + (double(i - 1) + 0.5) / kPerDecade);
        }
    }
    return std::pow(10.0, kHistHi);
}

namespace {

struct Partial {
    double errSum = 0, errRelSum = 0, errMax = 0;
    double lenSum = 0, lenMax = 0;
    uint64_t inside = 0, strandsInside = 0;
    double jitSum = 0;
    LogHistogram hist;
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
    tbb::enumerable_thread_specific<Partial> parts;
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
                for (uint32_t i = o; i < e; ++i) {
                    const double err = double(length(x2[i] - r[i]));
                    p.errSum += err;
                    p.errRelSum += err * inv;
                    p.errMax = std::max(p.errMax, err);
                    p.hist.add(err);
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
    Partial t;
    for (const Partial& p : parts) {
        t.errSum += p.errSum;
        t.errRelSum += p.errRelSum;
        t.errMax = std::max(t.errMax, p.errMax);
        t.lenSum += p.lenSum;
        t.lenMax = std::max(t.lenMax, p.lenMax);
        t.inside += p.inside;
        t.strandsInside += p.strandsInside;
        t.jitSum += p.jitSum;
        t.hist.merge(p.hist);
    }
    const double samples = double(points) * ia.frames;
    if (samples > 0) {
        m.posErrMean = t.errSum / samples;
        m.posErrMeanRel = t.errRelSum / samples;
        m.penetration = double(t.inside) / samples;
    }
    m.posErrMax = t.errMax;
    m.posErrP95 = t.hist.percentile(0.95);
    if (m.posErrP95 > m.posErrMax) m.posErrP95 = m.posErrMax;
    if (lenCount > 0) {
        m.lenErrMean = t.lenSum / lenCount;
        m.penetrationStrands = double(t.strandsInside) / lenCount;
    }
    m.lenErrMax = t.lenMax;
    m.jitter = jitCount ? t.jitSum / double(jitCount) : 0;
    return m;
}

}  // namespace hairsr::cli
