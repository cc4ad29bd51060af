// SPDX-License-Identifier: GPL-3.0-or-later
// HDF5 leaf: per-strand decoder shards (layout in strand_data.h). HDF5's own error printing is
// switched off; failures become IoError / FormatError naming file and data set.
#include <hdf5.h>

#include <cstring>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/learn/strand_data.h"

namespace hairsr {

namespace {

constexpr int kShardVersion = 1;
const char* kGroup = "strand_scene";

class QuietHdf5 {
public:
    QuietHdf5() {
        H5Eget_auto2(H5E_DEFAULT, &mFunc, &mData);
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    }
    ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, mFunc, mData); }

private:
    H5E_auto2_t mFunc = nullptr;
    void* mData = nullptr;
};

struct Handle {
    hid_t id;
    herr_t (*close)(hid_t);
    ~Handle() {
        if (id >= 0) close(id);
    }
};

void writeAttr(hid_t g, const char* name, int value, const std::string& file) {
    Handle space{H5Screate(H5S_SCALAR), H5Sclose};
    Handle a{H5Acreate2(g, name, H5T_NATIVE_INT, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
    if (a.id < 0 || H5Awrite(a.id, H5T_NATIVE_INT, &value) < 0) throw IoError(file + ": cannot write attribute " + name);
}

int readAttr(hid_t g, const char* name, const std::string& file) {
    if (H5Aexists(g, name) <= 0) throw FormatError(file + ": /" + kGroup + " lacks the attribute '" + name + "'");
    Handle a{H5Aopen(g, name, H5P_DEFAULT), H5Aclose};
    int v = 0;
    if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_INT, &v) < 0)
        throw FormatError(file + ": cannot read attribute /" + kGroup + "/" + name);
    return v;
}

template <class T>
void writeData(hid_t g, const char* name, const std::vector<T>& v, std::vector<hsize_t> dims, hid_t fileType,
               hid_t memType, const std::string& file) {
    size_t n = 1;
    for (hsize_t d : dims) n *= size_t(d);
    if (n != v.size()) throw ValueError(file + ": " + name + " has " + std::to_string(v.size()) + " values, expected " + std::to_string(n));
    Handle space{H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose};
    Handle d{H5Dcreate2(g, name, fileType, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
    if (d.id < 0 || (n > 0 && H5Dwrite(d.id, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0))
        throw IoError(file + ": cannot write data set /" + kGroup + "/" + name);
}

template <class T>
std::vector<T> readData(hid_t g, const char* name, const std::vector<hsize_t>& dims, hid_t memType, const std::string& file) {
    const std::string path = std::string("/") + kGroup + "/" + name;
    if (H5Lexists(g, name, H5P_DEFAULT) <= 0) throw FormatError(file + ": " + path + " is missing");
    Handle d{H5Dopen2(g, name, H5P_DEFAULT), H5Dclose};
    if (d.id < 0) throw FormatError(file + ": cannot open " + path);
    Handle space{H5Dget_space(d.id), H5Sclose};
    const int rank = H5Sget_simple_extent_ndims(space.id);
    std::vector<hsize_t> got(size_t(rank > 0 ? rank : 0));
    if (rank > 0) H5Sget_simple_extent_dims(space.id, got.data(), nullptr);
    if (got != dims) throw FormatError(file + ": " + path + " does not have the shape its attributes say");
    size_t n = 1;
    for (hsize_t x : dims) n *= size_t(x);
    std::vector<T> buf(n);
    if (n > 0 && H5Dread(d.id, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
        throw FormatError(file + ": cannot read " + path);
    return buf;
}

std::vector<float> flatten(const std::vector<Vec3f>& v) {
    std::vector<float> out(v.size() * 3);
    for (size_t i = 0; i < v.size(); ++i) {
        out[3 * i] = v[i].x;
        out[3 * i + 1] = v[i].y;
        out[3 * i + 2] = v[i].z;
    }
    return out;
}

void writeStrands(hid_t g, const char* prefix, const BoundStrands& b, const std::string& file) {
    const hsize_t n = b.count(), P = b.samples;
    const std::string p = prefix;
    writeData(g, (p + "_rest").c_str(), flatten(b.rest), {n, P, 3}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, file);
    writeData(g, (p + "_len").c_str(), b.restLengths, {n, P}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, file);
    std::vector<float> uv, fr;
    for (size_t s = 0; s < b.count(); ++s) {
        uv.push_back(b.uvs[s].x);
        uv.push_back(b.uvs[s].y);
        const Frame& f = b.frames[s];
        for (const Vec3d& v : {f.origin, f.tangent, f.bitangent, f.normal}) {
            fr.push_back(float(v.x));
            fr.push_back(float(v.y));
            fr.push_back(float(v.z));
        }
    }
    writeData(g, (p + "_uv").c_str(), uv, {n, 2}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, file);
    writeData(g, (p + "_frame").c_str(), fr, {n, 12}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, file);
}

BoundStrands readStrands(hid_t g, const char* prefix, hsize_t n, hsize_t P, const std::string& file) {
    const std::string p = prefix;
    BoundStrands b;
    b.samples = uint32_t(P);
    const std::vector<float> rest = readData<float>(g, (p + "_rest").c_str(), {n, P, 3}, H5T_NATIVE_FLOAT, file);
    b.rest.resize(size_t(n * P));
    for (size_t i = 0; i < b.rest.size(); ++i) b.rest[i] = {rest[3 * i], rest[3 * i + 1], rest[3 * i + 2]};
    b.restLengths = readData<float>(g, (p + "_len").c_str(), {n, P}, H5T_NATIVE_FLOAT, file);
    const std::vector<float> uv = readData<float>(g, (p + "_uv").c_str(), {n, 2}, H5T_NATIVE_FLOAT, file);
    const std::vector<float> fr = readData<float>(g, (p + "_frame").c_str(), {n, 12}, H5T_NATIVE_FLOAT, file);
    b.uvs.resize(size_t(n));
    b.frames.resize(size_t(n));
    b.roots.resize(size_t(n));  // not stored: count() is the number of bindings
    for (size_t s = 0; s < size_t(n); ++s) {
        b.uvs[s] = {uv[2 * s], uv[2 * s + 1]};
        const float* f = &fr[12 * s];
        Frame& o = b.frames[s];
        o.origin = Vec3d(f[0], f[1], f[2]);
        o.tangent = Vec3d(f[3], f[4], f[5]);
        o.bitangent = Vec3d(f[6], f[7], f[8]);
        o.normal = Vec3d(f[9], f[10], f[11]);
    }
    return b;
}

}  // namespace

void saveStrandScene(const std::filesystem::path& file, const StrandScene& s) {
    s.validate(file.string());
    QuietHdf5 quiet;
    const std::string fs = file.string();
    AtomicFile out(file);
    {
        Handle f{H5Fcreate(out.tempPath().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
        if (f.id < 0) throw IoError(fs + ": cannot create the HDF5 file");
        Handle g{H5Gcreate2(f.id, kGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
        if (g.id < 0) throw IoError(fs + ": cannot create group /" + kGroup);
        const hsize_t P = s.samples(), G = s.guides.count(), N = s.dense.count(), T = hsize_t(s.frames);
        writeAttr(g.id, "version", kShardVersion, fs);
        writeAttr(g.id, "samples", int(P), fs);
        writeAttr(g.id, "guides", int(G), fs);
        writeAttr(g.id, "dense", int(N), fs);
        writeAttr(g.id, "frames", int(T), fs);
        writeStrands(g.id, "guide", s.guides, fs);
        writeStrands(g.id, "dense", s.dense, fs);
        std::vector<float> isGuide(s.isGuide.begin(), s.isGuide.end());
        writeData(g.id, "is_guide", isGuide, {N}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, fs);
        writeData(g.id, "guide_offsets", s.guideOffsets, {T, G, P, 3}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, fs);
        writeData(g.id, "dense_offsets", s.denseOffsets, {T, N, P, 3}, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, fs);
        const std::vector<double> scalars{s.metresPerUnit, s.down.x, s.down.y, s.down.z};
        writeData(g.id, "scalars", scalars, {4}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, fs);
        const std::vector<uint8_t> spec(s.spec.begin(), s.spec.end());
        writeData(g.id, "spec", spec, {hsize_t(spec.size())}, H5T_STD_U8LE, H5T_NATIVE_UINT8, fs);
        if (H5Fflush(f.id, H5F_SCOPE_GLOBAL) < 0) throw IoError(fs + ": flush failed");
    }
    out.commit();
}

StrandScene loadStrandScene(const std::filesystem::path& file) {
    QuietHdf5 quiet;
    const std::string fs = file.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) throw IoError(fs + ": no such file");
    if (H5Fis_hdf5(file.c_str()) <= 0) throw FormatError(fs + ": not an HDF5 file");
    Handle f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    if (f.id < 0) throw IoError(fs + ": cannot open the HDF5 file");
    if (H5Lexists(f.id, kGroup, H5P_DEFAULT) <= 0) throw FormatError(fs + ": no /" + kGroup + " group: not a strand shard");
    Handle g{H5Gopen2(f.id, kGroup, H5P_DEFAULT), H5Gclose};
    const int version = readAttr(g.id, "version", fs);
    if (version != kShardVersion)
        throw FormatError(fs + ": strand shard version " + std::to_string(version) + ", this build reads " +
                          std::to_string(kShardVersion));
    const int P = readAttr(g.id, "samples", fs), G = readAttr(g.id, "guides", fs), N = readAttr(g.id, "dense", fs),
              T = readAttr(g.id, "frames", fs);
    if (P < 2 || P > 1024 || G < 1 || N < 1 || T < 1 || G > 10000000 || N > 100000000 || T > 1000000)
        throw FormatError(fs + ": implausible strand shard attributes (samples " + std::to_string(P) + ", guides " +
                          std::to_string(G) + ", dense " + std::to_string(N) + ", frames " + std::to_string(T) + ")");
    StrandScene s;
    s.frames = T;
    s.guides = readStrands(g.id, "guide", hsize_t(G), hsize_t(P), fs);
    s.dense = readStrands(g.id, "dense", hsize_t(N), hsize_t(P), fs);
    for (float v : readData<float>(g.id, "is_guide", {hsize_t(N)}, H5T_NATIVE_FLOAT, fs)) s.isGuide.push_back(v != 0);
    s.guideOffsets = readData<float>(g.id, "guide_offsets", {hsize_t(T), hsize_t(G), hsize_t(P), 3}, H5T_NATIVE_FLOAT, fs);
    s.denseOffsets = readData<float>(g.id, "dense_offsets", {hsize_t(T), hsize_t(N), hsize_t(P), 3}, H5T_NATIVE_FLOAT, fs);
    const std::vector<double> sc = readData<double>(g.id, "scalars", {4}, H5T_NATIVE_DOUBLE, fs);
    s.metresPerUnit = sc[0];
    s.down = {sc[1], sc[2], sc[3]};
    Handle d{H5Dopen2(g.id, "spec", H5P_DEFAULT), H5Dclose};
    if (d.id < 0) throw FormatError(fs + ": /" + kGroup + "/spec is missing");
    Handle space{H5Dget_space(d.id), H5Sclose};
    const hssize_t n = H5Sget_simple_extent_npoints(space.id);
    const std::vector<uint8_t> spec = readData<uint8_t>(g.id, "spec", {hsize_t(n > 0 ? n : 0)}, H5T_NATIVE_UINT8, fs);
    s.spec.assign(spec.begin(), spec.end());
    try {
        s.validate(fs);
    } catch (const ValueError& e) {
        throw FormatError(e.what());
    }
    return s;
}

}  // namespace hairsr
