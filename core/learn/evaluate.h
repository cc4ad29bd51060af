// SPDX-License-Identifier: GPL-3.0-or-later
// Evaluation of dense-strand methods against the full simulation: the position error of
// core/learn/metrics.h over the non-guide dense strands, every frame but the first (rest) one,
// with the cost per frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/learn/dataset_gen.h"
#include "core/learn/metrics.h"
#include "core/pipeline/dense_frames.h"

namespace hairsr {

class Progress;

/// One method to evaluate; `sr` for Method::Sr.
struct EvalMethod {
    std::string label;
    Method method = Method::Field;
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
