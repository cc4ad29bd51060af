// SPDX-License-Identifier: GPL-3.0-or-later
// Internal: the CGAL-backed parameterisation of a disk-topology triangle mesh, and the 2D
// Delaunay triangulation. Each lives in its own leaf .cpp so that CGAL headers are compiled
// once and never reach a public header. Inputs are checked by the callers (Scalp::build).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/base/vec.h"
#include "core/scene/enums.h"

namespace hairsr {

namespace detail {

/// Parameterises a connected, consistently oriented, manifold triangle disk with CGAL.
/// `vertices` [V] scene units, `triangles` [T x 3]. Returns [V] UVs in the solver's own
/// (unnormalised) plane coordinates. Throws ParameterizationError with CGAL's message (CGAL's
/// std::cerr chatter is captured, never printed).
std::vector<Vec2d> parameterizeDiskCgal(const std::vector<Vec3d>& vertices,
                                        const std::vector<std::array<int32_t, 3>>& triangles,
                                        ParamMethod method);

/// Delaunay triangulation of 2D points (CGAL Delaunay_triangulation_2). Returns [T x 3]
/// counter-clockwise indices into `points`; duplicate points appear once (the first index).
/// Fewer than 3 non-collinear points give an empty result.
std::vector<std::array<int32_t, 3>> delaunay2dCgal(const std::vector<Vec2d>& points);

}  // namespace detail
}  // namespace hairsr
