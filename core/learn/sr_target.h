// SPDX-License-Identifier: GPL-3.0-or-later
// The SR network's training target (docs/model.md).
//
// Target of training: the HR deformation field T [C x H x W] that best reproduces the fully
// simulated dense strands when fromField samples it, i.e. the least-squares solution of
//   sum_s | sum_k w_sk T_k - d_s |^2 + lambda sum_(a,b neighbours) |T_a - T_b|^2
// with w_sk the bilinear stencil of dense root s, d_s = encodeField of its simulated positions
// (the groom's field mode), and a smoothness weight lambda (kSrTargetSmoothness) that fills
// texels no strand reaches and keeps the target from fitting each texel to the two or three
// strands it holds (structure no input predicts; measured in docs/model.md). The normal matrix
// depends on the rest pose only: it is factorised once.
#pragma once

#include <memory>
#include <vector>

#include "core/upres/upres.h"

namespace hairsr {

/// Default smoothness of the training target (SrTargetBuilder, `hairsr dataset --smoothness`).
constexpr double kSrTargetSmoothness = 0.1;

/// The least-squares HR target (see above), factorised once per rest pose.
class SrTargetBuilder {
public:
    /// `smoothness`: lambda relative to the mean diagonal of the data term, > 0.
    explicit SrTargetBuilder(const Upres& up, double smoothness = kSrTargetSmoothness);
    ~SrTargetBuilder();
    SrTargetBuilder(SrTargetBuilder&&) noexcept;

    /// [C x H x W] target for dense positions [dense x samples] (world) at head transform `head`.
    std::vector<float> target(const std::vector<Vec3f>& densePositions, const RigidTransform& head) const;
    /// [C x H x W] target for any per-dense-strand data [dense x C] (C = 3 x samples).
    std::vector<float> targetFromData(const std::vector<float>& perStrand) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace hairsr
