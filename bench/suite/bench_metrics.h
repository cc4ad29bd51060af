// SPDX-License-Identifier: GPL-3.0-or-later
// Quality metrics of `hairsr bench` and `hairsr compare`, computed by streaming two animated
// curve caches frame by frame (memory: three frames of the cache and one of the reference):
//   position error  per sample |x - x_gt|, every sample of every frame: the metric of
//                   core/learn/metrics.h (mean, p95 in scene units, mean relative to the
//                   sample's strand rest length);
//   length error    per strand and frame |L - L0| / L0: mean and max;
//   penetration     fraction of samples with collider SDF < -tolerance, and fraction of strands
//                   with more than 30% of their samples inside (per frame, averaged);
//   jitter          mean |x(t+1) - 2 x(t) + x(t-1)| over samples and interior frames (scene
//                   units; the ratio to the ground truth's is taken by the caller).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/base/progress.h"
#include "core/collide/collider_set.h"
#include "core/learn/metrics.h"
#include "core/scene/scene.h"

namespace hairsr {

struct MetricsOptions {
    double penetrationTolerance = 2e-4;  ///< scene units: a sample counts as inside below -this
    double insideStrandFraction = 0.3;   ///< a strand is "inside" above this fraction of samples
};

struct CacheMetrics {
    size_t strands = 0, points = 0;
    int frames = 0;
    double posErrMean = 0;      ///< scene units
    double posErrMeanRel = 0;   ///< fraction of the strand's rest length
    double posErrP95 = 0;       ///< scene units (from a log histogram, within 1.2%)
    double posErrMax = 0;       ///< scene units
    double lenErrMean = 0;      ///< fraction
    double lenErrMax = 0;       ///< fraction
    double penetration = 0;     ///< fraction of samples (0 without colliders)
    double penetrationStrands = 0;  ///< fraction of strands with > 30% samples inside
    double jitter = 0;          ///< scene units per frame^2; 0 with fewer than 3 frames
};

/// Streams `cache` against `reference` (the same topology and frame count; ValueError naming
/// both files otherwise). `restLengths` [strands] L0 of every strand, scene units (each > 0).
/// `scene` and `colliders` (both may be null: no penetration) pose the colliders at each
/// frame of the cache. Throws IoError / FormatError from the reader, Cancelled via `progress`.
CacheMetrics compareCaches(const std::filesystem::path& cache, const std::filesystem::path& reference,
                           const std::vector<double>& restLengths, const SceneDesc* scene,
                           ColliderSet* colliders, const MetricsOptions& options = {},
                           Progress* progress = nullptr);

}  // namespace hairsr
