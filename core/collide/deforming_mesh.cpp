// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/collide/deforming_mesh.h"

#include <chrono>

#include "core/base/error.h"

namespace hairsr {

DeformingMeshCollider::DeformingMeshCollider(const TriMesh& rest, const DeformingMeshOptions& options,
                                             MeshFrameFn frames, Progress* progress)
    : mOptions(options), mFrames(std::move(frames)) {
    if (!(options.fps > 0)) throw ValueError("deforming mesh collider '" + rest.name + "': fps must be > 0");
    if (!mFrames) throw ValueError("deforming mesh collider '" + rest.name + "': no mesh sequence to read frames from");
    build(rest, progress);
    setName(rest.name);
}

void DeformingMeshCollider::build(TriMesh mesh, Progress* progress) {
    const auto t0 = std::chrono::steady_clock::now();
    mLevelSet = makeMeshCollider(mesh, mOptions.levelSet, progress);
    mMesh = std::move(mesh);
    mRebuildMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++mRebuilds;
}

void DeformingMeshCollider::setFrame(int frame, Progress* progress) {
    if (frame == mFrame) return;
    const std::string where = "collider " + name() + ": frame " + std::to_string(frame);
    try {
        TriMesh previous;
        bool havePrevious = false;
        if (frame - 1 >= mOptions.firstFrame) {
            if (mFrame != kRestFrame && mFrame == frame - 1) {
                previous = mMesh;
            } else {
                previous = mFrames(frame - 1);
            }
            havePrevious = true;
        }
        TriMesh now = mFrames(frame);
        mVelocity.clear();
        if (havePrevious) {
            if (previous.vertices.size() == now.vertices.size()) {
                mVelocity.resize(now.vertices.size());
                for (size_t i = 0; i < mVelocity.size(); ++i)
                    mVelocity[i] = (Vec3d(now.vertices[i]) - Vec3d(previous.vertices[i])) * mOptions.fps;
            } else if (!mWarnedCounts) {
                mWarnedCounts = true;
                if (progress)
                    progress->warn("collider " + name() + ": frames " + std::to_string(frame - 1) + " and " +
                                   std::to_string(frame) + " have different vertex counts (" +
                                   std::to_string(previous.vertices.size()) + " vs " +
                                   std::to_string(now.vertices.size()) +
                                   "): its surface velocity is taken as zero where counts differ");
            }
        }
        build(std::move(now), progress);
        mClosest = mVelocity.empty() ? ClosestPointGrid() : ClosestPointGrid(mMesh);
        mFrame = frame;
    } catch (const Cancelled&) {
        throw;
    } catch (const IoError& e) {
        throw IoError(where + ": " + e.what());
    } catch (const FormatError& e) {
        throw FormatError(where + ": " + e.what());
    } catch (const ValueError& e) {
        throw ValueError(where + ": " + e.what());
    }
}

double DeformingMeshCollider::restSignedDistance(const Vec3d& p, Vec3d* normal) const {
    return mLevelSet->signedDistance(p, normal);
}

Vec3d DeformingMeshCollider::deformationVelocity(const Vec3d& p) const {
    if (mVelocity.empty()) return {};
    const ClosestPoint c = mClosest.closest(p);
    if (c.triangle < 0) return {};
    const auto& t = mMesh.triangles[size_t(c.triangle)];
    return mVelocity[size_t(t[0])] * c.weights[0] + mVelocity[size_t(t[1])] * c.weights[1] +
           mVelocity[size_t(t[2])] * c.weights[2];
}

}  // namespace hairsr
