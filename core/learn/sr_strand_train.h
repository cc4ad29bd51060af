// SPDX-License-Identifier: GPL-3.0-or-later
// Training of the per-strand decoder (core/sr/sr_strand_features.h) on simulated dense strands
// (core/learn/strand_data.h): Adam with a learning-rate schedule on random batches of dense
// strands x frames, a loss on positions (the mean distance of every predicted sample from the
// simulated one, no image target), validation by the same position error on held-out grooms,
// and the best-validated weights kept. Deterministic from a seed on a fixed thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/learn/sr_train.h"
#include "core/learn/strand_data.h"

namespace hairsr {

class Progress;

struct StrandTrainOptions {
    int steps = 3000;            ///< optimiser steps
    int batchStrands = 256;      ///< dense strands per step (each from a scene drawn uniformly)
    int framesPerStrand = 8;     ///< frames per strand and step (drawn from frames 1..T-1)
    double learningRate = 1e-3;  ///< peak Adam learning rate
    std::string schedule = "cosine";  ///< constant, cosine (to 1% of the peak) or step
    int warmupSteps = -1;        ///< -1 = steps / 20
    double weightDecay = 0;
    /// Loss per sample: |x - x_sim| / L^p with L the strand's rest length in metres. 0 = metres
    /// (what the position-error tables average); 1 = units of the strand's length, so that short
    /// and long grooms count alike.
    double lengthPower = 0;
    int threads = 0;             ///< LibTorch threads (0 = unchanged)
    uint64_t seed = 1;
    int validateEvery = 100;     ///< 0 = only at the end
    bool keepBest = true;        ///< write the best-validated weights (step 0 = the initial ones)
    std::filesystem::path init;  ///< initial weights (a strand model of the same architecture)
    std::function<void(int step, double trainLoss, double valError)> onLog;
    void validate() const;
};

/// Position error of per-strand weights on scenes, before the post-process: the mean over
/// scenes (each scene weighs alike) of the mean distance, metres, over non-guide strands,
/// samples and frames 1..T-1.
struct StrandError {
    double model = 0;      ///< the model's weights
    double baseline = 0;   ///< inverse-distance weights of the same K guides (an untrained model)
    double modelPercent = 0, baselinePercent = 0;  ///< the same in % of the strand's rest length
};

/// The error of `model` (a strand decoder) on `scenes`.
StrandError evaluateStrandModel(const SrModel& model, const std::vector<StrandScene>& scenes);

/// Trains a strand decoder with architecture `config` (SrConfig::strandPreset; channel counts and
/// normalisation filled in from the data unless set, or taken from options.init) on `train`,
/// validated on `val` (may be empty: the last weights are written), and writes `modelOut`
/// (skipped when empty). TrainReport's valRms / baselineValRms / keptValRms hold the validation
/// position error in metres (StrandError::model / baseline). Reports progress "train".
TrainReport trainStrandModel(const SrConfig& config, const std::vector<StrandScene>& train,
                             const std::vector<StrandScene>& val, const StrandTrainOptions& options,
                             const std::filesystem::path& modelOut, Progress* progress = nullptr);

/// The shards of `folder` read for training: at most `maxStrands` non-guide dense strands per
/// scene (0 = all; drawn with `seed`; the dense strands that are guides are left out), at most
/// `maxScenes` shards (0 = all).
std::vector<StrandScene> loadStrandScenes(const std::filesystem::path& folder, int maxStrands, int maxScenes,
                                          uint64_t seed, Progress* progress = nullptr);

}  // namespace hairsr
