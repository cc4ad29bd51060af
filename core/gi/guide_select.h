// SPDX-License-Identifier: GPL-3.0-or-later
// Choosing guides from a dense groom (input (b) of docs/architecture.md): farthest-point sampling
// of the root UVs, or the strand nearest to the centre of each occupied cell of a UV grid.
// Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <vector>

#include "core/gi/grid.h"
#include "core/scene/enums.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// round(ratio * strands), at least 1. Throws ValueError unless 0 < ratio <= 1.
size_t guideCountForRatio(size_t strands, double ratio);

/// Farthest-point sampling: `count` distinct indices into `uvs` (all when count >= size),
/// in selection order. The first is drawn with `seed`; ties go to the lower index.
std::vector<uint32_t> selectGuidesFarthestPoint(const std::vector<Vec2f>& uvs, size_t count, uint64_t seed);

/// For every cell of `grid` holding at least one root, the root nearest to the cell centre
/// (ties: lower index). Sorted by index.
std::vector<uint32_t> selectGuidesNearGrid(const std::vector<Vec2f>& uvs, const GridSpec& grid);

/// NearestToGrid with the square grid whose occupied-cell count is closest to `count`.
std::vector<uint32_t> selectGuidesNearGrid(const std::vector<Vec2f>& uvs, size_t count);

/// Dispatch on `method` with a ratio in (0, 1] (5-20% is usual).
std::vector<uint32_t> selectGuides(const std::vector<Vec2f>& uvs, double ratio, GuideSelection method,
                                   uint64_t seed = 1);

/// The guide strands picked by `indices` from `dense` (which needs rootUVs or not): a copy of
/// those strands with every per-strand array, isGuide = 1 and guideIds = -1. Marks them in
/// `dense`: isGuide = 1 and guideIds = the guide's index; other strands keep guideIds = -1.
/// Throws ValueError for an index out of range or a repeated index.
StrandSet extractGuides(StrandSet& dense, const std::vector<uint32_t>& indices);

}  // namespace hairsr
