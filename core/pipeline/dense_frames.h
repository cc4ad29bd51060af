// SPDX-License-Identifier: GPL-3.0-or-later
// One dense frame from one frame of simulated guides: the chosen method (docs/architecture.md),
// then the post-process (length projection, collision projection against the scene's colliders
// posed at that frame). Stateless per frame, so frames can be made in any order (farm chunks).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/collide/collider_set.h"
#include "core/pipeline/groom_setup.h"
#include "core/sr/sr_stage.h"
#include "core/upres/post_process.h"

namespace hairsr {

struct DenseFrameStats {
    double upresMs = 0, srMs = 0, postMs = 0;
    PostProcessReport post;
};

class DenseFrames {
public:
    /// `colliders` may be null or empty (then no collision stage). `sr` is needed for Method::Sr.
    /// Method::Sim is a ValueError (the simulator makes those frames).
    /// The post-process (lengths, and collisions when there are colliders) runs for every
    /// method but "interp" and "follow", which are the baselines as DCCs and TressFX give them.
    DenseFrames(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                Method method, SuperResolve sr = {});

    /// Makes the dense strands with `upres` instead of the groom's own Upres object (the same
    /// guides and dense strands, other options: for example the other field mode, to compare a
    /// model of that mode); null = the groom's. `upres` must outlive this object.
    void setUpres(const Upres* upres);

    /// Dense positions [dense x samples] for `frame`, from guide positions [guides x samples]
    /// (world). Poses the colliders at `frame`. Not thread-safe (colliders are posed).
    /// `previousGuides`: frame - 1's guide positions for an SR model with temporal input (null
    /// = none, as on the first frame). `buffer`: a frame buffer the caller is done with, filled
    /// instead of a new one where the method allows (the per-strand SR stage).
    std::vector<Vec3f> make(int frame, const std::vector<Vec3f>& guidePositions,
                            DenseFrameStats* stats = nullptr, Progress* progress = nullptr,
                            const std::vector<Vec3f>* previousGuides = nullptr, std::vector<Vec3f> buffer = {});
    /// Whether make() fills the `buffer` it is given (the per-strand SR stage); the other methods
    /// allocate their own frame, so a caller keeps its buffer for something else.
    bool fillsBuffer() const { return mMethod == Method::Sr && mSr.makesStrands(); }
    /// The post-process of this method (length projection, collisions posed at `frame`) applied
    /// to dense positions [dense x samples] made elsewhere; make() ends with it.
    std::vector<Vec3f> postProcessed(int frame, std::vector<Vec3f> dense, DenseFrameStats* stats = nullptr,
                                     Progress* progress = nullptr);

    Method method() const { return mMethod; }
    bool lengthsStage() const { return mLengths; }
    bool collisionsStage() const { return mCollisions; }

private:
    const SceneDesc& mScene;
    const GroomSetup& mGroom;
    const Upres* mUpres = nullptr;  ///< the Upres object in use (the groom's unless setUpres)
    ColliderSet* mColliders;
    Method mMethod;
    SuperResolve mSr;
    bool mLengths = true, mCollisions = false;
    double mBoxGrow = 0;  ///< scene units: the colliders' bounding boxes grow by this (collisions)
    std::vector<uint32_t> mOrder;  ///< [dense] spatial order of the rest roots (collisions only)
};

}  // namespace hairsr
