// SPDX-License-Identifier: GPL-3.0-or-later
// Private to core/sr (includes LibTorch; never include it from a public header): the network
// module, the model's LibTorch state, the model/checkpoint file container, and the guards that
// translate c10::Error into ModelError and route LibTorch warnings into Progress.
#pragma once

#include <torch/nn.h>

#include <string>
#include <vector>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/sr/sr_model.h"

namespace hairsr {

/// The paper's residual network (docs/model.md) with static HR channels in the tail.
///   head:   conv3x3 C -> F at LR
///   blocks: x + conv3x3(relu(conv3x3(x))), `blocks` times, then a skip from the head
///   up:     (conv3x3 F -> 4F, pixel shuffle x2) once for x2, twice for x4
///   tail:   concat(features, static_n, up_n) -> conv3x3 (+relu) ... -> conv3x3 -> C residual
/// Inputs normalised: lr_n [B x C x h x w], stat_n [B x S x H x W], up_n [B x C x H x W]
/// (the bilinearly upscaled lr_n). Output: residual [B x C x H x W], normalised units.
class SrNetImpl : public torch::nn::Module {
public:
    explicit SrNetImpl(const SrConfig& c);
    torch::Tensor forward(const torch::Tensor& lrN, const torch::Tensor& statN,
                          const torch::Tensor& upN);

private:
    torch::nn::Conv2d mHead{nullptr};
    std::vector<torch::nn::Conv2d> mBlockA, mBlockB, mUp, mTail;
};
TORCH_MODULE(SrNet);

/// The per-strand decoder's network (core/sr/sr_strand_features.h): per pair (dense strand s,
/// neighbour guide k) an embedding of [pair_n, strand_n], pooled over the K neighbours (mean and
/// max), then per pair the weight corrections (da, b):
///   h_sk = relu(L2(relu(L1([pair_sk, strand_s]))))
///   (da_sk, b_sk) = L4(relu(L3([h_sk, mean_k h, max_k h])))       (L4 starts at zero)
///   a_sk = idw_sk + da_sk - mean_k da_sk                           (sums to 1 over k)
/// Inputs: pairN [B x K x Dp], strandN [B x Ds], idw [B x K]; output [B x K x 2] (a, b; b = 0
/// when the config is not temporal). An untrained decoder is inverse-distance interpolation.
class SrStrandNetImpl : public torch::nn::Module {
public:
    explicit SrStrandNetImpl(const SrConfig& c);
    torch::Tensor forward(const torch::Tensor& pairN, const torch::Tensor& strandN, const torch::Tensor& idw);

private:
    torch::nn::Linear mL1{nullptr}, mL2{nullptr}, mL3{nullptr}, mL4{nullptr};
    bool mTemporal = true;
};
TORCH_MODULE(SrStrandNet);

struct SrModel::Impl {
    SrConfig config;
    mutable SrNet net{nullptr};  // forward() is non-const in LibTorch; null for the strand decoder
    mutable SrStrandNet strandNet{nullptr};  ///< the strand decoder's network; null for images
    /// Strand decoder normalisation: [1 x 1 x Dp] and [1 x Ds] (identity when unset).
    torch::Tensor pairMean, pairScale, strandMean, strandScale;
    /// The network's module, whichever decoder.
    torch::nn::Module& module() const;
    /// [1 x C x 1 x 1] and [1 x S x 1 x 1] normalisation tensors (identity when unset).
    torch::Tensor mean, scale, staticMean, staticScale;
    /// [1 x S x 1 x 1]: 1 for the static channels in SrConfig::lengthChannels, else 0.
    torch::Tensor lengthMask;

    /// The network's inputs for lr, up = up(lr) and stat (data units), normalised, and the
    /// factor that turns the network's residual into data units (scale, times the HR length
    /// unit when the deformation is in length units; SrConfig::unitChannel).
    struct Inputs {
        torch::Tensor lrN, upN, statN, residualUnit;
    };
    Inputs inputs(const torch::Tensor& lr, const torch::Tensor& up, const torch::Tensor& stat) const;

    explicit Impl(const SrConfig& c);
    /// HR prediction in data units before the guide override: up(lr) + scale * residual.
    /// lr [B x C x h x w], stat [B x S x H x W], data units.
    torch::Tensor forwardRaw(const torch::Tensor& lr, const torch::Tensor& stat) const;
};

/// Bilinear x factor upscaling (align_corners = false) of [B x C x h x w].
torch::Tensor upsampleTensor(const torch::Tensor& x, int factor);

/// Sets LibTorch's intra-op threads for a scope (n <= 0: unchanged) and restores them.
class ThreadsScope {
public:
    explicit ThreadsScope(int n);
    ~ThreadsScope();

private:
    int mPrev = 0;
    bool mSet = false;
};

/// Routes LibTorch warnings to `progress->warn()` (dropped when null) for a scope.
class TorchWarningScope {
public:
    explicit TorchWarningScope(Progress* progress);
    ~TorchWarningScope();

private:
    struct Sink;
    Sink* mSink;
    void* mPrev;
};

/// Runs f(), turning c10::Error into ModelError("<what>: <message without backtrace>").
template <class F>
auto torchGuard(const std::string& what, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const c10::Error& e) {
        throw ModelError(what + ": LibTorch: " + e.what_without_backtrace());
    }
}

/// One file = magic (8 bytes) + JSON text + LibTorch archive bytes, with 64-bit lengths.
void writeContainer(const std::filesystem::path& file, const char magic[8], const std::string& json,
                    const std::string& archive);
/// Throws IoError (cannot read) or ModelError (wrong magic, truncated).
void readContainer(const std::filesystem::path& file, const char magic[8], const char* kind,
                   std::string& json, std::string& archive);

/// Serialise / restore a module's parameters through an archive byte string.
std::string archiveBytes(torch::serialize::OutputArchive& archive);

/// Stacks samples into tensors (data units). lr [B x C x h x w], stat [B x S x H x W].
void stackInputs(const std::vector<const SrSample*>& s, torch::Tensor& lr, torch::Tensor& stat);

}  // namespace hairsr
