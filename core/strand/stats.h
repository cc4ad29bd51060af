// SPDX-License-Identifier: GPL-3.0-or-later
// Summary statistics of a strand set, for `hairsr info` and sanity checks.
#pragma once

#include <cstdint>

#include "core/strand/strand_set.h"

namespace hairsr {

struct StrandStats {
    size_t strands = 0;
    size_t points = 0;
    size_t guides = 0;
    uint32_t minPoints = 0, maxPoints = 0;
    double minLength = 0, maxLength = 0, meanLength = 0;           ///< scene units
    double minSegment = 0, maxSegment = 0, meanSegment = 0;        ///< scene units
    size_t zeroLengthSegments = 0;
    Box3d bounds;
};

StrandStats computeStats(const StrandSet& strands);

}  // namespace hairsr
