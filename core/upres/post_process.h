// SPDX-License-Identifier: GPL-3.0-or-later
// Post-process of synthesised strands: follow-the-leader length projection (Mueller, Kim,
// Chentanez 2012, "Fast Simulation of Inextensible Hair and Fur": each particle placed on the ray
// from its already-placed parent at the rest length, root to tip, which restores every segment
// exactly), then collision projection along the colliders' signed-distance gradient, repeated
// until both hold within tolerance. Roots are kinematic (attached to the scalp) and never moved.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/base/vec.h"
#include "core/collide/collider.h"

namespace hairsr {

class Progress;
class ColliderQuery;

/// Signed distance in scene units at a world point (negative inside); writes the outward unit
/// gradient to `normal` when non-null. Must be thread-safe (called from parallel loops).
using SignedDistance = std::function<double(const Vec3d& p, Vec3d* normal)>;

/// The union of colliders (minimum signed distance) as a SignedDistance. The colliders must
/// outlive the returned function and keep their transforms while it is used.
inline SignedDistance signedDistanceOf(std::vector<const Collider*> colliders) {
    return [colliders = std::move(colliders)](const Vec3d& p, Vec3d* normal) {
        double best = 1e300;
        for (const Collider* c : colliders) {
            Vec3d n;
            double d = c->signedDistance(p, normal ? &n : nullptr);
            if (d < best) { best = d; if (normal) *normal = n; }
        }
        return best;
    };
}

struct PostProcessOptions {
    bool lengths = true;            ///< run length projection (needs rest lengths)
    bool collisions = true;         ///< run collision projection (needs a signed distance)
    double margin = 0;              ///< scene units: samples are kept at SDF >= margin
    double lengthTolerance = 1e-4;  ///< relative: |L - L0| <= tol * L0 per segment (+ round-off)
    double collisionTolerance = 1e-6; ///< scene units: SDF >= margin - tol counts as outside
    int maxIterations = 4;          ///< length + collision passes over a strand, >= 1
    /// The signed distance changes by at most this factor times the distance moved (1 for an
    /// exact distance; a trilinear level set stays below sqrt(3), and the box bound of
    /// core/pipeline/dense_frames.cpp is 1). Samples placed at rest length from a parent that is
    /// farther than margin + sdfLipschitz * length from every collider are then outside without
    /// a query, and the queries are skipped; the positions are the same as with every sample
    /// queried (tests/core/upres/test_post_process.cpp). 0 = query every sample.
    double sdfLipschitz = 2.0;
    /// Strand visiting order with collisions (a permutation of the strands, e.g. spatialOrder()
    /// of the rest groom computed once); null = spatialOrder() of these positions, every call.
    /// The order changes no result. ValueError when it is not a permutation.
    const std::vector<uint32_t>* order = nullptr;
    /// Throws ValueError naming the field and its unit.
    void validate() const;
};

struct PostProcessReport {
    int iterations = 0;             ///< the most passes any strand took
    bool converged = true;          ///< both conditions hold within tolerance
    bool lengthsRun = false, collisionsRun = false;
    double maxLengthError = 0;      ///< max over segments of |L - L0| / L0 (absolute for L0 = 0)
    double minSignedDistance = 1e300; ///< over non-root samples, scene units (collisions run)
    /// Non-root samples left closer than `margin - collisionTolerance` to a collider (or inside
    /// it) when the post-process ends (collisions run); 0 when converged.
    size_t samplesInside = 0;
    size_t samplesPushed = 0;       ///< samples moved by collision projection (all rounds)
};

/// [strands + 1] offsets of `strands` strands of `samples` points each.
std::vector<uint32_t> uniformOffsets(size_t strands, uint32_t samples);

/// Follow-the-leader from root to tip: point i moves onto the ray from point i-1 through its
/// current position, at restLengths[i] (the segment ending at i). A zero-length direction keeps
/// the previous segment's direction. `positions` [points] scene units, `offsets` [strands + 1],
/// `restLengths` [points]. Throws ValueError on size mismatch.
void lengthProjection(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                      const std::vector<float>& restLengths);

/// Moves every non-root sample with SDF < margin out along the gradient (a few Newton steps).
/// Returns the number of samples moved.
size_t collisionProjection(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                           const SignedDistance& sdf, double margin);

/// Length and collision projection interleaved per particle. A strand whose pass leaves a sample
/// inside the margin or a segment off its rest length gets another pass, up to maxIterations
/// passes; strands that hold are not walked again. When some strand still does not hold, a last
/// collision pass leaves every sample outside (its lengths then hold only approximately;
/// converged = false). A stage is skipped when
/// disabled, `restLengths` is empty (lengths) or `sdf` is null/empty (collisions). With collisions,
/// strands are visited in the spatial (Morton) order of their roots, so that neighbouring queries
/// hit the same voxels in the cache; every strand is processed alone, so results do not depend
/// on the order or on the thread count. Strands are walked 64 at a time, each stage of a sample
/// for all of them in turn (docs/architecture.md, "The post-process"). Throws Cancelled through
/// `progress`.
PostProcessReport postProcess(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                              const std::vector<float>& restLengths, const SignedDistance* sdf,
                              const PostProcessOptions& options = {}, Progress* progress = nullptr);

/// The same with a ColliderSet's inlined query (core/collide/collider_query.h) as the signed
/// distance, the form the bake uses: the same positions as postProcess() with a SignedDistance
/// that answers as the query does, computed without a function call per sample. Null or empty:
/// no collision stage.
PostProcessReport postProcess(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                              const std::vector<float>& restLengths, const ColliderQuery* colliders,
                              const PostProcessOptions& options = {}, Progress* progress = nullptr);

/// Lengths only (no collision stage): postProcess(..., (const SignedDistance*)nullptr, ...).
PostProcessReport postProcess(std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                              const std::vector<float>& restLengths, std::nullptr_t,
                              const PostProcessOptions& options = {}, Progress* progress = nullptr);

/// Strand indices sorted by the Morton code of their roots (positions [points], `offsets`
/// [strands + 1]): neighbours in this order are neighbours on the scalp, so their signed-distance
/// queries hit the same voxels in the cache. ValueError on a bad layout.
std::vector<uint32_t> spatialOrder(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets);

/// Whether the post-process places and stores samples four strands at a time in AVX2 registers:
/// the processor has AVX2 and setPostProcessVectorized(false) did not turn it off. The vector
/// path and the scalar one give the same bits (the same operations in the same order).
bool postProcessVectorized();
/// Turns the AVX2 path off (false) or back on, process-wide: for tests and benchmarks that
/// compare it with the scalar path.
void setPostProcessVectorized(bool on);

/// Max over segments of |L - L0| / L0 (|L| for L0 = 0).
double maxLengthError(const std::vector<Vec3f>& positions, const std::vector<uint32_t>& offsets,
                      const std::vector<float>& restLengths);

}  // namespace hairsr
