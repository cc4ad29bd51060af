// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/pipeline/dense_frames.h"

#include <chrono>

#include "core/base/error.h"
#include "core/collide/collider_query.h"
#include "core/pipeline/colliders.h"

namespace hairsr {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

DenseFrames::DenseFrames(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                         Method method, SuperResolve sr)
    : mScene(scene), mGroom(groom), mColliders(colliders), mMethod(method), mSr(std::move(sr)) {
    if (!groom.upres) throw ValueError("dense frames need the groom's Upres object");
    if (!usesGuides(mMethod)) throw ValueError("dense frames: method sim simulates every strand; it is not made from guides");
    mUpres = groom.upres.get();
    if (mMethod == Method::Sr && !mSr) throw ModelError("method sr needs a super-resolution model");
    // interp and follow are the baselines as DCCs and TressFX give them: no post-process.
    const bool raw = isRawBaseline(mMethod);
    mLengths = !raw;
    mCollisions = !raw && mColliders && !mColliders->empty();
    if (mCollisions) {
        // Most dense samples lie far from every collider: a box test per collider (its rest
        // bounds carried to the frame, grown by the margin) answers them without a level-set
        // lookup (ColliderQuery::setBounds()).
        mBoxGrow = 2.0 * mScene.sim.collisionMargin / mScene.metresPerUnit;
        // The spatial order of the strands, once per groom: the roots are bound to the scalp and
        // move rigidly with the head, so the rest roots' order is every frame's.
        mOrder = spatialOrder(groom.upres->dense().rest, groom.upres->denseOffsets());
    }
}

void DenseFrames::setUpres(const Upres* upres) {
    if (upres && (upres->denseCount() != mGroom.upres->denseCount() || upres->guideCount() != mGroom.upres->guideCount() ||
                  upres->samples() != mGroom.upres->samples()))
        throw ValueError("dense frames: the Upres object has " + std::to_string(upres->guideCount()) + " guides and " +
                         std::to_string(upres->denseCount()) + " dense strands, the groom " +
                         std::to_string(mGroom.upres->guideCount()) + " and " + std::to_string(mGroom.upres->denseCount()));
    mUpres = upres ? upres : mGroom.upres.get();
}

std::vector<Vec3f> DenseFrames::make(int frame, const std::vector<Vec3f>& guides, DenseFrameStats* stats,
                                     Progress* progress, const std::vector<Vec3f>* previousGuides,
                                     std::vector<Vec3f> buffer) {
    const Upres& up = *mUpres;
    const RigidTransform head = mScene.headMotion.at(frame);
    auto t0 = std::chrono::steady_clock::now();
    std::vector<Vec3f> dense;
    double srMs = 0;
    if (mMethod == Method::Sr && mSr.makesStrands()) {
        SrGuideFrame g;
        g.positions = &guides;
        g.head = head;
        g.previous = previousGuides;
        if (previousGuides) g.previousHead = mScene.headMotion.at(frame - 1);
        g.buffer = &buffer;
        dense = mSr.strands(GeometryImage(), up, g);
        srMs = msSince(t0);
    } else if (mMethod == Method::Sr) {
        GeometryImage lr = up.lrDeformation(guides, head);
        auto ts = std::chrono::steady_clock::now();
        SrGuideFrame g;
        g.positions = &guides;
        g.head = head;
        GeometryImage hr = mSr(lr, up, g);
        srMs = msSince(ts);
        dense = up.fromField(hr, guides, head);
    } else {
        dense = up.apply(mMethod, guides, head);
    }
    const double upresMs = msSince(t0) - srMs;
    if (stats) {
        stats->upresMs += upresMs;
        stats->srMs += srMs;
    }
    return postProcessed(frame, std::move(dense), stats, progress);
}

std::vector<Vec3f> DenseFrames::postProcessed(int frame, std::vector<Vec3f> dense, DenseFrameStats* stats,
                                              Progress* progress) {
    const Upres& up = *mUpres;
    auto tp = std::chrono::steady_clock::now();
    PostProcessReport report;
    ColliderQuery query;
    if (mLengths || mCollisions) {
        if (mCollisions) {
            mColliders->setFrame(frame, progress);
            mColliders->setTransforms(colliderTransforms(mScene, frame));
            std::vector<Box3d> boxes;
            for (size_t c = 0; c < mColliders->size(); ++c) boxes.push_back(worldBounds((*mColliders)[c]));
            query = ColliderQuery(*mColliders);
            query.setBounds(boxes, mBoxGrow);
        }
        PostProcessOptions po;
        po.lengths = mLengths;
        po.collisions = mCollisions;
        po.margin = mScene.sim.collisionMargin / mScene.metresPerUnit;
        if (!mOrder.empty()) po.order = &mOrder;
        report = postProcess(dense, up.denseOffsets(), up.denseRestLengths(), mCollisions ? &query : nullptr, po,
                             progress);
    }
    if (stats) {
        stats->postMs += msSince(tp);
        stats->post = report;
    }
    return dense;
}

}  // namespace hairsr
