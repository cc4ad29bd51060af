// SPDX-License-Identifier: GPL-3.0-or-later
// A scene: what one bake, simulation or training run works on. This is the in-memory form;
// io/scene/scene_file.h reads and writes the versioned JSON file (`"hairsr_scene": 1`).
// Paths here are absolute (the reader resolves them against the scene file's folder).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/scene/enums.h"
#include "core/scene/motion.h"
#include "core/scene/sim_params.h"

namespace hairsr {

/// Frame numbers a scene or an option may use: |frame| <= kMaxFrameNumber (so frame loops and
/// frame counts never overflow an int).
constexpr int kMaxFrameNumber = 10000000;
/// Frames per second a scene may use: (0, kMaxFps].
constexpr double kMaxFps = 10000;

struct MeshSource {
    std::filesystem::path path;   ///< OBJ, PLY, FBX, glTF, ... (through assimp)
    std::string object;           ///< object/mesh name inside the file; empty = all meshes
    double unitScale = 1.0;       ///< file units -> scene units (a centimetre mesh in a metre scene: 0.01)
    bool empty() const { return path.empty(); }
};

struct GroomSource {
    std::filesystem::path path;
    std::string format = "auto";  ///< auto | hair | data | tfx | obj | abc
    double unitScale = 1.0;       ///< multiplies the file's coordinates into scene units
};

enum class ColliderShape { Mesh, Sphere, Capsule };
inline constexpr EnumName<ColliderShape> kColliderShapeNames[] = {
    {ColliderShape::Mesh, "mesh", "a triangle mesh file, as a level set"},
    {ColliderShape::Sphere, "sphere", "an analytic sphere (center, radius)"},
    {ColliderShape::Capsule, "capsule", "an analytic capsule (segment a-b, radius)"},
};
/// Static: fixed in the world. Head: follows the head motion. Own: its own keyframed motion.
/// Deforming: a mesh given per frame (`sequence`), in world coordinates, not moved by transforms.
enum class ColliderAttach { Static, Head, Own, Deforming };
inline constexpr EnumName<ColliderAttach> kColliderAttachNames[] = {
    {ColliderAttach::Static, "static", "fixed in the world"},
    {ColliderAttach::Head, "head", "follows the head motion"},
    {ColliderAttach::Own, "own", "its own keyframed motion"},
    {ColliderAttach::Deforming, "deforming", "a mesh per frame (sequence), level set rebuilt per frame"},
};

struct ColliderDesc {
    std::string name;
    ColliderShape shape = ColliderShape::Sphere;
    MeshSource mesh;             ///< for Mesh
    Vec3d center;                ///< Sphere centre, scene units (rest pose)
    Vec3d a, b;                  ///< Capsule segment ends, scene units (rest pose)
    double radius = 0;           ///< Sphere / capsule radius, scene units
    double voxelSize = 0;        ///< Mesh: level-set voxel edge, scene units; 0 = automatic
    ColliderAttach attach = ColliderAttach::Head;
    RigidMotion motion;          ///< for Own
    /// For Deforming: the per-frame mesh files, one run of '#' in the name standing for the
    /// frame number zero-padded to the run's length ("body/body.####.obj"), resolved against
    /// the scene file's folder. Same unit_scale as `mesh`; world coordinates, not carried by
    /// the head motion. `mesh` is the rest pose (groom checks, the state before the first frame).
    std::filesystem::path sequence;
};

/// How dense hair is made from guides (the `upres` section of a scene file).
struct UpresSettings {
    GroomRole groomRole = GroomRole::Dense;  ///< what the groom file holds (kGroomRoleNames)
    uint32_t denseCount = 10000;      ///< strands to grow when groomRole is Guides
    double guideRatio = 0.1;          ///< guides / dense strands when choosing guides (0, 1]
    GuideSelection guideSelection = GuideSelection::FarthestPoint;  ///< kGuideSelectionNames
    GridLayout grid = GridLayout::Auto;  ///< kGridLayoutNames: how the grids cover the chart
    int lrSize = 16;                  ///< low-resolution grid, texels per side
    int hrSize = 32;                  ///< high-resolution grid, texels per side (2x or 4x lr)
    Method method = Method::Sr;       ///< default method of hairsr-bake / upres (kMethodNames)
    GiMode field = GiMode::Deformation;  ///< what field images hold (kFieldModeNames): root-frame
                                         ///< offsets or per-segment rotations
    std::filesystem::path model;      ///< SR model file; empty = the shipped default model
    double scalpRadius = 0;           ///< scene units: scalp faces within this of a root when
                                      ///< the scalp is found on a head mesh; 0 = automatic
    ParamMethod parameterization = ParamMethod::Lscm;  ///< kParamMethodNames
    uint64_t seed = 1;                ///< guide choice, grown roots, follow offsets
};

/// `guides.substeps` "auto": the cheapest count whose guide simulation moves by less than 1% of
/// strand length when doubled (core/pipeline/guide_sim.h).
constexpr int kGuideSubstepsAuto = 0;

/// The unit vector of an up axis (+Y = (0, 1, 0)).
Vec3d upVector(UpAxis axis);
/// Standard gravity along -up, m/s^2 (+Y: (0, -9.81, 0), the SimParams default).
Vec3d defaultGravity(UpAxis axis);

struct SceneDesc {
    std::filesystem::path file;       ///< the scene file itself (empty when built in code)
    MeshSource scalp;                 ///< the scalp patch (or a head mesh it is found on)
    GroomSource groom;
    std::filesystem::path guideCache; ///< optional animated guide cache simulated by a DCC
    /// Substeps per frame of the guide simulation (`guides.substeps`): a count in [1, 1000], or
    /// kGuideSubstepsAuto (the default). sim.substeps is the full simulation's (method sim).
    int guideSubsteps = kGuideSubstepsAuto;
    UpAxis upAxis = UpAxis::PosY;     ///< `up_axis`; sim.gravity defaults to -9.81 m/s^2 along it
    std::vector<ColliderDesc> colliders;
    RigidMotion headMotion;
    int frameStart = 1, frameEnd = 1; ///< inclusive frame range
    double fps = 24.0;
    double metresPerUnit = 1.0;       ///< metres in one scene unit (0.01 for centimetres)
    uint32_t samples = 0;             ///< resample strands to this many points; 0 = keep
    std::filesystem::path output;     ///< default output cache
    SimParams sim;
    UpresSettings upres;

    int frameCount() const { return frameEnd - frameStart + 1; }
    Vec3d up() const { return upVector(upAxis); }
    /// The transform of a collider at `frame` (rest pose to world).
    RigidTransform colliderTransform(const ColliderDesc& c, double frame) const;
};

}  // namespace hairsr
