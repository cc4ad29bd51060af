// SPDX-License-Identifier: GPL-3.0-or-later
// One dense frame from one frame of simulated guides: the chosen method (DESIGN.md section 5),
// then the post-process (length projection, collision projection against the scene's colliders
// posed at that frame). Stateless per frame, so frames can be made in any order (farm chunks).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/collide/collider_set.h"
#include "core/pipeline/groom_setup.h"
#include "core/upres/post_process.h"

namespace hairsr {

/// The simulated guides of the frame being super-resolved: positions [guides x samples]
/// (world, scene units) and the head transform of that frame.
struct SrGuideFrame {
    const std::vector<Vec3f>* positions = nullptr;
    RigidTransform head;
};

/// The super-resolution step: an HR deformation field from an LR one (the network). The
/// pipeline passes the Upres object so the function can read masks and guide layout, and the
/// frame's guides so the HR texels holding a guide can take its exact values (DESIGN.md 3,
/// "What the network sees"). Called with only the LR image (the two-argument form), the field
/// is the network's alone.
class SuperResolve {
public:
    /// `guides` is null when the caller has only the LR image.
    using Function = std::function<GeometryImage(const GeometryImage& lr, const Upres& upres, const SrGuideFrame* guides)>;

    SuperResolve() = default;
    SuperResolve(Function f) : mFunction(std::move(f)) {}  // NOLINT: implicit on purpose

    explicit operator bool() const { return bool(mFunction); }
    /// lr: [3 x samples x lrH x lrW] deformation image; returns the HR one.
    GeometryImage operator()(const GeometryImage& lr, const Upres& upres) const {
        return mFunction(lr, upres, nullptr);
    }
    GeometryImage operator()(const GeometryImage& lr, const Upres& upres, const SrGuideFrame& guides) const {
        return mFunction(lr, upres, &guides);
    }

private:
    Function mFunction;
};

/// A method as the command line names it: every UpresMethod name, plus "sr" (the network).
struct DenseMethod {
    std::string name;           ///< "interp", "interp-ftl", "follow", "paper", "paper-tri",
                                ///< "delaunay", "field", "sr"
    bool isSr = false;
    UpresMethod upres = UpresMethod::Field;
    /// Throws ValueError listing the valid names.
    static DenseMethod parse(const std::string& name);
};

struct DenseFrameStats {
    double upresMs = 0, srMs = 0, postMs = 0;
    PostProcessReport post;
};

class DenseFrames {
public:
    /// `colliders` may be null or empty (then no collision stage). `sr` is needed for "sr".
    /// The post-process (lengths, and collisions when there are colliders) runs for every
    /// method but "interp" and "follow", which are the baselines as DCCs and TressFX give them.
    DenseFrames(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                DenseMethod method, SuperResolve sr = {});

    /// Makes the dense strands with `upres` instead of the groom's own Upres object (the same
    /// guides and dense strands, other options: for example the other field mode, to compare a
    /// model of that mode); null = the groom's. `upres` must outlive this object.
    void setUpres(const Upres* upres);

    /// Dense positions [dense x samples] for `frame`, from guide positions [guides x samples]
    /// (world). Poses the colliders at `frame`. Not thread-safe (colliders are posed).
    std::vector<Vec3f> make(int frame, const std::vector<Vec3f>& guidePositions,
                            DenseFrameStats* stats = nullptr, Progress* progress = nullptr);
    /// The post-process of this method (length projection, collisions posed at `frame`) applied
    /// to dense positions [dense x samples] made elsewhere; make() ends with it.
    std::vector<Vec3f> postProcessed(int frame, std::vector<Vec3f> dense, DenseFrameStats* stats = nullptr,
                                     Progress* progress = nullptr);

    const DenseMethod& method() const { return mMethod; }
    bool lengthsStage() const { return mLengths; }
    bool collisionsStage() const { return mCollisions; }

private:
    const SceneDesc& mScene;
    const GroomSetup& mGroom;
    const Upres* mUpres = nullptr;  ///< the Upres object in use (the groom's unless setUpres)
    ColliderSet* mColliders;
    DenseMethod mMethod;
    SuperResolve mSr;
    bool mLengths = true, mCollisions = false;
    SignedDistance mSdf;
    std::vector<Box3d> mBoxes;  ///< world bounds of each collider at the current frame
};

}  // namespace hairsr
