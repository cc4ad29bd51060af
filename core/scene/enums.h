// SPDX-License-Identifier: GPL-3.0-or-later
// The named choices of a scene and of a bake, each with its one name table (core/base/
// enum_names.h): the scene reader, the command-line options, error messages and docs all take
// their names from here.
#pragma once

#include "core/base/enum_names.h"

namespace hairsr {

/// How a bake makes its dense strands (docs/cli.md, `--method`; the scene's `upres.method`).
enum class Method { Sim, Interp, InterpFtl, Follow, Paper, PaperTri, Delaunay, Field, Sr };

inline constexpr EnumName<Method> kMethodNames[] = {
    {Method::Sim, "sim", "simulate every dense strand (the full simulation, the ground truth)"},
    {Method::Interp, "interp", "4 nearest guides, inverse-distance weights (DCC child hair); no post-process"},
    {Method::InterpFtl, "interp-ftl", "interp, then follow-the-leader lengths and collisions"},
    {Method::Follow, "follow", "TressFX follow hairs (guide translated by the root offset); no post-process"},
    {Method::Paper, "paper", "the seed paper: LR geometry image, bilinear HR image, quad blend"},
    {Method::PaperTri, "paper-tri", "the paper's blend over the guides' Delaunay triangle"},
    {Method::Delaunay, "delaunay", "guide deformations interpolated over the Delaunay triangulation"},
    {Method::Field, "field", "the LR field image bilinearly upsampled (network-free)"},
    {Method::Sr, "sr", "the super-resolution network (the default)"},
};

/// The name of a method ("sim", "interp", ...).
inline const char* methodName(Method m) { return enumName(kMethodNames, m); }
/// The method named `name`; ValueError listing every name otherwise.
inline Method parseMethod(const std::string& name) { return parseEnum(kMethodNames, name, "method"); }
/// True for every method that makes dense strands from guides (all but Sim).
inline bool usesGuides(Method m) { return m != Method::Sim; }
/// interp and follow are the baselines as DCCs and TressFX give them: no post-process.
inline bool isRawBaseline(Method m) { return m == Method::Interp || m == Method::Follow; }

/// What a geometry image's channels hold (core/gi/geometry_image.h). A scene's `upres.field`
/// takes the two field modes (kFieldModeNames); Paper is the seed paper's position image.
enum class GiMode { Paper, Deformation, Rotation };

inline constexpr EnumName<GiMode> kGiModeNames[] = {
    {GiMode::Paper, "paper", "positions normalised to the simulation box (the seed paper, Eq. 1)"},
    {GiMode::Deformation, "displacement", "root-frame offsets of every sample from its rest position"},
    {GiMode::Rotation, "rotation", "per-segment rotations in the root frame (keeps lengths by construction)"},
};
/// The field modes a scene may choose (`upres.field`).
inline constexpr EnumName<GiMode> kFieldModeNames[] = {
    {GiMode::Deformation, "displacement", "root-frame offsets of every sample from its rest position"},
    {GiMode::Rotation, "rotation", "per-segment rotations in the root frame (keeps lengths by construction)"},
};

/// What the scene's groom file holds (`upres.groom_role`).
enum class GroomRole { Dense, Guides };

inline constexpr EnumName<GroomRole> kGroomRoleNames[] = {
    {GroomRole::Dense, "dense", "the groom is the dense hair; guides are chosen from it"},
    {GroomRole::Guides, "guides", "the groom holds the guides; dense strands are grown from them"},
};

/// How guides are chosen from a dense groom (`upres.guide_selection`; core/gi/guide_select.h).
enum class GuideSelection {
    NearestToGrid,  ///< per occupied grid cell, the strand nearest the cell centre
    FarthestPoint   ///< greedy farthest-point sampling in UV, seeded start
};

inline constexpr EnumName<GuideSelection> kGuideSelectionNames[] = {
    {GuideSelection::FarthestPoint, "farthest", "farthest-point sampling of the root UVs"},
    {GuideSelection::NearestToGrid, "grid", "the strand nearest each occupied LR grid cell's centre"},
};

/// How the geometry-image grids are laid over the scalp chart (`upres.grid`; core/gi/grid.h,
/// adaptGrids).
enum class GridLayout {
    Auto,   ///< a window around the roots with square texels when their UV box is long and narrow
    Square  ///< always the whole UV square, lr x lr and hr x hr texels
};

inline constexpr EnumName<GridLayout> kGridLayoutNames[] = {
    {GridLayout::Auto, "auto", "the whole UV square, or a window around the roots when they form a long, narrow strip"},
    {GridLayout::Square, "square", "always the whole UV square"},
};

/// Which CGAL Surface_mesh_parameterization solver maps the scalp to the plane
/// (`upres.parameterization`; core/scalp).
enum class ParamMethod {
    Lscm,  ///< least-squares conformal maps (Levy et al. 2002), free border, one linear solve
    Arap   ///< as-rigid-as-possible (Liu et al. 2008), less area distortion, iterative
};

inline constexpr EnumName<ParamMethod> kParamMethodNames[] = {
    {ParamMethod::Lscm, "lscm", "least-squares conformal maps: one linear solve"},
    {ParamMethod::Arap, "arap", "as-rigid-as-possible: less area distortion, iterative"},
};

/// The scene's up axis (`up_axis`): gravity's default points along its opposite, previews stand
/// on it, and a groom that hangs along another axis is warned about (core/scene/up_axis.h).
enum class UpAxis { PosX, NegX, PosY, NegY, PosZ, NegZ };

inline constexpr EnumName<UpAxis> kUpAxisNames[] = {
    {UpAxis::PosY, "+Y", "+Y up (Maya, Houdini, Unreal's FBX export, glTF; the default)"},
    {UpAxis::PosZ, "+Z", "+Z up (Blender, 3ds Max, Unreal)"},
    {UpAxis::PosX, "+X", "+X up"},
    {UpAxis::NegX, "-X", "-X up"},
    {UpAxis::NegY, "-Y", "-Y up"},
    {UpAxis::NegZ, "-Z", "-Z up"},
};

}  // namespace hairsr
