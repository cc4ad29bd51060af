// SPDX-License-Identifier: GPL-3.0-or-later
// HDF5 leaf: SrDataset::save / SrDataset::load (layout in sr_dataset.h). HDF5's own error
// printing is switched off; failures become IoError / FormatError naming file and data set.
#include <hdf5.h>

#include <cstring>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "core/learn/sr_dataset.h"

namespace hairsr {

namespace {

constexpr int kDatasetVersion = 1;
const char* kGroup = "sr_dataset";

/// Silences HDF5's automatic error stack printing for the lifetime of the object.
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

/// Closes an HDF5 handle on scope exit.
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
    if (a.id < 0 || H5Awrite(a.id, H5T_NATIVE_INT, &value) < 0)
        throw IoError(file + ": cannot write attribute " + name);
}

int readAttr(hid_t g, const char* name, const std::string& file) {
    if (H5Aexists(g, name) <= 0)
        throw FormatError(file + ": /" + kGroup + " lacks the attribute '" + name + "'");
    Handle a{H5Aopen(g, name, H5P_DEFAULT), H5Aclose};
    int v = 0;
    if (a.id < 0 || H5Aread(a.id, H5T_NATIVE_INT, &v) < 0)
        throw FormatError(file + ": cannot read attribute /" + kGroup + "/" + name);
    return v;
}

/// Writes [n x rest...] float32 from the per-sample vectors chosen by `get`.
template <class Get>
void writeArray(hid_t g, const char* name, const std::vector<SrSample>& s,
                const std::vector<hsize_t>& rest, Get get, const std::string& file) {
    std::vector<hsize_t> dims{hsize_t(s.size())};
    dims.insert(dims.end(), rest.begin(), rest.end());
    size_t per = 1;
    for (hsize_t d : rest) per *= size_t(d);
    std::vector<float> buf(per * s.size(), 0.0f);
    for (size_t i = 0; i < s.size(); ++i) {
        const std::vector<float>& v = get(s[i]);
        if (!v.empty()) std::memcpy(buf.data() + i * per, v.data(), per * sizeof(float));
    }
    Handle space{H5Screate_simple(int(dims.size()), dims.data(), nullptr), H5Sclose};
    Handle d{H5Dcreate2(g, name, H5T_IEEE_F32LE, space.id, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose};
    if (d.id < 0 || H5Dwrite(d.id, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
        throw IoError(file + ": cannot write data set /" + kGroup + "/" + name);
}

std::vector<float> readArray(hid_t g, const char* name, const std::vector<hsize_t>& dims,
                             const std::string& file) {
    const std::string path = std::string("/") + kGroup + "/" + name;
    if (H5Lexists(g, name, H5P_DEFAULT) <= 0) throw FormatError(file + ": " + path + " is missing");
    Handle d{H5Dopen2(g, name, H5P_DEFAULT), H5Dclose};
    if (d.id < 0) throw FormatError(file + ": cannot open " + path);
    Handle space{H5Dget_space(d.id), H5Sclose};
    int rank = H5Sget_simple_extent_ndims(space.id);
    std::vector<hsize_t> got(rank > 0 ? rank : 0);
    if (rank > 0) H5Sget_simple_extent_dims(space.id, got.data(), nullptr);
    if (got != dims) {
        auto str = [](const std::vector<hsize_t>& v) {
            std::string s = "[";
            for (size_t i = 0; i < v.size(); ++i) s += (i ? " x " : "") + std::to_string(v[i]);
            return s + "]";
        };
        throw FormatError(file + ": " + path + " has shape " + str(got) + ", the attributes say " +
                          str(dims));
    }
    size_t n = 1;
    for (hsize_t x : dims) n *= size_t(x);
    std::vector<float> buf(n);
    if (H5Dread(d.id, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
        throw FormatError(file + ": cannot read " + path);
    return buf;
}

}  // namespace

void SrDataset::save(const std::filesystem::path& file) const {
    QuietHdf5 quiet;
    const std::string fs = file.string();
    AtomicFile out(file);
    {
        Handle f{H5Fcreate(out.tempPath().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
        if (f.id < 0) throw IoError(fs + ": cannot create the HDF5 file");
        Handle g{H5Gcreate2(f.id, kGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
        if (g.id < 0) throw IoError(fs + ": cannot create group /" + kGroup);
        const int H = h() * factor(), W = w() * factor();
        bool guides = false;
        for (const SrSample& s : mSamples) guides = guides || !s.guideMask.empty();
        writeAttr(g.id, "version", kDatasetVersion, fs);
        writeAttr(g.id, "count", int(size()), fs);
        writeAttr(g.id, "h", h(), fs);
        writeAttr(g.id, "w", w(), fs);
        writeAttr(g.id, "factor", factor(), fs);
        writeAttr(g.id, "channels", channels(), fs);
        writeAttr(g.id, "static_channels", staticChannels(), fs);
        writeAttr(g.id, "has_guides", guides ? 1 : 0, fs);
        writeAttr(g.id, "field_rotation", mField == "rotation" ? 1 : 0, fs);
        const hsize_t C = channels(), S = staticChannels();
        writeArray(g.id, "lr", mSamples, {C, hsize_t(h()), hsize_t(w())},
                   [](const SrSample& s) -> const std::vector<float>& { return s.lr; }, fs);
        writeArray(g.id, "stat", mSamples, {S, hsize_t(H), hsize_t(W)},
                   [](const SrSample& s) -> const std::vector<float>& { return s.stat; }, fs);
        writeArray(g.id, "hr", mSamples, {C, hsize_t(H), hsize_t(W)},
                   [](const SrSample& s) -> const std::vector<float>& { return s.hr; }, fs);
        writeArray(g.id, "mask", mSamples, {hsize_t(H), hsize_t(W)},
                   [](const SrSample& s) -> const std::vector<float>& { return s.mask; }, fs);
        if (guides) {
            writeArray(g.id, "guide_mask", mSamples, {hsize_t(H), hsize_t(W)},
                       [](const SrSample& s) -> const std::vector<float>& { return s.guideMask; }, fs);
            writeArray(g.id, "guide_values", mSamples, {C, hsize_t(H), hsize_t(W)},
                       [](const SrSample& s) -> const std::vector<float>& { return s.guideValues; }, fs);
        }
        if (H5Fflush(f.id, H5F_SCOPE_GLOBAL) < 0) throw IoError(fs + ": flush failed");
    }
    out.commit();
}

SrDataset SrDataset::load(const std::filesystem::path& file) {
    QuietHdf5 quiet;
    const std::string fs = file.string();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec)) throw IoError(fs + ": no such file");
    if (H5Fis_hdf5(file.c_str()) <= 0) throw FormatError(fs + ": not an HDF5 file");
    Handle f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
    if (f.id < 0) throw IoError(fs + ": cannot open the HDF5 file");
    if (H5Lexists(f.id, kGroup, H5P_DEFAULT) <= 0)
        throw FormatError(fs + ": no /" + kGroup + " group: not an SR data set");
    Handle g{H5Gopen2(f.id, kGroup, H5P_DEFAULT), H5Gclose};
    const int version = readAttr(g.id, "version", fs);
    if (version != kDatasetVersion)
        throw FormatError(fs + ": SR data set version " + std::to_string(version) +
                          ", this build reads " + std::to_string(kDatasetVersion));
    const int n = readAttr(g.id, "count", fs), h = readAttr(g.id, "h", fs),
              w = readAttr(g.id, "w", fs), factor = readAttr(g.id, "factor", fs),
              C = readAttr(g.id, "channels", fs), S = readAttr(g.id, "static_channels", fs),
              guides = readAttr(g.id, "has_guides", fs);
    if (n < 0 || h < 0 || w < 0 || C < 0 || S < 0 || (n > 0 && (h < 1 || w < 1 || C < 1)) ||
        (factor != 2 && factor != 4 && n > 0) || h > 65536 || w > 65536)
        throw FormatError(fs + ": implausible SR data set attributes (count " + std::to_string(n) +
                          ", " + std::to_string(h) + " x " + std::to_string(w) + ", factor " +
                          std::to_string(factor) + ", channels " + std::to_string(C) + ")");
    SrDataset ds;
    // 1 = rotation field; absent in files written before rotation mode (displacement).
    if (H5Aexists(g.id, "field_rotation") > 0) ds.setField(readAttr(g.id, "field_rotation", fs) ? "rotation" : "displacement");
    if (n == 0) return ds;
    const hsize_t N = n, H = hsize_t(h) * factor, W = hsize_t(w) * factor;
    auto lr = readArray(g.id, "lr", {N, hsize_t(C), hsize_t(h), hsize_t(w)}, fs);
    auto st = readArray(g.id, "stat", {N, hsize_t(S), H, W}, fs);
    auto hr = readArray(g.id, "hr", {N, hsize_t(C), H, W}, fs);
    auto mk = readArray(g.id, "mask", {N, H, W}, fs);
    std::vector<float> gm, gv;
    if (guides) {
        gm = readArray(g.id, "guide_mask", {N, H, W}, fs);
        gv = readArray(g.id, "guide_values", {N, hsize_t(C), H, W}, fs);
    }
    const size_t lrN = size_t(C) * h * w, hrN = size_t(H) * W;
    for (int i = 0; i < n; ++i) {
        SrSample s;
        s.h = h;
        s.w = w;
        s.factor = factor;
        s.channels = C;
        s.staticChannels = S;
        s.lr.assign(lr.begin() + i * lrN, lr.begin() + (i + 1) * lrN);
        s.stat.assign(st.begin() + i * S * hrN, st.begin() + (i + 1) * S * hrN);
        s.hr.assign(hr.begin() + i * C * hrN, hr.begin() + (i + 1) * C * hrN);
        s.mask.assign(mk.begin() + i * hrN, mk.begin() + (i + 1) * hrN);
        if (guides) {
            s.guideMask.assign(gm.begin() + i * hrN, gm.begin() + (i + 1) * hrN);
            bool any = false;
            for (float v : s.guideMask) any = any || v != 0;
            if (any) s.guideValues.assign(gv.begin() + i * C * hrN, gv.begin() + (i + 1) * C * hrN);
            else s.guideMask.clear();
        }
        try {
            ds.append(std::move(s));
        } catch (const ValueError& e) {
            throw FormatError(fs + ": " + e.what());
        }
    }
    return ds;
}

}  // namespace hairsr
