// SPDX-License-Identifier: GPL-3.0-or-later
// Strand preview: a quick picture of a StrandSet (and the head meshes it grows on) so that a
// user sees a bake without a DCC. Meshes are flat-shaded solids in a z-buffer; strands are
// antialiased hairlines (Wu 1991) depth-tested against the meshes and drawn far-to-near
// strand by strand (a painter's order by each strand's middle point). Single-threaded and
// deterministic: the same input gives the same bytes.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/base/tri_mesh.h"
#include "core/base/vec.h"
#include "core/render/canvas.h"
#include "core/strand/strand_set.h"
#include "core/base/image.h"

namespace hairsr {

/// Where the preview looks from. Views are defined for a +Y-up scene: Front looks along -Z
/// (from +Z; image right = +X), Side looks along -X (from +X; image right = -Z), Top looks
/// along -Y (from +Y; image up = -Z, image right = +X). For another `up` the whole rig is
/// rotated by the smallest rotation taking +Y to `up` (so up = +Z gives Blender's front view,
/// from -Y looking along +Y).
struct PreviewCamera {
    enum class View { Front, Side, Top };
    View view = View::Front;
    Vec3d up{0, 1, 0};         ///< scene up axis (any non-zero length)
    bool perspective = false;  ///< false: orthographic
    double fovDegrees = 30;    ///< perspective: full field of view across min(width, height), (0, 170)
    double margin = 0.05;      ///< free border on each side, fraction of the picture, [0, 0.45]
};

enum class StrandColoring {
    RootToTip,  ///< gradient from rootColour at the root to tipColour at the tip
    PerGuide,   ///< one hue per guide id (strands without one: per strand index)
    Uniform,    ///< tipColour everywhere
};

struct StrandPreviewOptions {
    int width = 480, height = 480;  ///< pixels, each in [1, 16384]
    PreviewCamera camera;
    /// Drawn in a strip along the bottom edge (the fit leaves that strip free); "" = none.
    std::string caption;
    int textScale = 2;              ///< caption font pixel size in image pixels, [1, 16]
    /// Scene-unit box the camera fits; empty = the bounds of the strands and meshes. Pass the
    /// union over all frames (previewBounds) so the framing does not jump between frames.
    Box3d fitBounds;
    StrandColoring coloring = StrandColoring::RootToTip;
    Rgb background{36, 40, 48};
    Rgb rootColour{92, 58, 30};
    Rgb tipColour{238, 206, 150};
    Rgb meshColour{176, 168, 158};
    Rgb captionColour{235, 235, 235};
    float opacity = 0.85f;   ///< strand line opacity, (0, 1]
    /// Far strands are darkened by up to this fraction (0 = off), across the fitted box depth.
    float depthShade = 0.35f;
    /// Draw at most this many strands (every k-th, deterministic); 0 = all.
    size_t maxStrands = 0;

    /// Throws ValueError naming the field and its range.
    void validate() const;
};

/// Bounds (scene units) of the strands and meshes together; empty when there is nothing.
Box3d previewBounds(const StrandSet& strands, const std::vector<const TriMesh*>& meshes);

/// Renders an RGB picture [height x width x 3]. Empty input gives the background (and the
/// caption); a zero-size box (one point) is framed around its centre. Throws ValueError for
/// bad options, an inconsistent StrandSet, or a non-finite position ("strand preview: strand
/// 12, point 3: position is not finite ..."), or a bad mesh (named by its index and name).
/// Null mesh pointers are skipped.
Image8 renderStrands(const StrandSet& strands, const std::vector<const TriMesh*>& meshes,
                     const StrandPreviewOptions& options = {});

/// Tiles equally sized panels (same width, height and channels) left to right, top to bottom
/// into `columns` columns (clamped to the panel count) with `gap` pixels of `gapColour` between
/// them. Size: columns * w + (columns - 1) * gap by rows * h + (rows - 1) * gap; missing cells
/// of the last row are gapColour. Throws ValueError for no panels, columns < 1, gap < 0, or a
/// panel whose size or channel count differs (named by its index).
Image8 contactSheet(const std::vector<Image8>& panels, int columns, int gap = 2,
                    Rgb gapColour = {16, 16, 16});

}  // namespace hairsr
