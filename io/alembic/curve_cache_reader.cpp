// SPDX-License-Identifier: GPL-3.0-or-later
// CurveCacheReader: reads the first AbcGeom Curves object of an Alembic-HDF5 archive
// (AbcCoreHDF5 layout, file version -8) with plain libhdf5.
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>

#include "core/base/error.h"
#include "io/alembic/abc_archive.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/hdf5_util.h"

namespace hairsr {

using abc::Hid;
using abc::Pod;
using abc::PropertyInfo;
using abc::QuietHdf5;

namespace {
std::map<std::string, std::string> parseMeta(const std::string& text) {
    std::map<std::string, std::string> out;
    size_t pos = 0;
    while (pos <= text.size()) {
        size_t end = text.find(';', pos);
        if (end == std::string::npos) end = text.size();
        const std::string item = text.substr(pos, end - pos);
        const size_t eq = item.find('=');
        if (eq != std::string::npos) out[item.substr(0, eq)] = item.substr(eq + 1);
        pos = end + 1;
    }
    return out;
}

const char* podName(Pod pod) {
    static const char* const kNames[] = {"bool",   "uint8",  "int8",    "uint16",
                                         "int16",  "uint32", "int32",   "uint64",
                                         "int64",  "float16", "float32", "float64"};
    return kNames[int(pod)];
}

bool hasAttr(hid_t loc, const std::string& name) { return H5Aexists(loc, name.c_str()) > 0; }

bool hasLink(hid_t loc, const std::string& name) {
    return H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0;
}
}  // namespace

size_t CurveCacheInfo::pointCount() const {
    size_t n = 0;
    for (int32_t v : nVertices) n += size_t(v > 0 ? v : 0);
    return n;
}

struct CurveCacheReader::Impl {
    std::string file;
    Hid fileId, geom;
    CurveCacheInfo info;
    PropertyInfo pInfo, nvInfo, basisInfo, boundsInfo, widthInfo, velInfo;
    size_t points = 0;
    uint64_t fileBytes = 0;  // no sample can hold more bytes than the file: bounds allocations

    [[noreturn]] void bad(const std::string& what) const {
        throw FormatError(file + ": " + what);
    }
    [[noreturn]] void badHdf5(const std::string& what) const {
        throw FormatError(file + ": " + what + ": " + abc::hdf5ErrorText());
    }

    std::optional<std::string> readString(hid_t loc, const std::string& name,
                                          const std::string& where) const {
        if (!hasAttr(loc, name)) return std::nullopt;
        Hid attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
        if (!attr.valid()) badHdf5("cannot open attribute " + where + "@" + name);
        Hid type(H5Aget_type(attr));
        if (!type.valid() || H5Tget_class(type) != H5T_STRING)
            bad("attribute " + where + "@" + name + " is not a string");
        if (H5Tis_variable_str(type) > 0) {
            // Not what Alembic writes (its reader would get garbage), but read it anyway.
            char* s = nullptr;
            Hid mem(H5Tcopy(H5T_C_S1));
            H5Tset_size(mem, H5T_VARIABLE);
            if (H5Aread(attr, mem, &s) < 0) badHdf5("cannot read " + where + "@" + name);
            std::string out = s ? s : "";
            Hid space(H5Aget_space(attr));
            H5Dvlen_reclaim(mem, space, H5P_DEFAULT, &s);
            return out;
        }
        const size_t size = H5Tget_size(type);
        if (size == 0 || size > fileBytes) bad("attribute " + where + "@" + name + " has size 0");
        std::vector<char> buf(size + 1, '\0');
        if (H5Aread(attr, type, buf.data()) < 0) badHdf5("cannot read " + where + "@" + name);
        return std::string(buf.data());  // up to the first NUL
    }

    /// Reads a 1-D attribute of integers or floats as `T`; checks the element count.
    template <typename T>
    std::vector<T> readNumbers(hid_t loc, const std::string& name, hid_t memType,
                               const std::string& where, bool allowScalar) const {
        Hid attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
        if (!attr.valid()) badHdf5("cannot open attribute " + where + "@" + name);
        Hid type(H5Aget_type(attr));
        const H5T_class_t cls = H5Tget_class(type);
        if (cls != H5T_INTEGER && cls != H5T_FLOAT)
            bad("attribute " + where + "@" + name + " is not numeric");
        Hid space(H5Aget_space(attr));
        const H5S_class_t sc = H5Sget_simple_extent_type(space);
        if (sc == H5S_SCALAR && !allowScalar)
            bad("attribute " + where + "@" + name + " has a SCALAR dataspace (must be SIMPLE)");
        if (sc != H5S_SCALAR && (sc != H5S_SIMPLE || H5Sget_simple_extent_ndims(space) != 1))
            bad("attribute " + where + "@" + name + " is not rank 1");
        const hssize_t n = H5Sget_simple_extent_npoints(space);
        if (n < 0 || n > (1 << 20)) bad("attribute " + where + "@" + name + " has a bad size");
        std::vector<T> out(static_cast<size_t>(n));
        if (n > 0 && H5Aread(attr, memType, out.data()) < 0)
            badHdf5("cannot read attribute " + where + "@" + name);
        return out;
    }

    PropertyInfo readInfo(const std::string& name, int kind, Pod pod, int extent) const {
        const std::string where = info.curvesPath + "/.prop/.geom";
        auto words = readNumbers<uint32_t>(geom, name + ".info", H5T_NATIVE_UINT32, where, false);
        const bool hasSmp0 = kind == 1 ? hasAttr(geom, name + ".smp0")
                                       : hasLink(geom, name + ".smp0");
        PropertyInfo pi;
        if (!abc::decodeInfo(words.data(), words.size(), hasSmp0, pi))
            bad("property " + where + "/" + name + " has a malformed .info");
        if (pi.kind != kind)
            bad("property " + where + "/" + name + " is a " +
                (pi.kind == 0 ? "compound" : pi.kind == 1 ? "scalar" : "array") +
                " property, expected " + (kind == 1 ? "scalar" : "array"));
        if (pi.pod != pod || pi.extent != extent)
            bad("property " + where + "/" + name + " holds " + podName(pi.pod) + " x " +
                std::to_string(pi.extent) + ", expected " + podName(pod) + " x " +
                std::to_string(extent));
        if (pi.numSamples == 0 || !hasSmp0)
            bad("property " + where + "/" + name + " has no samples");
        return pi;
    }

    uint32_t resolve(const PropertyInfo& pi, int sample) const {
        uint32_t i = uint32_t(sample);
        if (i > pi.lastChanged) i = pi.lastChanged;
        if (i < pi.firstChanged) i = 0;
        return i;
    }

    void checkSample(int sample) const {
        if (sample < 0 || sample >= info.frames)
            throw ValueError(file + ": sample " + std::to_string(sample) + " is outside [0, " +
                             std::to_string(info.frames) + ")");
    }

    /// Reads array sample `index` of `name` (`elements` x extent values of `memType`).
    void readArray(const std::string& name, const PropertyInfo& pi, uint32_t index,
                   size_t elements, hid_t memType, H5T_class_t cls, void* out) const {
        const std::string rel =
            index == 0 ? name + ".smp0" : name + ".smpi/" + abc::sampleName(index);
        const std::string path = info.curvesPath + "/.prop/.geom/" + rel;
        if (index > 0 && !hasLink(geom, name + ".smpi")) bad("missing " + name + ".smpi group");
        if (!hasLink(geom, rel)) bad("missing sample dataset " + path);
        Hid ds(H5Dopen2(geom, rel.c_str(), H5P_DEFAULT));
        if (!ds.valid()) badHdf5("cannot open dataset " + path);
        Hid type(H5Dget_type(ds));
        if (H5Tget_class(type) != cls || H5Tget_size(type) != abc::podBytes(pi.pod))
            bad("dataset " + path + " does not hold " + podName(pi.pod) + " values");
        Hid space(H5Dget_space(ds));
        const H5S_class_t sc = H5Sget_simple_extent_type(space);
        size_t n = 0;
        if (sc == H5S_SIMPLE) {
            if (H5Sget_simple_extent_ndims(space) != 1) bad("dataset " + path + " is not rank 1");
            n = size_t(H5Sget_simple_extent_npoints(space));
        } else if (sc != H5S_NULL) {
            bad("dataset " + path + " has a SCALAR dataspace");
        }
        const size_t expected = elements * size_t(pi.extent);
        if (n != expected)
            bad("dataset " + path + " holds " + std::to_string(n) + " values, expected " +
                std::to_string(expected));
        if (n > 0 && H5Dread(ds, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
            badHdf5("cannot read dataset " + path + " (truncated file?)");
    }

    /// Element count of an array sample (dataset size / extent).
    size_t arrayElements(const std::string& name, const PropertyInfo& pi, uint32_t index) const {
        const std::string rel =
            index == 0 ? name + ".smp0" : name + ".smpi/" + abc::sampleName(index);
        if (!hasLink(geom, rel)) bad("missing sample dataset " + info.curvesPath + "/" + rel);
        Hid ds(H5Dopen2(geom, rel.c_str(), H5P_DEFAULT));
        if (!ds.valid()) badHdf5("cannot open dataset " + rel);
        Hid space(H5Dget_space(ds));
        if (H5Sget_simple_extent_type(space) == H5S_NULL) return 0;
        if (H5Sget_simple_extent_ndims(space) != 1) bad("dataset " + rel + " is not rank 1");
        const hssize_t n = H5Sget_simple_extent_npoints(space);
        if (n < 0 || uint64_t(n) * abc::podBytes(pi.pod) > fileBytes)
            bad("dataset " + rel + " claims more values than the file can hold");
        return size_t(n) / size_t(pi.extent);
    }

    template <typename T>
    std::vector<T> readScalar(const std::string& name, const PropertyInfo& pi, uint32_t index,
                              hid_t memType) const {
        const std::string where = info.curvesPath + "/.prop/.geom";
        if (index == 0) return readNumbers<T>(geom, name + ".smp0", memType, where, true);
        const std::string g = name + ".smpi";
        if (!hasLink(geom, g)) bad("missing " + where + "/" + g + " group");
        Hid grp(H5Gopen2(geom, g.c_str(), H5P_DEFAULT));
        if (!grp.valid()) badHdf5("cannot open group " + where + "/" + g);
        const std::string s = abc::sampleName(index);
        if (!hasAttr(grp, s)) bad("missing sample " + where + "/" + g + "@" + s);
        return readNumbers<T>(grp, s, memType, where + "/" + g, true);
    }

    /// Children of an object group in creation order (name order when untracked), skipping
    /// `.prop`.
    std::vector<std::string> children(hid_t group) const {
        std::vector<std::string> names;
        auto cb = [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
            static_cast<std::vector<std::string>*>(data)->push_back(name);
            return 0;
        };
        if (H5Literate(group, H5_INDEX_CRT_ORDER, H5_ITER_INC, nullptr, cb, &names) < 0) {
            H5Eclear2(H5E_DEFAULT);
            names.clear();
            if (H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr, cb, &names) < 0)
                badHdf5("cannot list the children of an object");
        }
        std::vector<std::string> out;
        for (auto& n : names)
            if (n != ".prop") out.push_back(n);
        return out;
    }

    bool findCurves(hid_t group, const std::string& path, int depth, int& budget) {
        if (depth > 64 || --budget < 0) return false;
        for (const std::string& name : children(group)) {
            Hid obj(H5Oopen(group, name.c_str(), H5P_DEFAULT));
            if (!obj.valid()) {
                H5Eclear2(H5E_DEFAULT);
                continue;
            }
            if (H5Iget_type(obj) != H5I_GROUP) continue;
            const std::string childPath = path + "/" + name;
            auto meta = readString(obj, ".prop.meta", "/ABC" + childPath);
            if (meta) {
                auto kv = parseMeta(*meta);
                if (kv["schemaObjTitle"] == "AbcGeom_Curve_v2:.geom" ||
                    kv["schema"] == "AbcGeom_Curve_v2") {
                    info.curvesPath = childPath;
                    if (!hasLink(obj, ".prop"))
                        bad("curves object " + childPath + " has no .prop group");
                    Hid prop(H5Gopen2(obj, ".prop", H5P_DEFAULT));
                    if (!prop.valid() || !hasAttr(prop, ".geom.info") || !hasLink(prop, ".geom"))
                        bad("curves object " + childPath + " has no .geom compound");
                    geom = Hid(H5Gopen2(prop, ".geom", H5P_DEFAULT));
                    if (!geom.valid()) badHdf5("cannot open " + childPath + "/.prop/.geom");
                    return true;
                }
            }
            if (findCurves(obj, childPath, depth + 1, budget)) return true;
        }
        return false;
    }

    void open(const std::filesystem::path& path) {
        std::error_code ec;
        if (!std::filesystem::exists(path, ec))
            throw IoError(file + ": cannot open: no such file");
        if (std::filesystem::is_directory(path, ec))
            throw IoError(file + ": cannot open: it is a directory");
        fileBytes = uint64_t(std::filesystem::file_size(path, ec));
        char magic[8] = {0};
        {
            std::ifstream in(path, std::ios::binary);
            if (!in) throw IoError(file + ": cannot open for reading");
            in.read(magic, sizeof magic);
            if (in.gcount() < 8) bad("too short to be an Alembic archive (" +
                                     std::to_string(in.gcount()) + " bytes)");
        }
        if (std::memcmp(magic, "Ogawa", 5) == 0)
            bad("an Alembic Ogawa archive; only the HDF5 back end of Alembic is supported "
                "(convert it with abcconvert -toHDF)");
        if (H5Fis_hdf5(file.c_str()) <= 0) {
            H5Eclear2(H5E_DEFAULT);
            bad("not an HDF5 file (no HDF5 signature), so not an Alembic-HDF5 archive");
        }
        fileId = Hid(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
        if (!fileId.valid()) badHdf5("HDF5 cannot open it (truncated or damaged?)");

        if (!hasAttr(fileId, "abc_version"))
            bad("not an Alembic archive (no abc_version attribute on /)");
        auto version = readNumbers<int32_t>(fileId, "abc_version", H5T_NATIVE_INT32, "/", false);
        if (version.size() != 1 || version[0] != -8)
            bad("unsupported Alembic HDF5 file version " +
                (version.empty() ? std::string("(none)") : std::to_string(version[0])) +
                " (only -8 is known)");
        if (hasAttr(fileId, "abc_max_samples"))
            info.maxSamples =
                readNumbers<int64_t>(fileId, "abc_max_samples", H5T_NATIVE_INT64, "/", false);
        while (hasAttr(fileId, std::to_string(info.timeSamplings + 1) + ".time"))
            ++info.timeSamplings;

        if (!hasLink(fileId, "ABC")) bad("no /ABC group (not an Alembic archive)");
        Hid top(H5Gopen2(fileId, "ABC", H5P_DEFAULT));
        if (!top.valid()) badHdf5("/ABC is not a group");
        if (auto meta = readString(top, ".prop.meta", "/ABC")) {
            auto kv = parseMeta(*meta);
            info.application = kv["_ai_Application"];
            info.description = kv["_ai_Description"];
        }
        int budget = 100000;
        if (!findCurves(top, "", 0, budget)) bad("no curves object (AbcGeom_Curve_v2) in the archive");

        pInfo = readInfo("P", 2, Pod::F32, 3);
        nvInfo = readInfo("nVertices", 2, Pod::I32, 1);
        basisInfo = readInfo("curveBasisAndType", 1, Pod::U8, 4);
        boundsInfo = readInfo(".selfBnds", 1, Pod::F64, 6);
        if (nvInfo.firstChanged != 0)
            bad(info.curvesPath + ": nVertices changes over time (varying topology is not "
                                  "supported)");
        if (hasAttr(geom, "width.info")) {
            auto words = readNumbers<uint32_t>(geom, "width.info", H5T_NATIVE_UINT32, "", false);
            // An indexed width is a compound (.vals + .indices); it is left out here.
            if (!(words.size() == 1 && words[0] == 0)) {
                widthInfo = readInfo("width", 2, Pod::F32, 1);
                info.hasWidths = true;
                auto meta = readString(geom, "width.meta", info.curvesPath);
                info.widthScope = meta ? parseMeta(*meta)["geoScope"] : std::string();
                if (info.widthScope.empty()) info.widthScope = "con";
            }
        }
        if (hasAttr(geom, ".velocities.info")) {
            velInfo = readInfo(".velocities", 2, Pod::F32, 3);
            info.hasVelocities = true;
        }

        info.frames = int(pInfo.numSamples);
        const uint32_t ts = pInfo.timeSampling;
        if (ts == 0) {
            info.fps = 1.0;
            info.timePerSample = 1.0;
            info.startTime = 0.0;
        } else {
            const std::string t = std::to_string(ts);
            if (!hasAttr(fileId, t + ".time"))
                bad("P uses time sampling " + t + ", which the file does not define");
            if (hasAttr(fileId, t + ".tspc"))
                bad("time sampling " + t + " is cyclic or acyclic; only uniform sampling is "
                    "supported");
            double tpc = 1.0;
            if (hasAttr(fileId, t + ".ttpc")) {
                auto v = readNumbers<double>(fileId, t + ".ttpc", H5T_NATIVE_DOUBLE, "/", true);
                if (v.size() != 1) bad("/@" + t + ".ttpc must hold one value");
                tpc = v[0];
            }
            auto times = readNumbers<double>(fileId, t + ".time", H5T_NATIVE_DOUBLE, "/", true);
            if (times.empty()) bad("/@" + t + ".time is empty");
            if (!(std::isfinite(tpc) && tpc > 0)) bad("/@" + t + ".ttpc is not > 0");
            info.fps = 1.0 / tpc;
            info.timePerSample = tpc;
            info.startTime = times[0];
        }
        info.firstFrame = int(std::lround(info.startTime * info.fps));

        const size_t curves = arrayElements("nVertices", nvInfo, 0);
        info.nVertices.resize(curves);
        readArray("nVertices", nvInfo, 0, curves, H5T_NATIVE_INT32, H5T_INTEGER,
                  info.nVertices.data());
        uint64_t total = 0;
        for (size_t s = 0; s < curves; ++s) {
            if (info.nVertices[s] < 0)
                bad("nVertices[" + std::to_string(s) + "] = " +
                    std::to_string(info.nVertices[s]) + " is negative");
            total += uint64_t(info.nVertices[s]);
        }
        if (total > 0xffffffffull) bad("more than 2^32-1 points");
        if (total * 12 > fileBytes)
            bad("nVertices adds up to " + std::to_string(total) + " points, more than the " +
                std::to_string(fileBytes) + "-byte file can hold");
        points = size_t(total);
        auto basis = readScalar<uint8_t>("curveBasisAndType", basisInfo, 0, H5T_NATIVE_UINT8);
        if (basis.size() != 4) bad("curveBasisAndType.smp0 must hold 4 bytes");
        info.curveType = basis[0];
        info.wrap = basis[1];
        info.basis = basis[2];
    }
};

CurveCacheReader::CurveCacheReader(const std::filesystem::path& path)
    : mImpl(std::make_unique<Impl>()) {
    QuietHdf5 quiet;
    mImpl->file = path.string();
    mImpl->open(path);
}

CurveCacheReader::~CurveCacheReader() {
    if (!mImpl) return;
    QuietHdf5 quiet;
    mImpl->geom.reset();
    mImpl->fileId.reset();
}

const CurveCacheInfo& CurveCacheReader::info() const { return mImpl->info; }

double CurveCacheReader::sampleTime(int sample) const {
    return mImpl->info.startTime + double(sample) / mImpl->info.fps;
}

void CurveCacheReader::readPositions(int sample, std::vector<Vec3f>& out) const {
    QuietHdf5 quiet;
    const Impl& m = *mImpl;
    m.checkSample(sample);
    out.resize(m.points);
    m.readArray("P", m.pInfo, m.resolve(m.pInfo, sample), m.points, H5T_NATIVE_FLOAT,
                H5T_FLOAT, out.data());
}

void CurveCacheReader::readVelocities(int sample, std::vector<Vec3f>& out) const {
    QuietHdf5 quiet;
    const Impl& m = *mImpl;
    m.checkSample(sample);
    out.assign(m.points, Vec3f());
    if (!m.info.hasVelocities) return;
    m.readArray(".velocities", m.velInfo, m.resolve(m.velInfo, sample), m.points,
                H5T_NATIVE_FLOAT, H5T_FLOAT, out.data());
}

std::vector<float> CurveCacheReader::widths() const {
    QuietHdf5 quiet;
    const Impl& m = *mImpl;
    if (!m.info.hasWidths) return {};
    const size_t n = m.arrayElements("width", m.widthInfo, 0);
    std::vector<float> out(n);
    m.readArray("width", m.widthInfo, 0, n, H5T_NATIVE_FLOAT, H5T_FLOAT, out.data());
    return out;
}

Box3d CurveCacheReader::bounds(int sample) const {
    QuietHdf5 quiet;
    const Impl& m = *mImpl;
    m.checkSample(sample);
    auto v = m.readScalar<double>(".selfBnds", m.boundsInfo, m.resolve(m.boundsInfo, sample),
                                  H5T_NATIVE_DOUBLE);
    if (v.size() != 6) m.bad(".selfBnds sample " + std::to_string(sample) + " is not 6 doubles");
    Box3d b;
    b.min = Vec3d(v[0], v[1], v[2]);
    b.max = Vec3d(v[3], v[4], v[5]);
    return b;
}

StrandSet CurveCacheReader::frame(int sample) const {
    const Impl& m = *mImpl;
    StrandSet s;
    s.offsets.resize(m.info.nVertices.size() + 1);
    s.offsets[0] = 0;
    for (size_t c = 0; c < m.info.nVertices.size(); ++c)
        s.offsets[c + 1] = s.offsets[c] + uint32_t(m.info.nVertices[c]);
    readPositions(sample, s.positions);
    std::vector<float> w = widths();
    if (w.size() == m.points) {
        s.widths = std::move(w);
    } else if (w.size() == 1) {
        s.widths.assign(m.points, w[0]);
    } else if (w.size() == m.info.nVertices.size() && !w.empty()) {
        s.widths.resize(m.points);
        for (size_t c = 0; c < w.size(); ++c)
            std::fill(s.widths.begin() + s.offsets[c], s.widths.begin() + s.offsets[c + 1], w[c]);
    } else if (!w.empty()) {
        m.bad("width holds " + std::to_string(w.size()) + " values for " +
              std::to_string(m.points) + " points and " +
              std::to_string(m.info.nVertices.size()) + " curves");
    }
    return s;
}

}  // namespace hairsr
