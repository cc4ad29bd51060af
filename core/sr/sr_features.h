// SPDX-License-Identifier: GPL-3.0-or-later
// What the SR network sees (docs/model.md), one definition shared by training
// (core/learn/dataset_gen.h) and inference (core/sr/sr_stage.h), so the two can never drift
// apart.
//
// Inputs of one frame, from an Upres object (guides, dense rest strands, LR/HR grids):
//  - lr   [C x h x w]  Upres::lrDeformation of the simulated guides (C = 3 x samples): offsets
//                      (metres, displacement mode, the default) or rotation vectors (radians,
//                      rotation mode), as UpresOptions::fieldMode says;
//  - stat [S x H x W]  static per-HR-texel channels (kSrStaticChannels), splatted from the dense
//                      rest strands with the bilinear weights by which fromField samples them
//                      (texels no strand touches take the mean of their neighbours):
//        0..11  the dense rest shape minus the guide-interpolated rest shape, in the root frame,
//               at samples P/4, P/2, 3P/4, P-1 (x, y, z each), metres
//        12     rest length of the strand, metres
//        13     rest length minus the guide-interpolated rest length, metres
//        14, 15 u, v of the texel centre
//        16     chart mask
//        17     guide weight: the splatted is-guide flag (1 on texels held by guides only)
//        18..29 the guide-interpolated rest shape itself, root frame, at the same four samples
//               (x, y, z each), metres: what the guides' offsets are offsets of (a bent,
//               curly or straight groom reads alike in offsets alone). Absent from the first
//               feature set (kSrStaticChannelsV1 = 18 channels: 0..17), which models trained
//               before it still use.
//  - mask [H x W]  the texels some dense root samples (the loss mask).
//  - guideMask [H x W], guideValues [C x H x W]: the exact guide values (the prototype's
//    override). The HR texel holding a guide is the one whose cell contains the guide's root UV
//    (when several roots fall in one texel, the root nearest its centre); it takes that
//    guide's simulated deformation (root frame), exactly as the LR image encodes guides. The
//    network's output there is replaced (SrModel::predict), and training ignores those texels.
//    Guide strands themselves are snapped exactly by Upres::fromField in any case.
//
// The training target (core/learn/sr_target.h) is built from the same stencils.
#pragma once

#include <vector>

#include "core/sr/sr_model.h"
#include "core/upres/upres.h"

namespace hairsr {

/// Number of static HR channels of the current feature set (see the list above).
constexpr int kSrStaticChannels = 30;
/// The first feature set (channels 0..17), of models trained before the guide rest shape was an
/// input; srStaticFeatures() still builds it for them.
constexpr int kSrStaticChannelsV1 = 18;

/// The per-rest-pose part of the inputs: static channels and the loss mask.
struct SrStaticFeatures {
    int lrW = 0, lrH = 0, hrW = 0, hrH = 0, factor = 2;
    int channels = 0;                ///< C = 3 x samples
    GiMode fieldMode = GiMode::Deformation;  ///< what the C channels hold (UpresOptions::fieldMode)
    int staticChannels = kSrStaticChannels;  ///< S: kSrStaticChannels or kSrStaticChannelsV1
    std::vector<float> stat;         ///< [S x hrH x hrW]
    std::vector<float> support;      ///< [hrH x hrW] 1 where some dense root samples the texel
    /// [guides] the HR texel holding guide g's root (row-major index), -1 when none does (root
    /// outside the chart mask, or another guide's root nearer that texel's centre).
    std::vector<int32_t> guideTexel;
    /// [guides] the bilinear stencil by which Upres::fromField samples the HR field at guide g's
    /// root (for GuideValues::AtRoot).
    std::vector<Stencil> guideStencil;
};


/// Builds the static channels of `up`: the current feature set, or the first one for
/// `staticChannels` = kSrStaticChannelsV1. Throws ValueError when the HR grid is not 2x or 4x the
/// LR grid in both directions, or for another channel count.
SrStaticFeatures srStaticFeatures(const Upres& up, int staticChannels = kSrStaticChannels);

/// The model-shape config of these features (channels, static channels, factor, LR grid).
SrConfig srShapeConfig(const SrStaticFeatures& f);

/// Static channel of the strand's rest length, the unit of SrConfig's length units.
constexpr int kSrRestLengthChannel = 12;
/// Sets `c` to work in length units of the strand's rest length (SrConfig::unitChannel): the
/// rest-shape differences (channels 0..11), the length difference (13) and, in the current
/// feature set, the guide rest shape (18..29) are divided by it; the rest length itself stays in
/// metres (gravity and stiffness act on absolute lengths). `staticChannels`: the feature set's.
void setSrLengthUnits(SrConfig& c, int staticChannels = kSrStaticChannels);

/// One inference sample from an LR deformation image (Upres::lrDeformation output), without
/// guide values.
SrSample srSample(const SrStaticFeatures& f, const GeometryImage& lr);
/// The same from simulated guide positions [guides x samples] (world) and the head transform,
/// with guideMask / guideValues set at the texels holding a guide.
SrSample srSample(const Upres& up, const SrStaticFeatures& f, const std::vector<Vec3f>& guidePositions,
                  const RigidTransform& head);

/// Sets `s.guideMask` [H x W] and `s.guideValues` [C x H x W] (C = s.channels, which must be
/// 3 x up's samples) from the guide positions [guides x samples] (world). ValueError on sizes.
void setGuideTexels(const Upres& up, const SrStaticFeatures& f, const std::vector<Vec3f>& guidePositions,
                    const RigidTransform& head, SrSample& s);

/// The HR image (deformation mode, HR grid and mask of `up`) holding `data` [C x H x W].
GeometryImage hrFieldImage(const Upres& up, std::vector<float> data);

/// Writes guide g's deformation [C] (from `deformation` [guides x C], Upres::guides() order) at
/// the HR texel holding it (f.guideTexel) of `hr` [C x texels]; marks the texel in `mask`
/// [texels] when non-null.
void writeGuideTexels(const SrStaticFeatures& f, const std::vector<float>& deformation, int C, std::vector<float>& hr,
                      std::vector<float>* mask);
/// GuideValues::AtRoot: solves the holding texel's value so that the stencil at the guide's root
/// reproduces its deformation; texels holding less than 1/4 of the stencil keep the direct value.
void writeGuideRoots(const SrStaticFeatures& f, const std::vector<float>& deformation, int C, std::vector<float>& hr);

}  // namespace hairsr
