// SPDX-License-Identifier: GPL-3.0-or-later
// A ColliderSet's signed distance for tight loops: a snapshot of the set at one frame (each
// collider's transforms and, for a level set, its dense grid) whose query is inline, so that the
// post-process asks it millions of times a frame without a std::function, a virtual call and a
// transform call per sample. It answers what ColliderSet::signedDistance() answers, bit for
// bit (tests/core/collide/test_collider_query.cpp). Spheres and capsules are answered inline
// too (analytic_shape.h); other colliders (a level set too large to copy) through their virtual
// query.
//
// Optional bounding boxes (DenseFrames): one world box per collider, grown by `grow`. A collider
// whose grown box does not hold the point answers the distance to the box plus `grow` instead of
// reading its grid: a lower bound of its distance that is above `grow`. With `grow` at least the
// collision margin, every answer below the margin (a sample to push out, and its normal) is the
// set's exact one, so the post-process moves every sample as with the exact distance; answers
// above it may be lower bounds, which is all the post-process needs there.
#pragma once

#include <algorithm>
#include <limits>
#include <vector>

#include "core/base/vec.h"
#include "core/collide/analytic_shape.h"
#include "core/collide/collider_set.h"
#include "core/collide/dense_level_set.h"

namespace hairsr {

/// The bounds of a collider at its current transform: its rest bounds' 8 corners carried to the
/// world, boxed; empty when the collider is unbounded (Collider::restBounds() empty).
Box3d worldBounds(const Collider& collider);

class ColliderQuery {
public:
    ColliderQuery() = default;
    /// Snapshots `set` as it is posed now (transforms, deforming colliders' current frames).
    /// Build it again after ColliderSet::setTransforms() or setFrame(). The set must outlive it.
    explicit ColliderQuery(const ColliderSet& set);

    /// Answers for a collider away from its box with a lower bound (see the file comment).
    /// `worldBoxes` [colliders], each collider's bounds at this frame; an empty box (an unbounded
    /// collider) turns the test off. `grow` >= 0, scene units, added on every side.
    void setBounds(const std::vector<Box3d>& worldBoxes, double grow);

    bool empty() const { return mSet == nullptr || mEntries.empty(); }
    /// Colliders answered without a virtual call (a dense grid, a sphere or a capsule).
    size_t inlined() const;

    /// Signed distance at world point `p`, scene units (negative inside); writes the outward
    /// unit normal to `normal` when non-null. Thread-safe.
    double operator()(const Vec3d& p, Vec3d* normal) const { return nearest(p, normal, nullptr); }
    /// As above, and the index of the collider that gave the answer to `which` (the first with
    /// the smallest, as ColliderSet::signedDistance() has it; -1 for an empty set).
    double operator()(const Vec3d& p, Vec3d* normal, int* which) const { return nearest(p, normal, which); }

    /// The solver's batch: one pack's lanes (batch() and lowerBounds() take any number of points;
    /// the post-process sends up to 64).
    static constexpr size_t kBatch = 8;
    /// `d[k]` = operator()(p[k], normals ? &normals[k] : nullptr) for k < n, bit
    /// for bit: the same operations in the same order, four points at a time in AVX2 registers
    /// where the processor has them (no fused multiply-add, so every rounding is the scalar
    /// one's). A point that needs what the vector path does not do (a voxel the dense copy
    /// lacks, a flat gradient, a collider asked through its class) is answered by operator().
    /// `which`, when non-null, gets each point's collider as operator()(p, normal, which) has it.
    void batch(const Vec3d* p, size_t n, double* d, Vec3d* normals, int* which = nullptr) const;
    /// `out[k]` = lowerBound(p[k]) for k < n, bit for bit, as batch().
    void lowerBounds(const Vec3d* p, size_t n, double* out) const;
    /// Whether batch() and lowerBounds() use AVX2 on this processor.
    static bool vectorized();

    /// A lower bound of operator()'s distance at `p`, from the colliders' bounding boxes and
    /// their grids' block bounds (DenseLevelSet::lowerBound()) alone: a read or two of small
    /// arrays. Where a collider has neither, its distance itself (operator() for it). The
    /// post-process asks this first: above the margin, the sample is not pushed, and the grid
    /// is not read.
    double lowerBound(const Vec3d& p) const {
        double best = std::numeric_limits<double>::infinity();
        for (size_t i = 0; i < mEntries.size(); ++i) {
            const Entry& e = mEntries[i];
            double d;
            if (mBoxed && !inside(mGrown[i], p)) {
                d = boxLowerBound(mGrown[i], p);
            } else if (e.grid && !e.grid->blockMin.empty()) {
                const Vec3d r = e.restFromWorld.apply(p);
                d = e.grid->lowerBound(r);
                if (d == -std::numeric_limits<double>::infinity()) d = one(e, p, nullptr);
            } else {
                d = one(e, p, nullptr);
            }
            best = std::min(best, d);
        }
        return best;
    }

private:
    friend struct ColliderQuerySimd;  // collider_query.cpp

    /// For `p` outside the grown box `b`: the distance to it plus the growth, a lower bound of
    /// the distance to the collider inside.
    double boxLowerBound(const Box3d& b, const Vec3d& p) const {
        return distance(p, cwiseMax(b.min, cwiseMin(p, b.max))) + mGrow;
    }
    static bool inside(const Box3d& b, const Vec3d& p) {
        return p.x >= b.min.x && p.x <= b.max.x && p.y >= b.min.y && p.y <= b.max.y && p.z >= b.min.z &&
               p.z <= b.max.z;
    }

    struct Entry {
        const Collider* collider = nullptr;
        const DenseLevelSet* grid = nullptr;  ///< null: ask the collider
        bool analytic = false;                ///< answered by `shape`
        AnalyticShape shape;
        RigidTransform restFromWorld, worldFromRest;
    };

    /// The minimum over the colliders, as ColliderSet::signedDistance() takes it; with boxes,
    /// a collider whose box does not hold `p` gives the box's lower bound.
    double nearest(const Vec3d& p, Vec3d* normal, int* which) const {
        double best = std::numeric_limits<double>::infinity();
        int bestIndex = -1;
        Vec3d n, bestN;
        if (mBoxed) bestN = Vec3d(0, 0, 1);
        for (size_t i = 0; i < mEntries.size(); ++i) {
            double d;
            if (!mBoxed || inside(mGrown[i], p)) {
                d = one(mEntries[i], p, normal ? &n : nullptr);
            } else {
                d = boxLowerBound(mGrown[i], p);
                n = Vec3d(0, 0, 1);
            }
            if (d < best) { best = d; bestIndex = int(i); bestN = n; }
        }
        if (normal) *normal = bestN;
        if (which) *which = bestIndex;
        return best;
    }
    /// One collider, as Collider::signedDistance() asks it.
    static double one(const Entry& e, const Vec3d& p, Vec3d* normal) {
        if (e.analytic) {
            Vec3d n;
            const double d = e.shape.signedDistance(e.restFromWorld.apply(p), normal ? &n : nullptr);
            if (normal) *normal = e.worldFromRest.applyVector(n);
            return d;
        }
        if (e.grid) {
            Vec3d n;
            double d;
            if (e.grid->query(e.restFromWorld.apply(p), normal ? &n : nullptr, d)) {
                if (normal) *normal = e.worldFromRest.applyVector(n);
                return d;
            }
        }
        return e.collider->signedDistance(p, normal);
    }

    const ColliderSet* mSet = nullptr;
    std::vector<Entry> mEntries;
    bool mBoxed = false;
    std::vector<Box3d> mGrown;  ///< the boxes grown by mGrow
    double mGrow = 0;
};

}  // namespace hairsr
