// SPDX-License-Identifier: GPL-3.0-or-later
// Position-error evaluation (see evaluate.h).
#include "core/learn/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/base/error.h"
#include "core/base/progress.h"

namespace hairsr {

PositionErrorAccumulator::PositionErrorAccumulator(std::vector<double> restLengths, std::vector<uint8_t> skip,
                                                   uint32_t samples)
    : mLengths(std::move(restLengths)), mSkip(std::move(skip)), mSamples(samples) {
    if (samples < 1) throw ValueError("position error: samples must be >= 1");
}

void PositionErrorAccumulator::add(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt) {
    const size_t n = mLengths.size();
    if (pred.size() != n * mSamples || gt.size() != n * mSamples)
        throw ValueError("position error: " + std::to_string(pred.size()) + " predicted and " + std::to_string(gt.size()) +
                         " reference positions for " + std::to_string(n) + " strands x " + std::to_string(mSamples) +
                         " samples");
    for (size_t s = 0; s < n; ++s) {
        if (!mSkip.empty() && mSkip[s]) continue;
        const double L = std::max(mLengths[s], 1e-12);
        for (uint32_t j = 0; j < mSamples; ++j) {
            const double e = distance(Vec3d(pred[s * mSamples + j]), Vec3d(gt[s * mSamples + j]));
            mErr.push_back(float(e));
            mPct.push_back(float(100.0 * e / L));
        }
    }
}

namespace {
double percentile(std::vector<float> v, double q) {
    if (v.empty()) return 0;
    const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}
}  // namespace

PositionError PositionErrorAccumulator::result() const {
    PositionError r;
    r.samples = int64_t(mErr.size());
    if (mErr.empty()) return r;
    double a = 0, b = 0;
    for (size_t i = 0; i < mErr.size(); ++i) {
        a += mErr[i];
        b += mPct[i];
        r.max = std::max(r.max, double(mErr[i]));
    }
    r.mean = a / double(mErr.size());
    r.meanPercent = b / double(mErr.size());
    r.p95 = percentile(mErr, 0.95);
    r.p95Percent = percentile(mPct, 0.95);
    return r;
}

std::vector<PositionErrorAccumulator> makeAccumulators(const GroomSetup& groom, size_t methods) {
    const StrandSet& d = groom.dense;
    std::vector<double> len(d.strandCount());
    for (size_t s = 0; s < len.size(); ++s) len[s] = d.strandLength(s);
    std::vector<uint8_t> skip = d.isGuide;
    uint32_t P = 0;
    d.uniform(&P);
    return std::vector<PositionErrorAccumulator>(methods, PositionErrorAccumulator(len, skip, P));
}

std::vector<MethodResult> evaluateMethods(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                                          const PairedFrames& frames, const std::vector<EvalMethod>& methods,
                                          std::vector<PositionErrorAccumulator>* acc, Progress* progress) {
    std::vector<PositionErrorAccumulator> local;
    if (!acc) {
        local = makeAccumulators(groom, methods.size());
        acc = &local;
    }
    if (acc->size() != methods.size()) throw ValueError("evaluate: one accumulator per method is needed");
    std::vector<MethodResult> out;
    for (size_t m = 0; m < methods.size(); ++m) {
        DenseFrames dense(scene, groom, colliders, DenseMethod::parse(methods[m].method), methods[m].sr);
        if (methods[m].upres) dense.setUpres(methods[m].upres.get());
        std::vector<double> ms;
        for (size_t f = 1; f < frames.frames(); ++f) {
            checkCancelled(progress);
            const auto t0 = std::chrono::steady_clock::now();
            std::vector<Vec3f> p = dense.make(frames.firstFrame + int(f), frames.guides[f], nullptr, nullptr);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            (*acc)[m].add(p, frames.dense[f]);
        }
        MethodResult r;
        r.label = methods[m].label;
        r.error = (*acc)[m].result();
        if (!ms.empty()) {
            std::nth_element(ms.begin(), ms.begin() + std::ptrdiff_t(ms.size() / 2), ms.end());
            r.msPerFrame = ms[ms.size() / 2];
        }
        out.push_back(r);
        reportProgress(progress, "evaluate", int64_t(m + 1), int64_t(methods.size()));
    }
    return out;
}

}  // namespace hairsr
