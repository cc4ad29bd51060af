// SPDX-License-Identifier: GPL-3.0-or-later
// Evaluation of dense-strand methods against the full simulation (DESIGN.md section 5): per
// sample position error |x - x_gt| (mean, p95, as % of the strand's rest length) over the
// non-guide dense strands, every frame but the first (rest) one, with the cost per frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/learn/dataset_gen.h"
#include "core/pipeline/dense_frames.h"

namespace hairsr {

class Progress;

struct PositionError {
    double mean = 0, p95 = 0, max = 0;  ///< scene units
    double meanPercent = 0, p95Percent = 0;  ///< % of the strand's rest length
    int64_t samples = 0;                ///< samples counted
};

/// Collects per-sample errors of many frames.
class PositionErrorAccumulator {
public:
    /// `restLengths` [strands] total rest length; `skip` [strands] 1 = not counted (guides);
    /// may be empty.
    PositionErrorAccumulator(std::vector<double> restLengths, std::vector<uint8_t> skip, uint32_t samples);
    /// Adds one frame: `pred`, `gt` [strands x samples]. Throws ValueError on a size mismatch.
    void add(const std::vector<Vec3f>& pred, const std::vector<Vec3f>& gt);
    PositionError result() const;

private:
    std::vector<double> mLengths;
    std::vector<uint8_t> mSkip;
    uint32_t mSamples;
    std::vector<float> mErr, mPct;
};

/// One method to evaluate: `method` as DenseMethod::parse names it; `sr` for "sr".
struct EvalMethod {
    std::string label;
    std::string method;
    SuperResolve sr;
    /// The Upres object to make the strands with instead of the groom's (another field mode);
    /// null = the groom's.
    std::shared_ptr<const Upres> upres;
};

struct MethodResult {
    std::string label;
    PositionError error;
    double msPerFrame = 0;   ///< upres + SR + post-process, median over frames
};

/// Runs every method through DenseFrames (with its post-process) on the simulated guides of
/// `frames` and compares with the simulated dense strands. `results` accumulate when they
/// already hold the same labels (so several scenes make one table): pass the accumulators.
std::vector<MethodResult> evaluateMethods(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                                          const PairedFrames& frames, const std::vector<EvalMethod>& methods,
                                          std::vector<PositionErrorAccumulator>* accumulators = nullptr,
                                          Progress* progress = nullptr);

/// Accumulators for `groom`'s dense strands (guides skipped), one per method.
std::vector<PositionErrorAccumulator> makeAccumulators(const GroomSetup& groom, size_t methods);

}  // namespace hairsr
