// SPDX-License-Identifier: GPL-3.0-or-later
// The set-up cache: what every bake of a scene would otherwise rebuild before its first frame,
// stored once in a file and read back by later bakes (farm chunks of a shot, a re-bake of the
// same scene). Today it holds the mesh colliders' OpenVDB level sets, the one large part of the
// set-up (docs/farm.md, "Set-up paid once per shot"); the scalp, guide choice and stencils take
// tens of milliseconds and are rebuilt.
//
// The file is an OpenVDB .vdb file (core/collide/mesh_level_set.h): one float grid per mesh
// collider, each with its key, what its level set is built from:
//   format       kSetupCacheFormat (this file's layout)
//   level_set    meshLevelSetVersion(): the OpenVDB version and the build rules
//   index, name  the collider's place in the scene's "colliders" and its name
//   mesh_hash    a 64-bit FNV-1a hash of the loaded mesh (vertices and triangles in scene
//                units: the mesh file's content, its object choice and unit_scale)
//   mesh_vertices, mesh_triangles, unit_scale, voxel_size (%.17g), band (voxels)
//   mesh_file    the mesh's path (shown in messages, not compared: a moved file is reused)
// A level set is read only when every compared field matches; otherwise it is rebuilt with a
// warning that names the file, the collider and what differs, and the file is written again
// (atomically, AtomicFile). A missing file is built and written; an unreadable one is rebuilt
// with a warning. So the cache never changes a result: a bake with it is bit-identical to one
// without (tests/job/test_setup_cache.cpp).
#pragma once

#include <filesystem>
#include <string>

#include "core/base/progress.h"
#include "core/collide/collider_set.h"
#include "core/collide/mesh_level_set.h"
#include "core/pipeline/colliders.h"
#include "io/scene/scene_data.h"

namespace hairsr {

/// Layout version of a set-up cache file; bump when its keys or contents change.
inline constexpr int kSetupCacheFormat = 1;

/// What a bake did with its set-up cache.
struct SetupCacheReport {
    std::filesystem::path file;
    int meshColliders = 0;  ///< rigid mesh colliders in the scene (the ones cached)
    int loaded = 0;         ///< level sets read from the file
    int built = 0;          ///< level sets built (no file, not in it, or a mismatch)
    bool written = false;   ///< the file was (re)written
    double readMs = 0, writeMs = 0;
};

/// The key of mesh collider `index` of `data.desc` (see above) built at `voxelSize`.
LevelSetKey setupCacheKey(const SceneData& data, size_t index, double voxelSize);

/// buildColliders (core/pipeline/colliders.h) with the rigid mesh colliders' level sets read
/// from `file` when
/// it holds them for this scene, built otherwise; writes `file` when any was built. Deforming
/// colliders (rebuilt every frame, `frames` reads their meshes) are not cached; a scene without
/// rigid mesh colliders reads and writes nothing. Warnings go to `progress`; `report` (may
/// be null) receives what happened. Throws what buildColliders throws, and IoError when the
/// file cannot be written.
ColliderSet buildCollidersWithSetupCache(const SceneData& data, const std::filesystem::path& file,
                                         const ColliderFrameFn& frames = {}, Progress* progress = nullptr,
                                         SetupCacheReport* report = nullptr);

}  // namespace hairsr
