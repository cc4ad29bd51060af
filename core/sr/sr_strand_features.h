// SPDX-License-Identifier: GPL-3.0-or-later
// What the per-strand SR decoder sees (docs/model.md, "Per-strand decoding"), one definition
// shared by training (core/learn) and inference (core/sr/sr_stage.h).
//
// The per-strand decoder makes every dense strand's motion from the motion of its K nearest
// guides (by rest root distance): the strand's offset from its rest shape, sample by sample, is
//     o_s(t) = sum_k a_sk o_k(t) + b_sk (o_k(t) - o_k(t-1))
// where o_k(t) is guide k's offset from its rest shape in head space (the head's rigid motion
// undone) and the weights a_sk (summing to 1 over k) and b_sk come from a small network on the
// rest-pose descriptors below. The weights depend on the rest pose only, so they are computed
// once per groom; a frame costs K weighted sums per dense sample. With no guide motion every
// o_k is zero and the strand keeps its rest shape exactly.
//
// Descriptors, in the strand's gravity frame E_s (e3 = outward root normal, e1 = the gravity
// direction projected onto the tangent plane, e2 = e3 x e1) and in units of the strand's rest
// length L_s, so that a groom in millimetres or metres, and a 2 cm or 60 cm groom, read alike
// (the absolute length enters once, in metres, as channel 0 of the strand descriptor):
//  - pair (s, k), kSrPairChannels:
//      0..2    guide root minus strand root
//      3..14   guide rest shape minus strand rest shape (each relative to its own root) at
//              samples P/4, P/2, 3P/4, P-1
//      15      log(L_k / L_s)
//      16      the inverse-distance weight of k among the K (what interp would use)
//      17      |root distance| / mean root distance of the K
//      18      RMS of channels 3..14
//      19      n_s . n_k (root normals)
//  - strand s, kSrStrandChannels:
//      0       log10(L_s in metres)
//      1..12   rest shape relative to the root at the same four samples
//      13      n_s . down (where on the head the root sits relative to gravity)
//      14      curliness: mean turning angle between segments, radians
//      15      chord / arc length
//      16      mean root distance of the K / L_s
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/transform.h"
#include "core/gi/bound_strands.h"

namespace hairsr {

constexpr int kSrPairChannels = 20;
constexpr int kSrStrandChannels = 17;

struct SrStrandFeatureOptions {
    int neighbours = 8;              ///< K nearest guides per dense strand, [1, 32]
    double metresPerUnit = 1.0;      ///< scene unit in metres (for channel 0 of the strand descriptor)
    Vec3d down{0, -1, 0};            ///< gravity direction in the rest pose (any length > 0)
    /// Throws ValueError naming the field.
    void validate() const;
};

/// The rest-pose inputs of the per-strand decoder for one groom.
struct SrStrandFeatures {
    int neighbours = 0;              ///< K (at most the guide count)
    size_t strands = 0, guides = 0;  ///< dense strands N, guides G
    uint32_t samples = 0;            ///< P
    std::vector<int32_t> neighbour;  ///< [N x K] guide indices, nearest first
    std::vector<float> idw;          ///< [N x K] inverse-distance weights (sum 1 per strand)
    std::vector<float> pair;         ///< [N x K x kSrPairChannels]
    std::vector<float> strand;       ///< [N x kSrStrandChannels]
};

/// Builds the descriptors of `dense` against `guides` (both rest pose, same samples per strand,
/// frames and rest lengths set, as BoundStrands::make gives them). Throws ValueError on layout.
SrStrandFeatures srStrandFeatures(const BoundStrands& guides, const BoundStrands& dense,
                                  const SrStrandFeatureOptions& options = {});

/// Offsets from rest in head space, [strands x P] (the head's rigid motion undone), of
/// positions [strands x P] world under `head` (guides, or dense strands for training targets).
std::vector<Vec3f> headSpaceOffsets(const BoundStrands& strands, const std::vector<Vec3f>& positions,
                                    const RigidTransform& head);

/// Per-strand weights of the decoder: [N x K x 2] (a_sk, b_sk), see the top of this file.
/// Dense positions [N x P] world: o_s = sum_k a_sk o_k + b_sk (o_k - oPrev_k) added to each
/// strand's rest shape and carried by `head`. `offsets`, `prevOffsets` [G x P] from
/// headSpaceOffsets of the guides (prevOffsets = offsets when there is no previous frame).
/// `into`: storage to fill and return (a frame buffer the caller is done with; its contents do
/// not matter), sparing the allocation and first-touch page faults of a fresh one.
std::vector<Vec3f> mixStrands(const BoundStrands& dense, const SrStrandFeatures& f, const std::vector<float>& weights,
                              const std::vector<Vec3f>& offsets, const std::vector<Vec3f>& prevOffsets,
                              const RigidTransform& head, std::vector<Vec3f> into = {});

}  // namespace hairsr
