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
    mState = build(rest, progress);
    setName(rest.name);
}

std::shared_ptr<DeformingMeshCollider::FrameState> DeformingMeshCollider::build(TriMesh mesh, Progress* progress) {
    const auto t0 = std::chrono::steady_clock::now();
    auto state = std::make_shared<FrameState>();
    state->levelSet = makeMeshCollider(mesh, mOptions.levelSet, progress);
    state->mesh = std::move(mesh);
    mRebuildMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ++mRebuilds;
    return state;
}

void DeformingMeshCollider::keep(int frame, const std::shared_ptr<FrameState>& state) {
    const TriMesh& m = state->mesh;
    state->bytes = state->levelSet->memoryBytes() + m.vertices.size() * (sizeof(Vec3f) + 2 * sizeof(Vec3d)) +
                   m.triangles.size() * (sizeof(m.triangles[0]) + 4 * sizeof(int32_t));
    if (state->bytes > mOptions.keepBytes) return;
    while (!mKeptOrder.empty() && mKeptBytes + state->bytes > mOptions.keepBytes) {
        auto it = mKept.find(mKeptOrder.front());
        mKeptBytes -= it->second->bytes;
        mKept.erase(it);
        mKeptOrder.erase(mKeptOrder.begin());
    }
    mKept[frame] = state;
    mKeptOrder.push_back(frame);
    mKeptBytes += state->bytes;
}

void DeformingMeshCollider::setFrame(int frame, Progress* progress) {
    if (frame == mFrame) return;
    if (auto it = mKept.find(frame); it != mKept.end()) {
        mState = it->second;
        mFrame = frame;
        ++mReuses;
        return;
    }
    const std::string where = "collider " + name() + ": frame " + std::to_string(frame);
    try {
        TriMesh previous;
        bool havePrevious = false;
        if (frame - 1 >= mOptions.firstFrame) {
            if (mFrame != kRestFrame && mFrame == frame - 1) {
                previous = mState->mesh;
            } else if (auto it = mKept.find(frame - 1); it != mKept.end()) {
                previous = it->second->mesh;
            } else {
                previous = mFrames(frame - 1);
            }
            havePrevious = true;
        }
        TriMesh now = mFrames(frame);
        std::vector<Vec3d> velocity;
        if (havePrevious) {
            if (previous.vertices.size() == now.vertices.size()) {
                velocity.resize(now.vertices.size());
                for (size_t i = 0; i < velocity.size(); ++i)
                    velocity[i] = (Vec3d(now.vertices[i]) - Vec3d(previous.vertices[i])) * mOptions.fps;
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
        std::shared_ptr<FrameState> state = build(std::move(now), progress);
        state->velocity = std::move(velocity);
        if (!state->velocity.empty()) state->closest = ClosestPointGrid(state->mesh);
        keep(frame, state);
        mState = std::move(state);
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
    return mState->levelSet->signedDistance(p, normal);
}

Vec3d DeformingMeshCollider::deformationVelocity(const Vec3d& p) const {
    const FrameState& s = *mState;
    if (s.velocity.empty()) return {};
    const ClosestPoint c = s.closest.closest(p);
    if (c.triangle < 0) return {};
    const auto& t = s.mesh.triangles[size_t(c.triangle)];
    return s.velocity[size_t(t[0])] * c.weights[0] + s.velocity[size_t(t[1])] * c.weights[1] +
           s.velocity[size_t(t[2])] * c.weights[2];
}

}  // namespace hairsr
