// SPDX-License-Identifier: GPL-3.0-or-later
// readMesh / listMeshObjects / readPolylines through assimp. assimp's failures (a null scene and
// its error string, or an exception escaping it) are translated here into hairsr errors.
#include "io/mesh/mesh_import.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <sys/stat.h>
#include <functional>
#include <unordered_map>

#include "core/base/error.h"
#include "core/base/input_file.h"

namespace hairsr {

namespace {

namespace fs = std::filesystem;

/// assimp's file access, but refusing anything that is not a regular file: a material
/// library, texture or buffer that names a FIFO or a device (`mtllib /dev/zero`) must not block
/// or read forever. assimp reports such a file as one it cannot open.
class RegularFileIOSystem : public Assimp::DefaultIOSystem {
public:
    bool Exists(const char* file) const override {
        struct stat st;
        return file && ::stat(file, &st) == 0 && S_ISREG(st.st_mode);
    }
    Assimp::IOStream* Open(const char* file, const char* mode = "rb") override {
        if (!file || !mode) return nullptr;
        if (std::strchr(mode, 'r') && !Exists(file)) return nullptr;
        return Assimp::DefaultIOSystem::Open(file, mode);
    }
};

/// assimp 5.2 loops forever on a PLY file whose header is cut short (found by fuzzing:
/// tests/fuzz/corpus/mesh/found-hang-ply-header-without-end.bin). A file that starts like a
/// PLY file must therefore have a header assimp can finish: printable lines of the PLY
/// keywords up to an `end_header` line within the first 64 KB.
void checkPlyHeader(const fs::path& path) {
    std::FILE* f = openInputFile(path);
    char buf[65536];
    const size_t n = std::fread(buf, 1, sizeof buf, f);
    std::fclose(f);
    const std::string head(buf, n);
    // assimp takes a file for PLY by its extension or by a line starting with "ply" (any
    // case) near its start; such a file must start with an exact "ply" line.
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    bool looksPly = ext == ".ply";
    for (size_t i = 0; i + 3 <= std::min<size_t>(head.size(), 200) && !looksPly; ++i)
        looksPly = (i == 0 || head[i - 1] == '\n' || head[i - 1] == '\r') &&
                   std::tolower((unsigned char)head[i]) == 'p' &&
                   std::tolower((unsigned char)head[i + 1]) == 'l' &&
                   std::tolower((unsigned char)head[i + 2]) == 'y';
    if (!looksPly) return;
    if (head.compare(0, 4, "ply\n") != 0 && head.compare(0, 5, "ply\r\n") != 0)
        throw FormatError(path.string() + ": a PLY file must start with a \"ply\" line");
    static const char* const kKeywords[] = {"ply",      "format",  "comment",   "obj_info",
                                            "element",  "property", "end_header"};
    size_t pos = 0, line = 1;
    while (pos < head.size()) {
        size_t end = head.find('\n', pos);
        if (end == std::string::npos) break;
        std::string l = head.substr(pos, end - pos);
        if (!l.empty() && l.back() == '\r') l.pop_back();
        for (char c : l)
            if ((unsigned char)c < 32 && c != '\t')
                throw FormatError(path.string() + ": PLY header line " + std::to_string(line) +
                                  " holds a control character");
        const std::string word = l.substr(0, l.find_first_of(" \t"));
        bool known = false;
        for (const char* k : kKeywords) known = known || word == k;
        if (!known)
            throw FormatError(path.string() + ": PLY header line " + std::to_string(line) +
                              " starts with '" + shortForMessage(word, 40) +
                              "', not a PLY keyword");
        if (word == "end_header") return;
        pos = end + 1;
        ++line;
    }
    throw FormatError(path.string() + ": PLY header has no end_header line in its first " +
                      std::to_string(sizeof buf / 1024) + " KB");
}

/// assimp's OFF reader allocates from the vertex and face counts of the header before it reads
/// anything (a 168-byte file claiming billions of faces asked for 45 GB; found by fuzzing:
/// tests/fuzz/corpus/mesh/found-huge-alloc-off-face-count.bin). The counts must fit the file:
/// a vertex takes at least 6 bytes ("0 0 0\n"), a face at least 2.
void checkOffCounts(const fs::path& path) {
    uint64_t size = 0;
    std::FILE* f = openInputFile(path, "", &size);
    char buf[4096];
    const size_t n = std::fread(buf, 1, sizeof buf, f);
    std::fclose(f);
    const std::string head(buf, n);
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    size_t pos = head.find_first_not_of(" \t\r\n");
    if (pos == std::string::npos) return;
    const bool magic = head.compare(pos, 3, "OFF") == 0;
    if (!magic && ext != ".off") return;
    if (magic) pos += 3;
    uint64_t counts[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
        while (pos < head.size()) {  // skip blanks and # comments
            if (head[pos] == '#') {
                pos = head.find('\n', pos);
                if (pos == std::string::npos) return;
            } else if (std::isspace((unsigned char)head[pos])) {
                ++pos;
            } else {
                break;
            }
        }
        uint64_t v = 0;
        size_t digits = 0;
        while (pos < head.size() && std::isdigit((unsigned char)head[pos]) && digits < 20) {
            v = v * 10 + uint64_t(head[pos++] - '0');
            ++digits;
        }
        if (digits == 0) return;  // not counts: assimp reports what is wrong
        if (digits >= 20 || (pos < head.size() && std::isdigit((unsigned char)head[pos])))
            v = UINT64_MAX;
        counts[k] = v;
    }
    const bool fits = counts[0] <= size / 6 && counts[1] <= size / 2 &&
                      counts[0] * 6 + counts[1] * 2 <= size;
    if (!fits)
        throw FormatError(path.string() + ": the OFF header claims " + std::to_string(counts[0]) +
                          " vertices and " + std::to_string(counts[1]) + " faces, more than its " +
                          std::to_string(size) + " bytes can hold");
}

/// Runs assimp on `path`; never returns null.
const aiScene* importScene(Assimp::Importer& importer, const fs::path& path, unsigned flags) {
    checkInputFile(path);  // a regular, readable file (never a FIFO: that would block)
    checkPlyHeader(path);
    checkOffCounts(path);
    importer.SetIOHandler(new RegularFileIOSystem);  // the importer owns it
    const aiScene* scene = nullptr;
    try {
        scene = importer.ReadFile(path.string(), flags & aiProcess_ValidateDataStructure);
    } catch (const std::exception& e) {
        throw FormatError(path.string() + ": assimp failed while reading it: " + e.what());
    } catch (...) {
        throw FormatError(path.string() + ": assimp failed while reading it (unknown exception)");
    }
    if (!scene) {
        std::string msg = importer.GetErrorString();
        throw FormatError(path.string() + ": assimp cannot read it: " +
                          (msg.empty() ? std::string("no reason given") : msg));
    }
    if (!scene->mRootNode)
        throw FormatError(path.string() + ": assimp returned a scene without a root node");
    // The post-processing steps trust each mesh's primitive-type bits; an importer that sets
    // them wrong makes assimp abort the process (TriangulateProcess asserts; found by fuzzing
    // a PLY file: tests/fuzz/corpus/mesh/found-abort-ply-primitive-types.bin). So the file is
    // read and validated first, the bits are recomputed from the faces, and only then do the
    // steps run.
    const unsigned steps = flags & ~unsigned(aiProcess_ValidateDataStructure);
    if (steps) {
        for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
            aiMesh* am = scene->mMeshes[m];
            if (!am) continue;
            unsigned types = 0;
            for (unsigned f = 0; f < am->mNumFaces; ++f) {
                const unsigned n = am->mFaces[f].mNumIndices;
                if (n == 0)
                    throw FormatError(path.string() + ": mesh '" + am->mName.C_Str() +
                                      "', face " + std::to_string(f) + " has no vertices");
                types |= n == 1   ? aiPrimitiveType_POINT
                         : n == 2 ? aiPrimitiveType_LINE
                         : n == 3 ? aiPrimitiveType_TRIANGLE
                                  : aiPrimitiveType_POLYGON;
            }
            am->mPrimitiveTypes = types;
        }
        try {
            scene = importer.ApplyPostProcessing(steps);
        } catch (const std::exception& e) {
            throw FormatError(path.string() + ": assimp failed while processing it: " + e.what());
        }
        if (!scene) {
            std::string msg = importer.GetErrorString();
            throw FormatError(path.string() + ": assimp cannot process it: " +
                              (msg.empty() ? std::string("no reason given") : msg));
        }
    }
    return scene;
}

Vec3f transformPoint(const aiMatrix4x4& m, const aiVector3D& v) {
    aiVector3D p = m * v;
    return {p.x, p.y, p.z};
}

/// Calls `visit(meshIndex, globalTransform, selected)` for every mesh instance in node order.
/// `selected` is true when the node or one of its ancestors is named `object` (or `object` is
/// empty) or the mesh itself is named `object`.
void forEachMeshInstance(
    const aiScene* scene, const std::string& object,
    const std::function<void(unsigned, const aiMatrix4x4&, bool)>& visit) {
    std::function<void(const aiNode*, const aiMatrix4x4&, bool, int)> walk =
        [&](const aiNode* node, const aiMatrix4x4& parent, bool parentSelected, int depth) {
            if (depth > 1000) return;  // a cycle or absurd depth: assimp validates, be safe
            aiMatrix4x4 global = parent * node->mTransformation;
            bool selected = parentSelected || object.empty() || object == node->mName.C_Str();
            for (unsigned i = 0; i < node->mNumMeshes; ++i) {
                unsigned m = node->mMeshes[i];
                if (m >= scene->mNumMeshes) continue;
                bool meshSelected =
                    selected || (scene->mMeshes[m] && object == scene->mMeshes[m]->mName.C_Str());
                visit(m, global, meshSelected);
            }
            for (unsigned c = 0; c < node->mNumChildren; ++c)
                if (node->mChildren[c]) walk(node->mChildren[c], global, selected, depth + 1);
        };
    walk(scene->mRootNode, aiMatrix4x4(), false, 0);
}

bool subtreeHasMesh(const aiNode* node, int depth) {
    if (node->mNumMeshes > 0) return true;
    if (depth > 1000) return false;
    for (unsigned c = 0; c < node->mNumChildren; ++c)
        if (node->mChildren[c] && subtreeHasMesh(node->mChildren[c], depth + 1)) return true;
    return false;
}

std::vector<std::string> objectNames(const aiScene* scene) {
    std::vector<std::string> names;
    auto add = [&](const std::string& n) {
        if (n.empty()) return;
        for (const std::string& e : names)
            if (e == n) return;
        names.push_back(n);
    };
    // Pre-order: a node that holds meshes (directly or below it), then its meshes' names.
    std::function<void(const aiNode*, int)> walk = [&](const aiNode* node, int depth) {
        if (depth > 1000 || !subtreeHasMesh(node, depth)) return;
        if (depth > 0) add(node->mName.C_Str());
        for (unsigned i = 0; i < node->mNumMeshes; ++i)
            if (node->mMeshes[i] < scene->mNumMeshes && scene->mMeshes[node->mMeshes[i]])
                add(scene->mMeshes[node->mMeshes[i]]->mName.C_Str());
        for (unsigned c = 0; c < node->mNumChildren; ++c)
            if (node->mChildren[c]) walk(node->mChildren[c], depth + 1);
    };
    walk(scene->mRootNode, 0);
    return names;
}

std::string joinNames(const std::vector<std::string>& names) {
    if (names.empty()) return "(the file has no named objects)";
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) s += (i ? ", '" : "'") + names[i] + "'";
    return s;
}

struct BitsHash {
    size_t operator()(const std::array<uint32_t, 3>& k) const {
        uint64_t h = 1469598103934665603ull;
        for (uint32_t v : k) h = (h ^ v) * 1099511628211ull;
        return size_t(h ^ (h >> 29));
    }
};

std::array<uint32_t, 3> bitsOf(const Vec3f& p) {
    std::array<uint32_t, 3> k;
    // +0 and -0 are the same place: add 0.0f turns -0 into +0.
    float c[3] = {p.x + 0.0f, p.y + 0.0f, p.z + 0.0f};
    std::memcpy(k.data(), c, sizeof c);
    return k;
}

}  // namespace

TriMesh readMesh(const fs::path& path, const std::string& object) {
    Assimp::Importer importer;
    // No aiProcess_JoinIdenticalVertices: the weld below joins by exact position across all
    // merged meshes, and assimp's join folds NaN vertices onto others (hiding them from
    // validate()).
    const aiScene* scene =
        importScene(importer, path,
                    aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_ValidateDataStructure);

    TriMesh mesh;
    std::unordered_map<std::array<uint32_t, 3>, int32_t, BitsHash> welded;
    std::vector<int32_t> remap;
    bool anySelected = false;
    size_t meshesUsed = 0;
    std::string singleName;
    forEachMeshInstance(scene, object, [&](unsigned m, const aiMatrix4x4& xf, bool selected) {
        if (!selected) return;
        anySelected = true;
        const aiMesh* am = scene->mMeshes[m];
        if (!am || !(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) || !am->mVertices) return;
        ++meshesUsed;
        singleName = am->mName.C_Str();
        remap.assign(am->mNumVertices, -1);
        for (unsigned f = 0; f < am->mNumFaces; ++f) {
            const aiFace& face = am->mFaces[f];
            if (face.mNumIndices != 3) continue;
            std::array<int32_t, 3> tri;
            for (int k = 0; k < 3; ++k) {
                unsigned vi = face.mIndices[k];
                if (vi >= am->mNumVertices)
                    throw FormatError(path.string() + ": mesh '" + am->mName.C_Str() + "', face " +
                                      std::to_string(f) + " refers to vertex " +
                                      std::to_string(vi) + " of " +
                                      std::to_string(am->mNumVertices));
                if (remap[vi] < 0) {
                    Vec3f p = transformPoint(xf, am->mVertices[vi]);
                    auto it = welded.emplace(bitsOf(p), int32_t(mesh.vertices.size()));
                    if (it.second) mesh.vertices.push_back(p);
                    remap[vi] = it.first->second;
                }
                tri[k] = remap[vi];
            }
            if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
            mesh.triangles.push_back(tri);
        }
    });
    if (!object.empty() && !anySelected)
        throw ValueError(path.string() + ": no object named '" + object +
                         "'; the file has: " + joinNames(objectNames(scene)));
    if (mesh.triangles.empty())
        throw FormatError(path.string() + ": " +
                          (object.empty() ? std::string("the file")
                                          : "object '" + object + "'") +
                          " holds no triangles (only points, lines or nothing)");
    if (!object.empty())
        mesh.name = object;
    else if (meshesUsed == 1 && !singleName.empty())
        mesh.name = singleName;
    else
        mesh.name = path.stem().string();
    mesh.validate(path.string());
    return mesh;
}

std::vector<std::string> listMeshObjects(const fs::path& path) {
    Assimp::Importer importer;
    const aiScene* scene = importScene(importer, path, aiProcess_ValidateDataStructure);
    return objectNames(scene);
}

StrandSet readPolylines(const fs::path& path) {
    Assimp::Importer importer;
    // No triangulation and no joining: lines must come through as they are.
    const aiScene* scene =
        importScene(importer, path, aiProcess_SortByPType | aiProcess_ValidateDataStructure);

    StrandSet strands;
    std::vector<Vec3f> current;
    auto flush = [&]() {
        if (current.size() >= 2) strands.addStrand(current.data(), uint32_t(current.size()));
        current.clear();
    };
    bool anyLines = false;
    forEachMeshInstance(scene, "", [&](unsigned m, const aiMatrix4x4& xf, bool) {
        const aiMesh* am = scene->mMeshes[m];
        if (!am || !(am->mPrimitiveTypes & aiPrimitiveType_LINE) || !am->mVertices) return;
        unsigned lastIndex = ~0u;
        for (unsigned f = 0; f < am->mNumFaces; ++f) {
            const aiFace& face = am->mFaces[f];
            if (face.mNumIndices != 2) continue;
            unsigned a = face.mIndices[0], b = face.mIndices[1];
            if (a >= am->mNumVertices || b >= am->mNumVertices)
                throw FormatError(path.string() + ": mesh '" + am->mName.C_Str() + "', line " +
                                  std::to_string(f) + " refers to a vertex past the " +
                                  std::to_string(am->mNumVertices) + " it has");
            anyLines = true;
            Vec3f pa = transformPoint(xf, am->mVertices[a]);
            Vec3f pb = transformPoint(xf, am->mVertices[b]);
            bool continues = !current.empty() &&
                             (a == lastIndex || bitsOf(pa) == bitsOf(current.back()));
            if (!continues) {
                flush();
                current.push_back(pa);
            }
            current.push_back(pb);
            lastIndex = b;
            if (current.size() > uint64_t(UINT32_MAX) / 2)
                throw FormatError(path.string() + ": polyline with more than 2^31 points");
        }
        flush();
    });
    if (!anyLines)
        throw FormatError(path.string() +
                          ": the file has no polylines (OBJ `l` records / line primitives)");
    strands.validate(path.string());
    return strands;
}

}  // namespace hairsr
