// SPDX-License-Identifier: GPL-3.0-or-later
// The super-resolution step as a pipeline stage: the network (core/sr/sr_model.h) fed with the
// features of core/sr/sr_features.h, turning a frame's LR field image into the HR field every
// dense strand samples (core/upres/upres.h, Upres::fromField). Inference only: training lives
// in core/learn.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/sr/sr_features.h"
#include "core/scene/scene.h"
#include "core/sr/sr_model.h"
#include "core/upres/upres.h"

namespace hairsr {

/// The simulated guides of the frame being super-resolved: positions [guides x samples]
/// (world, scene units) and the head transform of that frame; and the previous frame's, for a
/// model with temporal input (null when the caller has none, as on a shot's first frame: the
/// model then sees guides at rest between the two frames).
struct SrGuideFrame {
    const std::vector<Vec3f>* positions = nullptr;
    RigidTransform head;
    const std::vector<Vec3f>* previous = nullptr;
    RigidTransform previousHead;
    /// Optional: a dense frame buffer the caller is done with; the per-strand stage fills it
    /// (moving it out) instead of allocating one. Its contents do not matter.
    std::vector<Vec3f>* buffer = nullptr;
};

/// The super-resolution step: an HR deformation field from an LR one (the network). The
/// pipeline passes the Upres object so the function can read masks and guide layout, and the
/// frame's guides so the HR texels holding a guide can take its exact values (docs/model.md,
/// "What the network sees"). Called with only the LR image (the two-argument form), the field
/// is the network's alone.
class SuperResolve {
public:
    /// `guides` is null when the caller has only the LR image.
    using Function = std::function<GeometryImage(const GeometryImage& lr, const Upres& upres, const SrGuideFrame* guides)>;
    /// The per-strand form: every dense strand's positions [dense x samples] (world, before the
    /// post-process) from the frame's guides.
    using StrandFunction = std::function<std::vector<Vec3f>(const Upres& upres, const SrGuideFrame& guides)>;

    SuperResolve() = default;
    SuperResolve(Function f) : mFunction(std::move(f)) {}  // NOLINT: implicit on purpose
    /// A stage that makes the dense strands itself (the per-strand decoder).
    static SuperResolve strands(StrandFunction f) {
        SuperResolve s;
        s.mStrands = std::move(f);
        return s;
    }

    explicit operator bool() const { return bool(mFunction) || bool(mStrands); }
    /// True when the stage makes dense strands (strands()) rather than an HR field image.
    bool makesStrands() const { return bool(mStrands); }
    /// lr: [3 x samples x lrH x lrW] deformation image; returns the HR one. ModelError for a
    /// per-strand stage (it has no HR image).
    GeometryImage operator()(const GeometryImage& lr, const Upres& upres) const { return image(lr, upres, nullptr); }
    GeometryImage operator()(const GeometryImage& lr, const Upres& upres, const SrGuideFrame& guides) const {
        return image(lr, upres, &guides);
    }
    /// Dense positions [dense x samples] world, before the post-process: the per-strand stage's
    /// own, or the HR image's sampled at every root (Upres::fromField).
    std::vector<Vec3f> strands(const GeometryImage& lr, const Upres& upres, const SrGuideFrame& guides) const;

private:
    GeometryImage image(const GeometryImage& lr, const Upres& upres, const SrGuideFrame* guides) const;
    Function mFunction;
    StrandFunction mStrands;
};

/// How the SR stage uses the exact guide values (see setGuideTexels).
enum class GuideValues {
    Off,      ///< the network's field everywhere
    Texel,    ///< the texel holding a guide takes the guide's deformation (the prototype's rule)
    AtRoot,   ///< that texel takes the value that makes the field sampled at the guide's root
              ///< (bilinearly, with the network's values at the other stencil texels) equal the
              ///< guide's deformation: the same as Texel for a root at the texel centre
};

/// The SR stage of the pipeline: the network's HR field (de-normalised, data units) for
/// Upres::fromField. Static features are computed for the Upres passed to the first call (and
/// again if another one is passed). Throws ModelError (naming every field that differs) when
/// the model does not fit `up`'s grids, samples or static channels. `threads`: LibTorch threads
/// (0 = unchanged). `guideValues`: how the exact guide values enter when the call passes the
/// frame's guides (SrGuideFrame); Off = the network's output everywhere (for measuring what the
/// override changes).
SuperResolve makeSrStage(std::shared_ptr<SrModel> model, const Upres& up, int threads = 0,
                         GuideValues guideValues = GuideValues::Texel);

/// What the SR stage needs to know of the scene besides the groom.
struct SrStageOptions {
    int threads = 0;                          ///< LibTorch threads (0 = unchanged)
    GuideValues guideValues = GuideValues::Texel;  ///< image models
    double metresPerUnit = 1.0;               ///< strand models: the scene unit
    Vec3d gravity{0, -9.81, 0};               ///< strand models: the scene's gravity (its direction)
};
/// The options of a scene (metres per unit, gravity) with `threads`.
SrStageOptions srStageOptions(const SceneDesc& scene, int threads);

/// The SR stage for either decoder: an image model as above; a per-strand model (SrConfig::
/// decoder "strand") computes its weights for `up`'s dense strands here, once, and per frame
/// mixes the guides' motion into every dense strand (core/sr/sr_strand_features.h), guides
/// snapped exactly. The per-strand stage works for any grid and sample count.
SuperResolve makeSrStage(std::shared_ptr<SrModel> model, const Upres& up, const SrStageOptions& options);

}  // namespace hairsr
