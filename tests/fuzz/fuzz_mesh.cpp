// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: mesh import through assimp (readMesh, listMeshObjects) in the formats hairsr
// documents for meshes. The first byte picks the file extension (so the format assimp tries);
// the rest is the file.
#include "io/mesh/mesh_import.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace hairsr;
    static const char* const kExt[] = {".obj", ".ply", ".stl", ".off"};
    if (size < 1) return 0;
    const char* ext = kExt[data[0] % 4];
    const auto& path = fuzz::writeInput(data + 1, size - 1, ext);
    return fuzz::expectCleanResult(path.string(), [&] {
        TriMesh m = readMesh(path);
        m.validate("fuzz");
        listMeshObjects(path);
    });
}
