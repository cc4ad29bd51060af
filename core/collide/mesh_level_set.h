// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh colliders as OpenVDB level sets (Museth 2013, "VDB: High-resolution sparse volumes
// with dynamic topology"; the mesh conversion of Museth et al.). The signed distance is built
// once in the mesh's rest frame; a rigidly moving collider transforms the query points.
//
// The interior is filled completely (not only a narrow band), so a point deep inside, one
// that tunnelled through the surface in a large step, still gets the right sign, the right
// distance and a gradient that points out. Outside the exterior band the answer is a lower
// bound of the distance (at least the band width, or the distance to the grid's bounds),
// which is all a collider needs there. OpenVDB stays inside mesh_level_set.cpp.
//
// Queries read a dense copy of the grid's values over the padded bounds (the same values bit
// for bit, 8 floats per query instead of a tree walk) when that box holds at most 32 Mi voxels
// (128 MiB; a head at 1/160 of its size takes about 20 MiB); larger grids are read in the tree.
//
// Open meshes: a scanned or modelled bust has borders (eye holes, the mouth, the cut at the
// bottom of the neck). The voxeliser's exterior flood would leak through them and mark the
// whole interior as outside, so every border loop is first closed by a fan about its centroid
// (capOpenBorders). An open sheet still encloses no volume after that and is rejected.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/base/tri_mesh.h"
#include "core/collide/collider.h"

namespace hairsr {

struct MeshColliderOptions {
    double voxelSize = 0;     ///< voxel edge, scene units (> 0); about 1/100 of the head size
    double bandVoxels = 3;    ///< exterior band, voxels [1, 100]; must exceed the collision
                              ///< margin, or contacts within the margin are missed
    int64_t maxVoxels = int64_t(512) * 512 * 512;  ///< refuse grids whose bounds hold more
};

/// The mesh with each closed loop of border edges (edges used by one triangle) filled by a
/// triangle fan about the loop's centroid (one new vertex per loop, appended after the
/// mesh's own). Cap triangles are oriented against the triangles they meet. Border chains
/// that do not close (non-manifold borders) are left open. `loops` (may be null) receives
/// the number of loops closed. A closed mesh comes back unchanged.
TriMesh capOpenBorders(const TriMesh& mesh, int* loops = nullptr);

/// Builds a level-set collider from a triangle mesh in scene units (its rest pose); open
/// borders are closed first (capOpenBorders), so a bust with eye holes and an open bottom
/// still has its inside negative. Throws ValueError for an invalid or empty mesh, a bad
/// voxel size, a grid over `maxVoxels`, or a mesh that encloses no volume even once closed
/// (a flat patch); Cancelled when `progress` asks. The collider's name is the mesh's name.
std::unique_ptr<Collider> makeMeshCollider(const TriMesh& mesh, const MeshColliderOptions& options,
                                           Progress* progress = nullptr);

/// Same with default options and the given voxel size in scene units.
std::unique_ptr<Collider> makeMeshCollider(const TriMesh& mesh, double voxelSize,
                                           Progress* progress = nullptr);

/// What makeMeshCollider's grids depend on besides the mesh and the options: the OpenVDB
/// version and this file's build rules ("openvdb 10.0.1, level set 1"). A stored level set is
/// reused only by a build with the same string.
std::string meshLevelSetVersion();

/// True when `collider` is a mesh level set (made by makeMeshCollider or read back by
/// readMeshLevelSets).
bool isMeshLevelSet(const Collider& collider);

/// String fields stored with a level set in a file (what it was built from, for the caller
/// to compare).
using LevelSetKey = std::map<std::string, std::string>;

/// One level set to write.
struct LevelSetToWrite {
    std::string name;            ///< the grid's name in the file
    LevelSetKey key;             ///< stored as string metadata of the grid
    const Collider* collider = nullptr;  ///< isMeshLevelSet
};

/// One level set read back: the collider answers every query bit for bit as the one written
/// (same grid values, origin, voxel size, bounds); its name and transform are not stored.
struct StoredLevelSet {
    std::string name;
    LevelSetKey key;
    std::unique_ptr<Collider> collider;
};

/// Writes `sets` to an OpenVDB .vdb file at `path` (one float grid per set, lossless, with the
/// grid's rest-frame origin, voxel size and bounds as metadata; `fileKey` as the file's
/// metadata), replacing what is there: write to an AtomicFile's temporary path. Throws
/// ValueError for a collider that is not a mesh level set, IoError when the file cannot be
/// written.
void writeMeshLevelSets(const std::filesystem::path& path, const std::vector<LevelSetToWrite>& sets,
                        const LevelSetKey& fileKey = {});

/// Reads every level set of a file written by writeMeshLevelSets, in file order; `fileKey`
/// (may be null) receives the file's metadata. Throws IoError when the file cannot be opened,
/// FormatError naming the file (and grid) when it is not such a file.
std::vector<StoredLevelSet> readMeshLevelSets(const std::filesystem::path& path, LevelSetKey* fileKey = nullptr);

}  // namespace hairsr
