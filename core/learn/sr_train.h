// SPDX-License-Identifier: GPL-3.0-or-later
// Training of the strand SR network: Adam with a learning-rate schedule on random HR patches,
// the masked residual loss of the paper (Eq. 4: 1/2 |r - f(x)|^2 with r = y - up(x), averaged
// over masked texels and channels, in normalised units), validation on held-out data,
// checkpoints with resume, deterministic from a seed on a fixed thread count.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/sr/sr_model.h"

namespace hairsr {

class Progress;
class SrDataset;

struct TrainOptions {
    int steps = 2000;          ///< optimiser steps in all (a resumed run continues to this)
    int batch = 8;             ///< samples (patches) per step
    int patch = 0;             ///< HR patch edge, texels, a multiple of factor; 0 = whole image
    double learningRate = 1e-3;  ///< peak Adam learning rate
    /// "constant", "cosine" (cosine decay to 1% of the peak) or "step" (x0.1 at 50% and 75%
    /// of the steps); all after a linear warm-up of warmupSteps.
    std::string schedule = "cosine";
    /// Linear warm-up steps; -1 = automatic (steps / 20). Adam's first steps on the
    /// zero-initialised last layer otherwise kill the large model's ReLUs (measured: the large
    /// preset stayed at the bilinear baseline without warm-up, docs/model.md).
    int warmupSteps = -1;
    double weightDecay = 0;    ///< Adam L2 penalty
    int threads = 0;           ///< LibTorch intra-op threads; 0 = leave LibTorch's setting
    uint64_t seed = 1;         ///< weights and data order
    int validateEvery = 100;   ///< steps between validations (and one at the end); 0 = only at the end
    /// Folder for checkpoint.hsrc; empty = no checkpoints. Written every checkpointEvery steps,
    /// at the end, and when the run is cancelled.
    std::filesystem::path checkpointDir;
    int checkpointEvery = 500;
    /// Continue from checkpointDir/checkpoint.hsrc when it exists (options that change the
    /// result must match the checkpoint, else ModelError names them).
    bool resume = false;
    /// Initial weights (fine-tuning): a model file whose architecture (features, blocks,
    /// tailConvs) and data shapes (channels, staticChannels, factor, LR grid) equal the
    /// config's, else ModelError naming every field that differs. Its normalisation and length
    /// units (SrConfig::unitChannel) replace the config's (the weights were trained with them). With a validation set, the initial
    /// model is validated first (valSteps starts with step 0). Empty = fresh weights from seed.
    std::filesystem::path init;
    /// Write the weights of the validation with the lowest RMS (the earliest of equals; with
    /// `init`, step 0 = the initial weights is a candidate) instead of the last ones. Without
    /// validation the last weights are written. TrainReport::keptStep and the model config's
    /// weightsStep say which were written.
    bool keepBest = true;
    /// Called after each step (and each validation) with the newest figures; may be empty.
    std::function<void(int step, double trainLoss, double valRms)> onLog;

    /// Throws ValueError naming the field.
    void validate(int factor) const;
};

struct TrainReport {
    /// Per step from step 1 (a resumed run includes the checkpoint's history), normalised
    /// units (the optimised loss).
    std::vector<double> trainLoss;
    std::vector<double> learningRate;  ///< per step
    std::vector<int> valSteps;      ///< steps after which validation ran
    std::vector<double> valRms;     ///< masked RMS error on the validation set, data units
    double baselineValRms = 0;      ///< bilinear-upsampling RMS on the validation set
    int startStep = 0;              ///< > 0 when resumed from a checkpoint
    int steps = 0;                  ///< steps done in all
    /// Step whose weights were written (== steps unless keepBest chose an earlier validation;
    /// 0 = the initial weights) and its validation RMS, data units (0 without validation).
    int keptStep = 0;
    double keptValRms = 0;
    double seconds = 0;             ///< wall time of this call
    SrConfig config;                ///< the config written into the model file
};

/// Masked error of a model (or of the bilinear baseline) over a data set, data units.
struct SrError {
    double rms = 0;       ///< sqrt(mean over masked texels and channels of (pred - hr)^2)
    double baselineRms = 0;  ///< the same for upsampleBilinear(lr) with guide texels replaced
    int64_t texels = 0;   ///< masked HR texels counted
};

/// Masked error of `model`'s predict() and of the bilinear baseline over `data` (needs hr).
SrError evaluateSrModel(const SrModel& model, const SrDataset& data, Progress* progress = nullptr);

/// Trains a model on `train` (validated on `val` when non-null and non-empty) and writes the
/// model file `modelOut` (atomically; skipped when empty). The shape fields of `config` that
/// are 0 are taken from the data, the others must match it (ModelError); empty normalisation
/// is computed from `train`. Reports `progress->report("train", step, steps)`; cancel makes
/// it write a checkpoint (when checkpointDir is set) and throw Cancelled.
TrainReport trainSrModel(const SrConfig& config, const SrDataset& train, const SrDataset* val,
                         const TrainOptions& options, const std::filesystem::path& modelOut,
                         Progress* progress = nullptr);

/// Writes the loss log as CSV: `step,train_loss,learning_rate,val_rms,kept` (val_rms empty on
/// steps without validation; kept = 1 on the step whose weights were written, TrainReport::
/// keptStep, else empty). A validation of initial weights is a row of step 0 with empty train
/// loss and learning rate. Atomic; IoError on failure.
void writeLossCsv(const std::filesystem::path& file, const TrainReport& report);

}  // namespace hairsr
