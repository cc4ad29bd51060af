// SPDX-License-Identifier: GPL-3.0-or-later
// Dense strands from simulated guides, every method side by side (docs/benchmarks.md):
//  - interp:     DCC child-hair style, the k (4) nearest guides by rest root distance with
//                inverse-distance weights, blended world-space displacement (as Blender's child
//                hair "interpolated" and Interpolate Curves do);
//  - interp-ftl: the same followed by follow-the-leader length projection;
//  - follow:     TressFX follow hairs: the driving guide translated by the rest root offset
//                (never rotated, TressFX's known flaw kept on purpose);
//  - paper:      the seed paper: LR geometry image of guide positions (Eq. 1), HR by bilinear
//                upsampling (the network's place), quad blend of Eq. 5-6;
//  - paper-tri:  the same blend over the 3 guides of the Delaunay triangle instead of a quad;
//  - delaunay:   guide deformations (root frame) interpolated over the Delaunay triangulation at
//                the dense root UV and applied to the dense strand's own rest shape;
//  - field:      LR field image from the guides (displacement mode by default, rotation mode
//                as an option: UpresOptions::fieldMode), bilinear upsample to HR
//                (network-free), sampled at each dense root UV and applied to its own rest shape.
// Built once from the rest pose; apply() per frame is stateless and thread-safe.
#pragma once

#include <string>
#include <vector>

#include "core/gi/geometry_image.h"
#include "core/gi/guide_field.h"
#include "core/gi/reconstruct.h"

namespace hairsr {

class Progress;

/// Every method Upres::apply makes (all but sim and sr), in the order above.
std::vector<Method> upresMethods();

struct UpresOptions {
    GridSpec lr{32, 32};          ///< low-resolution grid (guides)
    GridSpec hr{64, 64};          ///< high-resolution grid (network output)
    int interpNeighbours = 4;     ///< interp: guides blended per dense strand, 1..4
    double idwPower = 1.0;        ///< interp: weight = 1 / distance^power, > 0
    /// Dense strands marked as guides (isGuide = 1, guideIds = g) take guide g's positions
    /// exactly in every method (docs/model.md: guide texels replaced by the exact guide values).
    bool snapGuides = true;
    /// What the LR/HR field images hold (lrDeformation, fromField, the field method and the SR
    /// network): GiMode::Deformation (root-frame displacements, the default) or
    /// GiMode::Rotation (per-segment rotations; better on some grooms, worse on curly ones,
    /// measured in docs/model.md).
    GiMode fieldMode = GiMode::Deformation;
    /// Paper mode simulation bounds; empty = rest guides' box grown by the longest guide.
    Box3d paperBounds;
    void validate() const;
};

class Upres {
public:
    /// `guidesRest` and `denseRest`: rest pose (head space = world at the head's rest transform),
    /// every strand with the same number of samples (>= 2); roots bound to `scalp` or bound here.
    /// Throws ValueError (layout, finiteness, options), Cancelled through `progress`.
    Upres(const Scalp& scalp, const StrandSet& guidesRest, const StrandSet& denseRest,
          const UpresOptions& options = {}, Progress* progress = nullptr);

    size_t guideCount() const { return mGuides.count(); }
    size_t denseCount() const { return mDense.count(); }
    uint32_t samples() const { return mDense.samples; }
    const BoundStrands& guides() const { return mGuides; }
    const BoundStrands& dense() const { return mDense; }
    const UpresOptions& options() const { return mOptions; }
    const std::vector<uint8_t>& lrMask() const { return mLrSampler.mask(); }
    const std::vector<uint8_t>& hrMask() const { return mHrSampler.mask(); }
    const PaperBounds& paperBounds() const { return mPaperBounds; }
    /// [dense strands + 1] offsets of the dense output layout.
    const std::vector<uint32_t>& denseOffsets() const { return mDenseOffsets; }
    const std::vector<float>& denseRestLengths() const { return mDense.restLengths; }

    /// LR field image of a frame (options().fieldMode): guide encodings (root frame) interpolated
    /// onto the LR texels over the guide Delaunay triangulation. `guidePositions` [guides x
    /// samples] world.
    GeometryImage lrDeformation(const std::vector<Vec3f>& guidePositions, const RigidTransform& head) const;
    /// LR paper-mode image (3 x samples channels, Eq. 1) of the guide-interpolated LR strands.
    GeometryImage lrPaper(const std::vector<Vec3f>& guidePositions) const;
    /// Bilinear LR -> HR upsampling on the HR mask (the network-free "SR").
    GeometryImage upsample(const GeometryImage& lr) const;

    /// Dense strands from an HR field in options().fieldMode (network output or upsample());
    /// ValueError for another mode or grid.
    std::vector<Vec3f> fromField(const GeometryImage& hrField, const std::vector<Vec3f>& guidePositions,
                                 const RigidTransform& head) const;
    /// Paper blend from an LR and an HR paper image; `triangles` selects paper-tri.
    std::vector<Vec3f> fromPaper(const GeometryImage& lrPaperImage, const GeometryImage& hrPaperImage,
                                 const std::vector<Vec3f>& guidePositions, bool triangles) const;

    /// Dense positions [dense x samples] world for one frame. Not post-processed (except
    /// interp-ftl's length projection): call postProcess() for lengths and collisions.
    /// ValueError for Method::Sim and Method::Sr (the simulator and the network make those).
    std::vector<Vec3f> apply(Method method, const std::vector<Vec3f>& guidePositions,
                             const RigidTransform& head) const;

    /// The dense rest StrandSet's per-strand data with `positions` of a frame.
    StrandSet makeStrands(std::vector<Vec3f> positions) const;

    /// Sets the dense strands marked as guides (UpresOptions::snapGuides) in `out` [dense x
    /// samples] to their guides' positions [guides x samples], as every method does.
    void snapGuides(std::vector<Vec3f>& out, const std::vector<Vec3f>& guidePositions) const {
        checkGuides(guidePositions);
        snap(out, guidePositions);
    }

private:
    void checkGuides(const std::vector<Vec3f>& guidePositions) const;
    void snap(std::vector<Vec3f>& out, const std::vector<Vec3f>& guidePositions) const;

    UpresOptions mOptions;
    BoundStrands mGuides, mDense;
    StrandSet mDenseTemplate;  ///< per-strand arrays of the dense rest set, no positions
    std::vector<uint32_t> mDenseOffsets;
    GuideTriangulation mTriangulation;
    TexelSampler mLrSampler, mHrSampler;
    std::vector<Stencil> mLrGuideStencils;    ///< [LR texels] guides per LR texel
    std::vector<Stencil> mDenseHrStencils;    ///< [dense] HR texels per dense root
    std::vector<Stencil> mDenseLrStencils;    ///< [dense] LR quad corners per dense root
    std::vector<Stencil> mDenseGuideStencils; ///< [dense] Delaunay guides per dense root
    std::vector<Stencil> mDenseInterp;        ///< [dense] k nearest guides, IDW weights
    std::vector<int32_t> mFollowGuide;        ///< [dense] driving guide of follow
    std::vector<int32_t> mSnapGuide;          ///< [dense] guide to snap to, -1 none
    PaperBounds mPaperBounds;
};

}  // namespace hairsr
