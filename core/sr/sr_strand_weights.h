// SPDX-License-Identifier: GPL-3.0-or-later
// The per-strand decoder's weight network (core/sr/sr_strand_features.h) evaluated in plain
// float32 C++, without LibTorch: the same layers as SrModel::strandWeights (core/sr/sr_net.cpp),
// with the parts shared by a strand's K pairs computed once per strand (the strand descriptor's
// share of the first layer, the mean and max pooled terms of the third). The build's LibTorch
// runs its matrix products on the reference BLAS, which made this set-up 45 s at 100k strands
// (docs/benchmarks.md, "Start-up"); here it is a few hundred milliseconds. Results equal
// LibTorch's up to float rounding (summation order): tests/core/sr/test_sr_strand_weights.cpp
// checks |difference| <= 1e-5 per weight. Deterministic: every strand is computed alone in a
// fixed order, so the result does not depend on the thread count.
#pragma once

#include <vector>

#include "core/sr/sr_model.h"
#include "core/sr/sr_strand_features.h"

namespace hairsr {

class SrStrandWeightNet {
public:
    /// Copies the weights of a per-strand model (ModelError for an image model or channel counts
    /// other than this build's kSrPairChannels / kSrStrandChannels).
    explicit SrStrandWeightNet(const SrModel& model);

    /// Per-strand weights [N x K x 2] (a_sk, b_sk) of `features`, as SrModel::strandWeights.
    /// ModelError for features of another K (unless K is the guide count, below the model's).
    std::vector<float> weights(const SrStrandFeatures& features) const;

    int hidden() const { return mH; }

private:
    int mH = 0, mNeighbours = 0;
    bool mTemporal = true;
    std::string mName;
    // Weights transposed to [in x out] so that the inner loop runs over the outputs.
    std::vector<float> mW1Pair, mW1Strand, mB1;  ///< [20 x H], [17 x H], [H]
    std::vector<float> mW2, mB2;                 ///< [H x H], [H]
    std::vector<float> mW3Own, mW3Mean, mW3Max, mB3;  ///< [H x H] each, [H]
    std::vector<float> mW4, mB4;                 ///< [H x 2], [2]
    std::vector<float> mPairMean, mPairScale, mStrandMean, mStrandScale;
};

}  // namespace hairsr
