// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh import through assimp: the real Sintel head, OBJ (objects, materials, quads, polylines),
// PLY, STL and glTF (node transforms) written here as tiny files, object selection and its
// error, and the OBJ writers.
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/base/error.h"
#include "io/mesh/mesh_import.h"
#include "tests/io/curves/test_util.h"

namespace hairsr {
namespace {
namespace fs = std::filesystem;

class MeshImport : public test::TempDirTest {
protected:
    fs::path text(const std::string& name, const std::string& body) {
        std::ofstream(path(name), std::ios::binary) << body;
        return path(name);
    }
};

template <typename E, typename F>
std::string errorOf(F&& fn) {
    try {
        fn();
    } catch (const E& e) {
        return e.what();
    } catch (const std::exception& e) {
        return std::string("WRONG TYPE: ") + e.what();
    }
    return "NO EXCEPTION";
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST_F(MeshImport, SintelHead) {
    const auto dir = test::sintelDir();
    const auto file = dir / "sintel.obj";
    TriMesh m = readMesh(file);
    EXPECT_EQ(m.triangleCount(), 5952u);
    EXPECT_GT(m.vertexCount(), 2900u);
    EXPECT_LE(m.vertexCount(), 3046u);
    // Bounds equal those of the file's own `v` records.
    Box3f want;
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("v ", 0) != 0) continue;
        std::istringstream ss(line.substr(2));
        Vec3f p;
        ss >> p.x >> p.y >> p.z;
        want.extend(p);
    }
    const Box3f got = m.bounds();
    for (int k = 0; k < 3; ++k) {
        EXPECT_FLOAT_EQ(got.min[k], want.min[k]);
        EXPECT_FLOAT_EQ(got.max[k], want.max[k]);
    }
    EXPECT_GT(want.size().y, 40.0f);  // "about 50 units across"
    const auto names = listMeshObjects(file);
    ASSERT_FALSE(names.empty());
    EXPECT_EQ(names.front(), "GEO-body.001_body.001");
    EXPECT_EQ(readMesh(file, names.front()).triangleCount(), 5952u);
    const std::string err = errorOf<ValueError>([&] { readMesh(file, "scalp"); });
    EXPECT_TRUE(has(err, "'scalp'") && has(err, "GEO-body.001_body.001")) << err;
}

const char* kTwoObjects =
    "# two objects, a material split, a quad and a polyline\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "v 0 0 5\nv 2 0 5\nv 0 2 5\nv 9 9 9\n"
    "o head\n"
    "usemtl skin\nf 1 2 3\n"
    "usemtl lips\nf 1/1 3 4\n"
    "o scalp\n"
    "f 5 6 7 8\n"
    "o guides\n"
    "l 1 5 8\n";

TEST_F(MeshImport, ObjObjectsMaterialsQuadsAndSelection) {
    const auto f = text("two.obj", kTwoObjects);
    TriMesh all = readMesh(f);
    EXPECT_EQ(all.triangleCount(), 4u);  // 2 head + quad as 2; the polyline is ignored
    EXPECT_EQ(all.vertexCount(), 8u);    // material seam welded, vertex 9 9 9 is used by the quad
    TriMesh head = readMesh(f, "head");
    EXPECT_EQ(head.name, "head");
    EXPECT_EQ(head.triangleCount(), 2u);
    EXPECT_EQ(head.vertexCount(), 4u);  // the two material meshes share an edge again
    EXPECT_EQ(head.bounds().max, Vec3f(1, 1, 0));
    TriMesh scalp = readMesh(f, "scalp");
    EXPECT_EQ(scalp.triangleCount(), 2u);
    EXPECT_EQ(scalp.bounds().min, Vec3f(0, 0, 5));
    EXPECT_EQ(scalp.bounds().max, Vec3f(9, 9, 9));

    const auto names = listMeshObjects(f);
    EXPECT_NE(std::find(names.begin(), names.end(), "head"), names.end());
    EXPECT_NE(std::find(names.begin(), names.end(), "scalp"), names.end());
    const std::string err = errorOf<ValueError>([&] { readMesh(f, "body"); });
    EXPECT_TRUE(has(err, "two.obj") && has(err, "'body'") && has(err, "'head'") &&
                has(err, "'scalp'"))
        << err;
    // An object with lines only holds no triangles.
    EXPECT_TRUE(has(errorOf<FormatError>([&] { readMesh(f, "guides"); }), "no triangles"));

    // The polyline comes back from readPolylines; faces are ignored there.
    StrandSet lines = readPolylines(f);
    ASSERT_EQ(lines.strandCount(), 1u);
    ASSERT_EQ(lines.pointsOf(0), 3u);
    EXPECT_EQ(lines.positions[1], Vec3f(0, 0, 5));
    EXPECT_EQ(lines.positions[2], Vec3f(9, 9, 9));
}

TEST_F(MeshImport, PlyAndStl) {
    const auto ply = text("q.ply",
                          "ply\nformat ascii 1.0\nelement vertex 4\n"
                          "property float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n2 0 0\n2 3 0\n0 3 1\n4 0 1 2 3\n");
    TriMesh q = readMesh(ply);
    EXPECT_EQ(q.triangleCount(), 2u);
    EXPECT_EQ(q.vertexCount(), 4u);
    EXPECT_EQ(q.bounds().max, Vec3f(2, 3, 1));

    // STL stores every facet's corners separately: the join welds the shared edge.
    const auto stl = text("t.stl",
                          "solid t\n"
                          "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                          "endloop\nendfacet\n"
                          "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\n"
                          "endloop\nendfacet\nendsolid t\n");
    TriMesh t = readMesh(stl);
    EXPECT_EQ(t.triangleCount(), 2u);
    EXPECT_EQ(t.vertexCount(), 4u);
}

std::string base64(const std::vector<uint8_t>& b) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < b.size(); i += 3) {
        uint32_t v = uint32_t(b[i]) << 16;
        if (i + 1 < b.size()) v |= uint32_t(b[i + 1]) << 8;
        if (i + 2 < b.size()) v |= b[i + 2];
        out += k[(v >> 18) & 63];
        out += k[(v >> 12) & 63];
        out += i + 1 < b.size() ? k[(v >> 6) & 63] : '=';
        out += i + 2 < b.size() ? k[v & 63] : '=';
    }
    return out;
}

TEST_F(MeshImport, GltfNodeTransformsAndNames) {
    // One triangle mesh "tri", instanced by node "a" (translated by 10 in x) and node "b"
    // (scaled by 2).
    std::vector<uint8_t> bin(44, 0);
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const uint16_t idx[3] = {0, 1, 2};
    std::memcpy(bin.data(), v, 36);
    std::memcpy(bin.data() + 36, idx, 6);
    const std::string json =
        R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],)"
        R"("nodes":[{"name":"a","mesh":0,"translation":[10,0,0]},{"name":"b","mesh":0,"scale":[2,2,2]}],)"
        R"("meshes":[{"name":"tri","primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)"
        R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
        R"({"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],)"
        R"("bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],)"
        R"("buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)" +
        base64(bin) + R"("}]})";
    const auto f = text("t.gltf", json);
    TriMesh all = readMesh(f);
    EXPECT_EQ(all.triangleCount(), 2u);
    EXPECT_EQ(all.vertexCount(), 6u);
    EXPECT_EQ(all.bounds().max, Vec3f(11, 2, 0));
    TriMesh a = readMesh(f, "a");
    EXPECT_EQ(a.triangleCount(), 1u);
    EXPECT_EQ(a.bounds().min, Vec3f(10, 0, 0));
    EXPECT_EQ(a.bounds().max, Vec3f(11, 1, 0));
    TriMesh b = readMesh(f, "b");
    EXPECT_EQ(b.bounds().max, Vec3f(2, 2, 0));
    // Selecting the mesh by its own name takes every instance.
    EXPECT_EQ(readMesh(f, "tri").triangleCount(), 2u);
    const std::string err = errorOf<ValueError>([&] { readMesh(f, "c"); });
    EXPECT_TRUE(has(err, "'a'") && has(err, "'b'") && has(err, "'tri'")) << err;
}

TEST_F(MeshImport, ObjWriteReadRoundTrip) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-100, 100);
    TriMesh m;
    m.name = "blob";
    for (int i = 0; i < 60; ++i) m.vertices.push_back({u(rng), u(rng), u(rng)});
    for (int i = 0; i + 2 < 60; i += 3) m.triangles.push_back({i, i + 1, i + 2});
    writeObjMesh(path("m.obj"), m);
    TriMesh r = readMesh(path("m.obj"));
    EXPECT_EQ(r.name, "blob");
    ASSERT_EQ(r.triangleCount(), m.triangleCount());
    ASSERT_EQ(r.vertexCount(), m.vertexCount());
    for (size_t t = 0; t < m.triangleCount(); ++t)
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c) {  // within one ulp: assimp's parser is not exact
                const float x = m.vertices[m.triangles[t][k]][c];
                const float y = r.vertices[r.triangles[t][k]][c];
                ASSERT_TRUE(x == y || std::nextafter(x, y) == y) << t << " " << x << " " << y;
            }
    // Invalid meshes are refused, nothing is written.
    m.triangles.push_back({0, 1, 60});
    EXPECT_THROW(writeObjMesh(path("bad.obj"), m), ValueError);
    EXPECT_FALSE(fs::exists(path("bad.obj")));
}

TEST_F(MeshImport, BadInput) {
    EXPECT_TRUE(has(errorOf<IoError>([&] { readMesh(path("none.obj")); }), "none.obj"));
    EXPECT_TRUE(has(errorOf<IoError>([&] { listMeshObjects(path("none.ply")); }), "none.ply"));
    EXPECT_TRUE(has(errorOf<FormatError>([&] { readMesh(text("x.xyzq", "hello")); }), "x.xyzq"));
    EXPECT_TRUE(has(errorOf<FormatError>([&] { readMesh(text("e.obj", "# nothing\n")); }), "e.obj"));
    const std::string nan =
        errorOf<ValueError>([&] { readMesh(text("n.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")); });
    EXPECT_TRUE(has(nan, "n.obj") && has(nan, "vertex")) << nan;
    EXPECT_TRUE(has(errorOf<FormatError>([&] {
                        readMesh(text("trunc.ply", "ply\nformat binary_little_endian 1.0\n"
                                                   "element vertex 1000\nproperty float x\n"
                                                   "property float y\nproperty float z\n"
                                                   "end_header\n\x01\x02"));
                    }),
                    "trunc.ply"));
}

}  // namespace
}  // namespace hairsr
