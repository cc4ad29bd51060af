// SPDX-License-Identifier: GPL-3.0-or-later
// Position-error evaluation (see evaluate.h).
#include "core/learn/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/base/error.h"
#include "core/base/progress.h"

namespace hairsr {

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
        DenseFrames dense(scene, groom, colliders, methods[m].method, methods[m].sr);
        if (methods[m].upres) dense.setUpres(methods[m].upres.get());
        std::vector<double> ms;
        for (size_t f = 1; f < frames.frames(); ++f) {
            checkCancelled(progress);
            const auto t0 = std::chrono::steady_clock::now();
            std::vector<Vec3f> p = dense.make(frames.firstFrame + int(f), frames.guides[f], nullptr, nullptr, &frames.guides[f - 1]);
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
