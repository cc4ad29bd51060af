// SPDX-License-Identifier: GPL-3.0-or-later
#include "job/setup_cache.h"

#include <cstdio>
#include <map>
#include <vector>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/base/stopwatch.h"
#include "core/pipeline/colliders.h"

namespace hairsr {

namespace fs = std::filesystem;

namespace {

/// The default band of makeMeshCollider(mesh, voxelSize), in voxels.
const double kBandVoxels = MeshColliderOptions{}.bandVoxels;

std::string exact(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

/// 64-bit FNV-1a of the mesh's vertices and triangles as stored in memory.
std::string meshHash(const TriMesh& mesh) {
    uint64_t h = 1469598103934665603ull;
    auto feed = [&h](const void* data, size_t n) {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) {
            h ^= p[i];
            h *= 1099511628211ull;
        }
    };
    const uint64_t nv = mesh.vertices.size(), nt = mesh.triangles.size();
    feed(&nv, sizeof nv);
    feed(&nt, sizeof nt);
    if (nv) feed(mesh.vertices.data(), nv * sizeof mesh.vertices[0]);
    if (nt) feed(mesh.triangles.data(), nt * sizeof mesh.triangles[0]);
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

/// Fields of the key that are compared (mesh_file is only shown).
constexpr const char* kCompared[] = {"format", "level_set", "index", "name", "unit_scale", "voxel_size", "band",
                                     "mesh_vertices", "mesh_triangles", "mesh_hash"};

std::string colliderLabel(const SceneDesc& desc, size_t i) {
    const std::string at = "colliders[" + std::to_string(i) + "]";
    const std::string& n = desc.colliders[i].name;
    return n.empty() ? at : "'" + n + "' (" + at + ")";
}

/// What differs between a stored key and the scene's, for a warning; empty when they match.
std::string difference(const LevelSetKey& stored, const LevelSetKey& want) {
    std::string d;
    for (const char* k : kCompared) {
        auto a = stored.find(k);
        const std::string have = a == stored.end() ? "(none)" : a->second;
        const std::string need = want.at(k);
        if (have == need) continue;
        if (!d.empty()) d += ", ";
        d += std::string(k) + " " + have + " in the file, " + need + " in the scene";
    }
    return d;
}

}  // namespace

LevelSetKey setupCacheKey(const SceneData& data, size_t index, double voxelSize) {
    const ColliderDesc& c = data.desc.colliders.at(index);
    const TriMesh& mesh = data.colliderMeshes.at(index);
    return {{"format", std::to_string(kSetupCacheFormat)},
            {"level_set", meshLevelSetVersion()},
            {"index", std::to_string(index)},
            {"name", c.name},
            {"unit_scale", exact(c.mesh.unitScale)},
            {"voxel_size", exact(voxelSize)},
            {"band", exact(kBandVoxels)},
            {"mesh_vertices", std::to_string(mesh.vertices.size())},
            {"mesh_triangles", std::to_string(mesh.triangles.size())},
            {"mesh_hash", meshHash(mesh)},
            {"mesh_file", c.mesh.path.string()}};
}

ColliderSet buildCollidersWithSetupCache(const SceneData& data, const fs::path& file, const ColliderFrameFn& frames,
                                         Progress* progress, SetupCacheReport* report) {
    SetupCacheReport rep;
    rep.file = file;
    const SceneDesc& desc = data.desc;
    const auto cached = [&](size_t i) {
        return desc.colliders[i].shape == ColliderShape::Mesh && desc.colliders[i].attach != ColliderAttach::Deforming;
    };
    for (size_t i = 0; i < desc.colliders.size(); ++i) rep.meshColliders += cached(i);
    if (rep.meshColliders == 0) {
        if (report) *report = rep;
        return buildColliders(desc, data.colliderMeshes, progress, hairSegmentScale(data.groom), frames);
    }

    // What the file holds, by collider index. A file that cannot be read is rebuilt.
    std::map<size_t, StoredLevelSet> stored;
    std::error_code ec;
    if (fs::exists(file, ec)) {
        Stopwatch sw;
        try {
            for (StoredLevelSet& s : readMeshLevelSets(file)) {
                auto it = s.key.find("index");
                if (it == s.key.end()) continue;
                try {
                    stored[size_t(std::stoul(it->second))] = std::move(s);
                } catch (const std::exception&) {
                }
            }
        } catch (const Error& e) {
            if (progress)
                progress->warn(std::string("set-up cache ") + e.what() + ": building the level sets and writing it again");
            stored.clear();
        }
        rep.readMs = sw.ms();
    }

    const MeshLevelSetMaker maker = [&](size_t i, const TriMesh& mesh, double voxel, Progress* p) {
        const LevelSetKey want = setupCacheKey(data, i, voxel);
        auto it = stored.find(i);
        if (it != stored.end()) {
            const std::string diff = difference(it->second.key, want);
            if (diff.empty()) {
                ++rep.loaded;
                return std::move(it->second.collider);
            }
            if (progress)
                progress->warn("set-up cache " + file.string() + ": collider " + colliderLabel(desc, i) +
                               " does not match the scene (" + diff + "): building its level set and writing the file again");
        } else if (!stored.empty() && progress) {
            progress->warn("set-up cache " + file.string() + ": no level set of collider " + colliderLabel(desc, i) +
                           ": building it and writing the file again");
        }
        ++rep.built;
        return makeMeshCollider(mesh, voxel, p);
    };
    ColliderSet set = buildColliders(desc, data.colliderMeshes, progress, hairSegmentScale(data.groom), frames, maker);

    if (rep.built > 0) {
        Stopwatch sw;
        const double hairScale = hairSegmentScale(data.groom);
        std::vector<LevelSetToWrite> sets;
        for (size_t i = 0; i < desc.colliders.size(); ++i) {
            if (!cached(i)) continue;
            const double voxel = meshColliderVoxelSize(desc, i, data.colliderMeshes[i], hairScale);
            sets.push_back({"colliders[" + std::to_string(i) + "]", setupCacheKey(data, i, voxel), &set[i]});
        }
        AtomicFile out(file);
        writeMeshLevelSets(out.tempPath(), sets,
                           {{"hairsr_setup_cache", std::to_string(kSetupCacheFormat)},
                            {"scene", desc.file.string()}});
        out.commit();
        rep.written = true;
        rep.writeMs = sw.ms();
        if (progress)
            progress->info("set-up cache " + file.string() + ": wrote " + std::to_string(sets.size()) + " level set(s)");
    } else if (progress) {
        progress->info("set-up cache " + file.string() + ": read " + std::to_string(rep.loaded) + " level set(s)");
    }
    if (report) *report = rep;
    return set;
}

}  // namespace hairsr
