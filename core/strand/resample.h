// SPDX-License-Identifier: GPL-3.0-or-later
// Resampling strands to a fixed number of samples by arc length: the internal layout of
// geometry images and the solver. The original point counts are recorded in
// StrandSet::sourcePointCounts so that nothing about the input is lost.
#pragma once

#include "core/strand/strand_set.h"

namespace hairsr {

/// Returns a copy of `in` whose every strand has `samples` points (>= 2), placed at equal arc
/// length from root to tip on the original polyline (root and tip are kept exactly). Widths are
/// interpolated the same way; per-strand arrays are copied; restLengths are recomputed.
/// A strand of zero length (a follicle, or all points coincident) becomes `samples` copies of
/// its root. Throws ValueError for samples < 2 or a strand with no points.
StrandSet resampleByArcLength(const StrandSet& in, uint32_t samples);

}  // namespace hairsr
