// SPDX-License-Identifier: GPL-3.0-or-later
// Per-frame cost of a deforming mesh collider (the level set rebuilt from each frame's mesh)
// against a rigid level set built once and moved per frame. Prints figures, asserts nothing.
//
//   hairsr_bench_deforming MESH [MESH...] [--voxel-div N] [--frames N] [--queries N]
//
// Voxel size: the mesh's largest extent / N (160: the default of a mesh collider without a
// finer hair scale, core/pipeline/colliders.h). Each frame's mesh is the rest mesh twisted
// about its vertical axis by a frame-dependent angle (every vertex moves differently).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "core/collide/collider_set.h"
#include "core/collide/deforming_mesh.h"
#include "core/collide/mesh_level_set.h"
#include "io/mesh/mesh_import.h"

using namespace hairsr;

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

TriMesh twisted(const TriMesh& m, int frame) {
    TriMesh out = m;
    const Box3f b = m.bounds();
    const double cx = 0.5 * (b.min.x + b.max.x), cz = 0.5 * (b.min.z + b.max.z), h = std::max(1e-9f, b.max.y - b.min.y);
    for (Vec3f& v : out.vertices) {
        const double a = 0.02 * frame * (v.y - b.min.y) / h;  // radians, more at the top
        const double x = v.x - cx, z = v.z - cz;
        v.x = float(cx + x * std::cos(a) - z * std::sin(a));
        v.z = float(cz + x * std::sin(a) + z * std::cos(a));
    }
    return out;
}
}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> meshes;
    double div = 160;
    int frames = 6, queries = 200000;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--voxel-div") && i + 1 < argc) div = std::atof(argv[++i]);
        else if (!std::strcmp(argv[i], "--frames") && i + 1 < argc) frames = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--queries") && i + 1 < argc) queries = std::atoi(argv[++i]);
        else meshes.push_back(argv[i]);
    }
    if (meshes.empty()) {
        std::fprintf(stderr, "usage: hairsr_bench_deforming MESH [MESH...] [--voxel-div N] [--frames N] [--queries N]\n");
        return 2;
    }
    for (const std::string& file : meshes) {
        const TriMesh rest = readMesh(file);
        const Vec3f e = rest.bounds().size();
        const double voxel = std::max({e.x, e.y, e.z}) / div;
        std::printf("%s: %zu vertices, %zu triangles, extent %.3g x %.3g x %.3g, voxel %.4g (extent / %g)\n", file.c_str(),
                    rest.vertices.size(), rest.triangles.size(), e.x, e.y, e.z, voxel, div);
        // Rigid: one build, then a transform per frame.
        auto t0 = std::chrono::steady_clock::now();
        auto rigid = makeMeshCollider(rest, voxel);
        const double buildMs = msSince(t0);
        // Deforming: a rebuild per frame (setFrame: the frame's level set, vertex velocities,
        // the closest-point grid).
        DeformingMeshOptions o;
        o.levelSet.voxelSize = voxel;
        o.firstFrame = 1;
        DeformingMeshCollider deforming(rest, o, [&](int f) { return twisted(rest, f); });
        const int before = deforming.rebuilds();
        const double beforeMs = deforming.rebuildMs();
        t0 = std::chrono::steady_clock::now();
        for (int f = 1; f <= frames; ++f) deforming.setFrame(f);
        const double frameMs = msSince(t0) / frames;
        const double levelSetMs = (deforming.rebuildMs() - beforeMs) / (deforming.rebuilds() - before);
        // Queries: points in the padded bounds, as the post-process asks them.
        std::mt19937 rng(1);
        const Box3f b = rest.bounds();
        std::uniform_real_distribution<float> ux(b.min.x, b.max.x), uy(b.min.y, b.max.y), uz(b.min.z, b.max.z);
        std::vector<Vec3d> pts(size_t(std::max(1, queries)));
        for (Vec3d& p : pts) p = Vec3d(ux(rng), uy(rng), uz(rng));
        rigid->setTransform(RigidTransform{Quatd::fromAxisAngle({0, 1, 0}, 0.05), {0.01, 0, 0}});
        double sink = 0;
        t0 = std::chrono::steady_clock::now();
        for (const Vec3d& p : pts) sink += rigid->signedDistance(p);
        const double rigidNs = msSince(t0) * 1e6 / pts.size();
        t0 = std::chrono::steady_clock::now();
        for (const Vec3d& p : pts) sink += deforming.signedDistance(p);
        const double defNs = msSince(t0) * 1e6 / pts.size();
        t0 = std::chrono::steady_clock::now();
        for (const Vec3d& p : pts) sink += deforming.deformationVelocity(p).x;
        const double velNs = msSince(t0) * 1e6 / pts.size();
        std::printf("  rigid level set: build once %.1f ms; per frame a transform (0 ms); query %.0f ns\n", buildMs,
                    rigidNs);
        std::printf("  deforming: per frame %.1f ms (level set %.1f ms, the rest reading the mesh, velocities, "
                    "closest-point grid); query %.0f ns; surface velocity query %.0f ns\n",
                    frameMs, levelSetMs, defNs, velNs);
        std::printf("  a frame's rebuild costs as much as %.0f rigid level-set queries\n", frameMs * 1e6 / rigidNs);
        if (sink == 12345.678) std::printf(" ");
    }
    return 0;
}
