// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/pipeline/dense_frames.h"

#include <chrono>

#include "core/base/error.h"
#include "core/pipeline/colliders.h"

namespace hairsr {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

DenseMethod DenseMethod::parse(const std::string& name) {
    DenseMethod m;
    m.name = name;
    if (name == "sr") {
        m.isSr = true;
        return m;
    }
    try {
        m.upres = parseUpresMethod(name);
    } catch (const ValueError& e) {
        throw ValueError(std::string(e.what()) + " (or sr)");
    }
    return m;
}

DenseFrames::DenseFrames(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                         DenseMethod method, SuperResolve sr)
    : mScene(scene), mGroom(groom), mColliders(colliders), mMethod(std::move(method)), mSr(std::move(sr)) {
    if (!groom.upres) throw ValueError("dense frames need the groom's Upres object");
    if (mMethod.isSr && !mSr) throw ModelError("method sr needs a super-resolution model");
    // interp and follow are the baselines as DCCs and TressFX give them: no post-process.
    const bool raw = !mMethod.isSr && (mMethod.upres == UpresMethod::Interp || mMethod.upres == UpresMethod::Follow);
    mLengths = !raw;
    mCollisions = !raw && mColliders && !mColliders->empty();
    if (mCollisions) {
        ColliderSet* set = mColliders;
        mSdf = [set](const Vec3d& p, Vec3d* n) { return set->signedDistance(p, n); };
    }
}

std::vector<Vec3f> DenseFrames::make(int frame, const std::vector<Vec3f>& guides, DenseFrameStats* stats,
                                     Progress* progress) {
    const Upres& up = *mGroom.upres;
    const RigidTransform head = mScene.headMotion.at(frame);
    auto t0 = std::chrono::steady_clock::now();
    std::vector<Vec3f> dense;
    double srMs = 0;
    if (mMethod.isSr) {
        GeometryImage lr = up.lrDeformation(guides, head);
        auto ts = std::chrono::steady_clock::now();
        GeometryImage hr = mSr(lr, up);
        srMs = msSince(ts);
        dense = up.fromField(hr, guides, head);
    } else {
        dense = up.apply(mMethod.upres, guides, head);
    }
    const double upresMs = msSince(t0) - srMs;
    auto tp = std::chrono::steady_clock::now();
    PostProcessReport report;
    if (mLengths || mCollisions) {
        if (mCollisions) mColliders->setTransforms(colliderTransforms(mScene, frame));
        PostProcessOptions po;
        po.lengths = mLengths;
        po.collisions = mCollisions;
        po.margin = mScene.sim.collisionMargin / mScene.metresPerUnit;
        report = postProcess(dense, up.denseOffsets(), up.denseRestLengths(), mCollisions ? &mSdf : nullptr, po,
                             progress);
    }
    if (stats) {
        stats->upresMs += upresMs;
        stats->srMs += srMs;
        stats->postMs += msSince(tp);
        stats->post = report;
    }
    return dense;
}

}  // namespace hairsr
