// SPDX-License-Identifier: GPL-3.0-or-later
// Plain-text OBJ writers (meshes and polylines). No assimp: the format is trivial and writing it
// directly keeps float32 positions exact (9 significant digits) and the record order ours.
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "io/mesh/mesh_import.h"

namespace hairsr {

namespace {

/// Buffered text output into an AtomicFile's temporary path; commit() renames it into place.
class TextOut {
public:
    explicit TextOut(const std::filesystem::path& target) : mFile(target) {
        mFp = std::fopen(mFile.tempPath().c_str(), "wb");
        if (!mFp)
            throw IoError(target.string() + ": cannot create the temporary file " +
                          mFile.tempPath().string() + ": " + std::strerror(errno));
        mBuf.reserve(1 << 16);
    }
    ~TextOut() {
        if (mFp) std::fclose(mFp);
    }
    void put(const char* s, size_t n) {
        mBuf.append(s, n);
        if (mBuf.size() >= (1 << 16)) drain();
    }
    void put(const std::string& s) { put(s.data(), s.size()); }
    /// `v x y z` with 9 significant digits: enough for a correctly rounded parser to return
    /// the same float32, and (unlike the shortest round-trip form, which can sit near half an
    /// ulp) it keeps assimp's looser parser within one ulp.
    void vertex(const Vec3f& p) {
        char line[96];
        char* end = line + sizeof line;
        char* c = line;
        *c++ = 'v';
        for (float x : {p.x, p.y, p.z}) {
            *c++ = ' ';
            c = std::to_chars(c, end, x, std::chars_format::general, 9).ptr;
        }
        *c++ = '\n';
        put(line, size_t(c - line));
    }
    void index(uint64_t i) {
        char s[24];
        s[0] = ' ';
        char* e = std::to_chars(s + 1, s + sizeof s, i).ptr;
        put(s, size_t(e - s));
    }
    void commit() {
        drain();
        int rc = std::fclose(mFp);
        mFp = nullptr;
        if (rc != 0)
            throw IoError(mFile.target().string() + ": writing failed: " + std::strerror(errno));
        mFile.commit();
    }

private:
    void drain() {
        if (mBuf.empty()) return;
        if (std::fwrite(mBuf.data(), 1, mBuf.size(), mFp) != mBuf.size())
            throw IoError(mFile.target().string() + ": writing failed: " + std::strerror(errno));
        mBuf.clear();
    }
    AtomicFile mFile;
    std::FILE* mFp = nullptr;
    std::string mBuf;
};

std::string oneLine(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r') c = '_';
    return s;
}

}  // namespace

void writeObjMesh(const std::filesystem::path& path, const TriMesh& mesh) {
    mesh.validate("writeObjMesh " + path.string());
    TextOut out(path);
    out.put("# written by hairsr\n");
    if (!mesh.name.empty()) out.put("o " + oneLine(mesh.name) + "\n");
    for (const Vec3f& v : mesh.vertices) out.vertex(v);
    for (const auto& t : mesh.triangles) {
        out.put("f", 1);
        for (int32_t i : t) out.index(uint64_t(i) + 1);
        out.put("\n", 1);
    }
    out.commit();
}

void writeObjPolylines(const std::filesystem::path& path, const StrandSet& strands) {
    const std::string where = "writeObjPolylines " + path.string();
    strands.validate(where);
    for (size_t s = 0; s < strands.strandCount(); ++s)
        if (strands.pointsOf(s) < 2)
            throw ValueError(where + ": strand " + std::to_string(s) + " has " +
                             std::to_string(strands.pointsOf(s)) +
                             " point(s); an OBJ polyline (`l`) needs at least 2");
    TextOut out(path);
    out.put("# written by hairsr: " + std::to_string(strands.strandCount()) + " strands, " +
            std::to_string(strands.pointCount()) + " points\n");
    for (const Vec3f& v : strands.positions) out.vertex(v);
    for (size_t s = 0; s < strands.strandCount(); ++s) {
        out.put("l", 1);
        for (uint32_t i = strands.first(s); i < strands.offsets[s + 1]; ++i)
            out.index(uint64_t(i) + 1);
        out.put("\n", 1);
    }
    out.commit();
}

}  // namespace hairsr
