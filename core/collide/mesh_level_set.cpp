// SPDX-License-Identifier: GPL-3.0-or-later
// OpenVDB leaf: mesh -> signed distance grid with a filled interior, trilinear queries.
#include "core/collide/mesh_level_set.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/MeshToVolume.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/base/error.h"
#include "core/collide/dense_level_set.h"

namespace hairsr {

namespace {

std::once_flag gVdbInit;

class ProgressInterrupter : public openvdb::util::NullInterrupter {
public:
    explicit ProgressInterrupter(Progress* p) : mProgress(p) {}
    bool wasInterrupted(int = -1) override { return mProgress && mProgress->cancelled(); }

private:
    Progress* mProgress;
};

uint64_t edgeKey(int32_t a, int32_t b) { return (uint64_t(uint32_t(a)) << 32) | uint32_t(b); }

}  // namespace

TriMesh capOpenBorders(const TriMesh& mesh, int* loops) {
    if (loops) *loops = 0;
    // Undirected edge use counts and the directed half-edges present.
    std::unordered_map<uint64_t, int> uses;
    std::unordered_map<uint64_t, char> directed;
    uses.reserve(mesh.triangles.size() * 3);
    directed.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
        for (int e = 0; e < 3; ++e) {
            const int32_t a = t[size_t(e)], b = t[size_t((e + 1) % 3)];
            if (a == b) continue;
            ++uses[edgeKey(std::min(a, b), std::max(a, b))];
            directed[edgeKey(a, b)] = 1;
        }
    // Border graph: edges used by exactly one triangle (orientation is not trusted).
    std::unordered_map<int32_t, std::vector<int32_t>> adj;
    for (const auto& [k, n] : uses) {
        if (n != 1) continue;
        const int32_t a = int32_t(k >> 32), b = int32_t(k & 0xffffffffu);
        adj[a].push_back(b);
        adj[b].push_back(a);
    }
    TriMesh out = mesh;
    if (adj.empty()) return out;
    std::unordered_map<uint64_t, char> used;  // undirected border edges already in a loop
    auto take = [&](int32_t a, int32_t b) {
        return used.emplace(edgeKey(std::min(a, b), std::max(a, b)), 1).second;
    };
    // Deterministic order: walk from the smallest vertex index first.
    std::vector<int32_t> starts;
    for (const auto& kv : adj) starts.push_back(kv.first);
    std::sort(starts.begin(), starts.end());
    for (auto& kv : adj) std::sort(kv.second.begin(), kv.second.end());
    for (int32_t s : starts) {
        for (;;) {
            // Start a loop on an unused border edge at s.
            std::vector<int32_t> loop{s};
            int32_t cur = s;
            bool closed = false;
            for (;;) {
                int32_t next = -1;
                for (int32_t n : adj[cur])
                    if (!used.count(edgeKey(std::min(cur, n), std::max(cur, n)))) {
                        next = n;
                        break;
                    }
                if (next < 0) break;  // a dead end (non-manifold border): nothing to close
                take(cur, next);
                if (next == s) {
                    closed = true;
                    break;
                }
                loop.push_back(next);
                cur = next;
            }
            if (loop.size() == 1 && !closed) break;  // no unused edge left at s
            if (!closed || loop.size() < 3) continue;
            // Fan about the loop's centroid; each cap triangle runs against the half-edge of
            // the triangle it meets, so a consistently oriented mesh stays consistent.
            Vec3d c(0, 0, 0);
            for (int32_t v : loop) c += Vec3d(mesh.vertices[size_t(v)]);
            c = c / double(loop.size());
            const int32_t ci = int32_t(out.vertices.size());
            out.vertices.push_back(Vec3f(c));
            for (size_t i = 0; i < loop.size(); ++i) {
                const int32_t a = loop[i], b = loop[(i + 1) % loop.size()];
                if (directed.count(edgeKey(a, b)))
                    out.triangles.push_back({b, a, ci});
                else
                    out.triangles.push_back({a, b, ci});
            }
            if (loops) ++*loops;
        }
    }
    return out;
}

namespace {

/// Above this many voxels the level set is queried in the sparse tree only (no dense copy).
constexpr int64_t kMaxDenseVoxels = int64_t(32) << 20;  // 128 MiB of floats
/// Cells per side of the dense copy's blocks with a lower bound (DenseLevelSet::blockMin): a head
/// at 1/160 of its size has about 80^3 of them at 2 cells a side, 2 MiB (4 cells: 256 KiB; 2
/// cells gave the 100k bench scene's post-process 3 ms/frame of its 80, docs/benchmarks.md).
constexpr int kBlockCellsLog2 = 1;  // 2 cells

class MeshLevelSetCollider : public Collider {
public:
    MeshLevelSetCollider(openvdb::FloatGrid::Ptr grid, const Vec3d& origin, double voxel,
                         const Box3d& bounds)
        : mGrid(std::move(grid)) {
        mDense.origin = origin;
        mDense.voxel = voxel;
        mDense.bounds = bounds;
        mDense.background = double(mGrid->background());
        mDense.search = bounds;
        const double pad = mDense.background;
        mDense.search.min -= Vec3d(pad, pad, pad);
        mDense.search.max += Vec3d(pad, pad, pad);
        buildDenseCopy();
        mDense.buildBlockBounds(kBlockCellsLog2);
    }

    Box3d restBounds() const override { return mDense.bounds; }
    size_t memoryBytes() const override { return size_t(mGrid->memUsage()) + mDense.values.size() * sizeof(float); }
    const DenseLevelSet* denseLevelSet() const override { return mDense.values.empty() ? nullptr : &mDense; }

    /// A new grid sharing this one's tree (its name and metadata are its own).
    openvdb::FloatGrid::Ptr shallowCopy() const { return mGrid->copy(); }
    const Vec3d& origin() const { return mDense.origin; }
    double voxel() const { return mDense.voxel; }

protected:
    double restSignedDistance(const Vec3d& pw, Vec3d* normal) const override {
        double d;
        if (mDense.query(pw, normal, d)) return d;
        // The sparse tree where the dense copy does not reach (no copy, or round-off at its
        // edge): the same interpolation, the corners read from the tree (the copy holds the
        // tree's values, so both give the same answer where both can). An unregistered
        // accessor is cheap to make and safe for concurrent reads.
        openvdb::tree::ValueAccessor<const openvdb::FloatTree, false> acc(mGrid->constTree());
        auto at = [&](int i, int j, int k) {
            if (const float* v = mDense.at(i, j, k)) return double(*v);
            return double(acc.getValue(openvdb::Coord(i, j, k)));
        };
        const Vec3d p = (pw - mDense.origin) / mDense.voxel;
        const double fx = DenseLevelSet::floorInt(p.x), fy = DenseLevelSet::floorInt(p.y),
                     fz = DenseLevelSet::floorInt(p.z);
        const Vec3d t(p.x - fx, p.y - fy, p.z - fz);
        const int ix = int(fx), iy = int(fy), iz = int(fz);
        double v[2][2][2];
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j)
                for (int k = 0; k < 2; ++k) v[i][j][k] = at(ix + i, iy + j, iz + k);
        Vec3d g;
        d = DenseLevelSet::interpolate(v, t, normal ? &g : nullptr);
        if (normal) {
            if (lengthSquared(g) < 1e-24) {
                const int cx = int(std::lround(p.x)), cy = int(std::lround(p.y)), cz = int(std::lround(p.z));
                g = DenseLevelSet::flatGradient(at(cx + 1, cy, cz), at(cx - 1, cy, cz), at(cx, cy + 1, cz),
                                                at(cx, cy - 1, cz), at(cx, cy, cz + 1), at(cx, cy, cz - 1));
            }
            *normal = mDense.normalFrom(g, pw);
        }
        return d;
    }

private:
    /// Copies the tree's values (active, inactive and background alike) over the search box
    /// into a dense array, so that a query reads 8 floats instead of walking the tree: the
    /// answers are the same, bit for bit. The box covers every cell a point inside the search
    /// box can touch, plus one voxel for the central differences. Skipped for grids over
    /// kMaxDenseVoxels (those are queried in the tree).
    void buildDenseCopy() {
        DenseLevelSet& g = mDense;
        const Vec3d lo = (g.search.min - g.origin) / g.voxel, hi = (g.search.max - g.origin) / g.voxel;
        const double nx = std::floor(hi.x) - std::floor(lo.x) + 4, ny = std::floor(hi.y) - std::floor(lo.y) + 4,
                     nz = std::floor(hi.z) - std::floor(lo.z) + 4;
        if (!(nx * ny * nz <= double(kMaxDenseVoxels))) return;
        const openvdb::Coord first(int(std::floor(lo.x)) - 1, int(std::floor(lo.y)) - 1, int(std::floor(lo.z)) - 1);
        for (int a = 0; a < 3; ++a) g.lo[a] = first[a];
        g.size[0] = int(nx);
        g.size[1] = int(ny);
        g.size[2] = int(nz);
        g.strideY = g.size[2];
        g.strideX = int64_t(g.size[1]) * g.size[2];
        g.values.resize(size_t(g.strideX) * size_t(g.size[0]));
        openvdb::tree::ValueAccessor<const openvdb::FloatTree, false> acc(mGrid->constTree());
        size_t n = 0;
        for (int i = 0; i < g.size[0]; ++i)
            for (int j = 0; j < g.size[1]; ++j)
                for (int k = 0; k < g.size[2]; ++k)
                    g.values[n++] = acc.getValue(first.offsetBy(i, j, k));
    }

    openvdb::FloatGrid::Ptr mGrid;
    DenseLevelSet mDense;  // rest-frame geometry of the grid, and its dense copy
};

}  // namespace

std::unique_ptr<Collider> makeMeshCollider(const TriMesh& input, const MeshColliderOptions& o,
                                           Progress* progress) {
    const std::string where = "mesh collider '" + input.name + "'";
    input.validate(where);
    if (input.triangles.empty()) throw ValueError(where + ": the mesh has no triangles");
    // OpenVDB decides inside/outside by flooding the exterior through voxels the surface does
    // not cut; through an eye hole or the open bottom of a bust the flood reaches the whole
    // interior, which then reads as outside. Closing every border loop first gives it a
    // watertight surface.
    const TriMesh mesh = capOpenBorders(input);
    if (!(std::isfinite(o.voxelSize) && o.voxelSize > 0)) {
        std::ostringstream os;
        os << where << ": voxel size = " << o.voxelSize << " scene units must be finite and > 0";
        throw ValueError(os.str());
    }
    if (!(o.bandVoxels >= 1 && o.bandVoxels <= 100))
        throw ValueError(where + ": band = " + std::to_string(o.bandVoxels) +
                         " voxels is outside [1, 100]");
    Box3d bounds;
    for (const Vec3f& v : mesh.vertices) bounds.extend(Vec3d(v));
    const Vec3d size = bounds.size();
    const double cells = (size.x / o.voxelSize + 2 * o.bandVoxels + 2) *
                         (size.y / o.voxelSize + 2 * o.bandVoxels + 2) *
                         (size.z / o.voxelSize + 2 * o.bandVoxels + 2);
    if (cells > double(o.maxVoxels)) {
        std::ostringstream os;
        os << where << ": voxel size " << o.voxelSize << " scene units gives about " << cells
           << " voxels over bounds " << size.x << " x " << size.y << " x " << size.z
           << " (limit " << o.maxVoxels << "); use a larger voxel size";
        throw ValueError(os.str());
    }
    std::call_once(gVdbInit, [] { openvdb::initialize(); });

    // Build in index space about the bounds' centre, so a mesh 10^4 units from the origin
    // keeps full float precision in the grid.
    const Vec3d origin = bounds.center();
    std::vector<openvdb::Vec3s> points(mesh.vertices.size());
    for (size_t i = 0; i < points.size(); ++i) {
        const Vec3d q = (Vec3d(mesh.vertices[i]) - origin) / o.voxelSize;
        points[i] = openvdb::Vec3s(float(q.x), float(q.y), float(q.z));
    }
    std::vector<openvdb::Vec3I> tris(mesh.triangles.size());
    for (size_t i = 0; i < tris.size(); ++i)
        tris[i] = openvdb::Vec3I(uint32_t(mesh.triangles[i][0]), uint32_t(mesh.triangles[i][1]),
                                 uint32_t(mesh.triangles[i][2]));
    openvdb::FloatGrid::Ptr grid;
    ProgressInterrupter interrupter(progress);
    try {
        auto xform = openvdb::math::Transform::createLinearTransform(1.0);
        openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> adapter(points,
                                                                                          tris);
        grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
            interrupter, adapter, *xform, float(o.bandVoxels), std::numeric_limits<float>::max());
    } catch (const openvdb::Exception& e) {
        throw ValueError(where + ": OpenVDB failed to build the level set: " + e.what());
    } catch (const std::bad_alloc&) {
        throw ValueError(where + ": out of memory building the level set; use a larger voxel size");
    }
    checkCancelled(progress);
    if (!grid) throw ValueError(where + ": OpenVDB returned no level set");
    // Values are in index units (voxels): scale to scene units once, here.
    // A closed mesh has voxels deeper than a voxel and a half inside; the sign flood of an
    // open patch leaves at most a sliver of spurious negative values next to it.
    int64_t deepInside = 0;
    for (auto it = grid->tree().beginValueOn(); it; ++it) {
        if (*it < -1.5f) ++deepInside;
        it.setValue(*it * float(o.voxelSize));
    }
    const bool anyInside = deepInside > 0;
    // Inactive tiles and voxels hold +/- background; rescale it too.
    const float bg = grid->background();
    openvdb::tools::changeBackground(grid->tree(), bg * float(o.voxelSize));
    if (!anyInside)
        throw ValueError(where + ": the mesh encloses no volume at voxel size " +
                         std::to_string(o.voxelSize) + " scene units (is it closed?)");
    auto c = std::make_unique<MeshLevelSetCollider>(grid, origin, o.voxelSize, bounds);
    c->setName(mesh.name);
    return c;
}

std::unique_ptr<Collider> makeMeshCollider(const TriMesh& mesh, double voxelSize,
                                           Progress* progress) {
    MeshColliderOptions o;
    o.voxelSize = voxelSize;
    return makeMeshCollider(mesh, o, progress);
}

// ---- level sets in .vdb files ----------------------------------------------------------------

namespace {

/// Bump when makeMeshCollider builds different values from the same mesh and options.
constexpr int kLevelSetRules = 1;
constexpr const char* kMetaPrefix = "hairsr:";

}  // namespace

std::string meshLevelSetVersion() {
    return std::string("openvdb ") + openvdb::getLibraryVersionString() + ", level set " +
           std::to_string(kLevelSetRules);
}

bool isMeshLevelSet(const Collider& c) { return dynamic_cast<const MeshLevelSetCollider*>(&c) != nullptr; }

void writeMeshLevelSets(const std::filesystem::path& path, const std::vector<LevelSetToWrite>& sets,
                        const LevelSetKey& fileKey) {
    std::call_once(gVdbInit, [] { openvdb::initialize(); });
    openvdb::GridCPtrVec grids;
    for (const LevelSetToWrite& s : sets) {
        const auto* c = s.collider ? dynamic_cast<const MeshLevelSetCollider*>(s.collider) : nullptr;
        if (!c) throw ValueError(path.string() + ": level set '" + s.name + "' is not a mesh level set");
        // A shallow copy shares the tree; name and metadata are the copy's own.
        openvdb::FloatGrid::Ptr g = c->shallowCopy();
        g->clearMetadata();
        g->setName(s.name);
        g->setGridClass(openvdb::GRID_LEVEL_SET);
        const Box3d b = c->restBounds();
        g->insertMeta("hairsr.origin", openvdb::Vec3DMetadata(openvdb::Vec3d(c->origin().x, c->origin().y, c->origin().z)));
        g->insertMeta("hairsr.voxel", openvdb::DoubleMetadata(c->voxel()));
        g->insertMeta("hairsr.bounds_min", openvdb::Vec3DMetadata(openvdb::Vec3d(b.min.x, b.min.y, b.min.z)));
        g->insertMeta("hairsr.bounds_max", openvdb::Vec3DMetadata(openvdb::Vec3d(b.max.x, b.max.y, b.max.z)));
        for (const auto& [k, v] : s.key) g->insertMeta(kMetaPrefix + k, openvdb::StringMetadata(v));
        grids.push_back(g);
    }
    openvdb::MetaMap meta;
    for (const auto& [k, v] : fileKey) meta.insertMeta(kMetaPrefix + k, openvdb::StringMetadata(v));
    try {
        openvdb::io::File file(path.string());
        file.write(grids, meta);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(path.string() + ": cannot write the level sets: " + e.what());
    }
}

std::vector<StoredLevelSet> readMeshLevelSets(const std::filesystem::path& path, LevelSetKey* fileKey) {
    std::call_once(gVdbInit, [] { openvdb::initialize(); });
    const std::string where = path.string();
    openvdb::GridPtrVecPtr grids;
    openvdb::MetaMap::Ptr meta;
    {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(path, ec)) throw IoError(where + ": no such file");
    }
    try {
        openvdb::io::File file(where);
        file.open(false);  // read it all now: no memory map of a file another run may replace
        grids = file.getGrids();
        meta = file.getMetadata();
        file.close();
    } catch (const openvdb::IoError& e) {
        throw FormatError(where + ": not a readable OpenVDB file: " + e.what());
    } catch (const openvdb::Exception& e) {
        throw FormatError(where + ": not a readable OpenVDB file: " + e.what());
    }
    auto strings = [](const openvdb::MetaMap& m) {
        LevelSetKey k;
        const std::string prefix = kMetaPrefix;
        for (auto it = m.beginMeta(); it != m.endMeta(); ++it)
            if (it->first.compare(0, prefix.size(), prefix) == 0 && it->second &&
                it->second->typeName() == openvdb::StringMetadata::staticTypeName())
                k[it->first.substr(prefix.size())] = it->second->str();
        return k;
    };
    if (fileKey) *fileKey = meta ? strings(*meta) : LevelSetKey{};
    std::vector<StoredLevelSet> out;
    if (!grids) return out;
    for (const openvdb::GridBase::Ptr& base : *grids) {
        auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        const std::string name = base ? base->getName() : std::string();
        const std::string w = where + ": grid '" + name + "'";
        if (!g) throw FormatError(w + ": not a float grid");
        auto origin = g->getMetadata<openvdb::Vec3DMetadata>("hairsr.origin");
        auto voxel = g->getMetadata<openvdb::DoubleMetadata>("hairsr.voxel");
        auto bmin = g->getMetadata<openvdb::Vec3DMetadata>("hairsr.bounds_min");
        auto bmax = g->getMetadata<openvdb::Vec3DMetadata>("hairsr.bounds_max");
        if (!origin || !voxel || !bmin || !bmax)
            throw FormatError(w + ": no hairsr level-set metadata (origin, voxel, bounds): not written by hairsr");
        if (!(std::isfinite(voxel->value()) && voxel->value() > 0))
            throw FormatError(w + ": voxel size " + std::to_string(voxel->value()) + " must be > 0");
        const openvdb::Vec3d o = origin->value(), lo = bmin->value(), hi = bmax->value();
        Box3d bounds;
        bounds.min = Vec3d(lo.x(), lo.y(), lo.z());
        bounds.max = Vec3d(hi.x(), hi.y(), hi.z());
        StoredLevelSet s;
        s.name = name;
        s.key = strings(*g);
        s.collider = std::make_unique<MeshLevelSetCollider>(g, Vec3d(o.x(), o.y(), o.z()), voxel->value(), bounds);
        out.push_back(std::move(s));
    }
    return out;
}

}  // namespace hairsr
