// SPDX-License-Identifier: GPL-3.0-or-later
// Exact merge of curve caches that each hold a contiguous range of one shot's frames (the
// chunks a farm bakes in parallel) into one cache of the whole range. Every sample of the
// merged cache (positions, velocities, bounds, the static properties) is the chunk's sample
// as stored, so chunks that are bit-identical to the same frames of a whole bake merge into a
// cache bit-identical in its samples to that bake. The writer's deduplication applies across
// chunks (identical samples are stored once) and the output is written to a temporary name
// and renamed when complete (core/base/atomic_file.h).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/base/progress.h"

namespace hairsr {

struct CacheMergeOptions {
    /// Frames the merged cache must cover exactly (inclusive). Both 0: whatever the chunks
    /// hold, as long as they are contiguous. A farm passes the shot's range so that a missing
    /// first or last chunk is an error, not a shorter cache.
    int expectFirst = 0, expectLast = 0;
    /// Archive `_ai_DateWritten` of the output; empty: the current local time.
    std::string dateWritten;
};

struct CacheMergeResult {
    int firstFrame = 0, lastFrame = 0;  ///< scene frames of the merged cache (inclusive)
    int frames = 0;                     ///< samples written
    size_t curves = 0, points = 0;
    size_t chunks = 0;
};

/// One static (not animated) property of a cache, as bytes, for equality checks: what must
/// be the same in every chunk of one shot. `name` is shown in error messages.
struct CacheStaticAttribute {
    std::string name;
    std::string bytes;
};

/// Every static attribute the cache reader exposes for `path`, in a fixed order: the curves
/// object's path, application and description, time sampling (seconds per sample), topology
/// (nVertices), basis/type/wrap, widths and their scope, whether velocities are stored.
/// Throws what CurveCacheReader throws.
std::vector<CacheStaticAttribute> cacheStaticAttributes(const std::filesystem::path& path);

/// Merges `chunks` (in any order; sorted by first frame) into `output`.
/// Checks, before anything is written: at least one chunk; no chunk is the output; every
/// chunk's static attributes equal the first chunk's (ValueError naming both files and the
/// attribute); each chunk starts on the frame after the previous one ends (ValueError naming
/// the gap or overlap); the frames cover [expectFirst, expectLast] when given. `progress`
/// (may be null) sees one "merge" report per frame and can cancel (the temporary output is
/// removed). Throws IoError/FormatError from reading or writing.
CacheMergeResult mergeCurveCaches(const std::vector<std::filesystem::path>& chunks,
                                  const std::filesystem::path& output,
                                  const CacheMergeOptions& options = {},
                                  Progress* progress = nullptr);

}  // namespace hairsr
