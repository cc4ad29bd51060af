// SPDX-License-Identifier: GPL-3.0-or-later
// Growing a dense rest groom from guides (input (a) of docs/architecture.md, guides only):
// roots scattered over the scalp by area, rest shapes interpolated from the guides in their root
// frames (like DCC child hair); and TressFX-style follow hairs (a random root offset around each
// guide, the guide's shape translated). Deterministic for a given seed.
#pragma once

#include <cstdint>

#include "core/scalp/scalp.h"

namespace hairsr {

/// `count` dense strands on `scalp`: roots uniform by area, each rest shape the Delaunay (UV)
/// blend of the guides' shapes expressed in their root frames, placed in the new root's frame.
/// `guidesRest` must be uniform (same samples). Sets roots, rootUVs, restLengths, isGuide = 0 and
/// guideIds = the guide with the largest weight. Throws ValueError.
StrandSet growFromGuides(const Scalp& scalp, const StrandSet& guidesRest, size_t count, uint64_t seed = 1);

/// TressFX follow hairs: for each guide, `perGuide` followers whose points are the guide's
/// points translated by a random offset perpendicular to the guide's first segment, uniform in a disk of
/// `radius` scene units. Followers get guideIds = the guide, isGuide = 0. When `scalp` is
/// non-null their roots are bound to it. Throws ValueError.
StrandSet growFollowHairs(const StrandSet& guidesRest, uint32_t perGuide, double radius, uint64_t seed = 1,
                          const Scalp* scalp = nullptr);

}  // namespace hairsr
