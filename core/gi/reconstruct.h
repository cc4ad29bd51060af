// SPDX-License-Identifier: GPL-3.0-or-later
// Reconstruction of dense strands from geometry images:
//  - the seed paper's blend (Eq. 5-6 as read in docs/model.md): a new strand's particle j is the
//    weighted sum of particle j of its neighbour strands (the 4 corners of its LR quad, or the 3
//    guides of its Delaunay triangle), with normalised inverse distances between the new root's
//    predicted colour and each neighbour's root colour as weights;
//  - field sampling: a dense strand samples the HR field bilinearly at its root UV and applies it
//    to its own rest shape: adds it (displacement mode) or rotates its rest segments by it
//    (rotation mode), so the dense count does not depend on the grid.
#pragma once

#include <vector>

#include "core/gi/geometry_image.h"

namespace hairsr {

/// Normalised inverse-distance weights w_i = (1/|c - c_i|) / sum_k (1/|c - c_k|) for `count`
/// (<= 4) neighbour colours; a neighbour within `epsilon` of c takes all the weight.
void paperWeights(const Vec3f* neighbourColours, int count, const Vec3f& colour, float* weights,
                  float epsilon = 1e-7f);

/// Eq. 5-6 for one strand: out[j] = sum_i w_i neighbours[i][j], j < samples.
void paperBlend(const Vec3f* const* neighbours, const float* weights, int count, uint32_t samples,
                Vec3f* out);

/// Field sampling for every dense strand: strand s reads `field` (displacement or rotation mode,
/// same samples as `dense`) through `stencils[s]` and decodes it on its own rest shape and frame
/// under `head`. Returns [strands x samples] world positions. Throws ValueError when the image is
/// in paper mode or its sample count differs.
std::vector<Vec3f> reconstructField(const GeometryImage& field, const std::vector<Stencil>& stencils,
                                    const BoundStrands& dense, const RigidTransform& head);

}  // namespace hairsr
