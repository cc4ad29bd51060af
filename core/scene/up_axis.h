// SPDX-License-Identifier: GPL-3.0-or-later
// Which way a groom hangs, against the scene's up axis (`up_axis`, docs/formats.md): a groom made
// in a +Z-up (Blender) or +X-up tool and read into a +Y-up scene hangs sideways once gravity
// pulls along -Y; the scene reader cannot tell, but the strands can.
#pragma once

#include <optional>
#include <string>

#include "core/base/vec.h"
#include "core/scene/enums.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// The mean root-to-tip direction of a groom's strands (each strand's unit direction weighted
/// equally) and the signed axis it lies closest to.
struct GroomDirection {
    Vec3d mean;                  ///< length in [0, 1]: 1 when every strand points the same way
    UpAxis axis = UpAxis::NegY;  ///< the signed axis of mean's largest component
};

/// The groom's direction; empty when it has no strand longer than zero.
std::optional<GroomDirection> groomDirection(const StrandSet& groom);

/// A warning when the groom looks like it hangs along another axis than the scene's up axis:
/// the mean root-to-tip direction is clear (length >= `minStrength`) and lies closest to an axis
/// other than +up (hair standing up, a mohawk) and -up (hair hanging down). Names the axis it
/// runs along and the `up_axis` that would make it hang down. Empty when nothing looks wrong.
std::string upAxisWarning(const StrandSet& groom, UpAxis up, double minStrength = 0.3);

}  // namespace hairsr
