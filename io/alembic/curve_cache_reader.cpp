// SPDX-License-Identifier: GPL-3.0-or-later
// CurveCacheReader: reads the first AbcGeom Curves object of an Alembic-HDF5 archive
// (AbcCoreHDF5 layout, file version -8) with plain libhdf5; Ogawa archives go to
// ogawa_curves.cpp.
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <optional>

#include "core/base/error.h"
#include "core/base/input_file.h"
#include "io/alembic/abc_archive.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/curve_cache_common.h"
#include "io/alembic/hdf5_util.h"
#include "io/alembic/ogawa_curves.h"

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
    uint64_t fileBytes = 0;
    // The last .selfBnds sample read: the samples after a property's last change all repeat
    // it, so `hairsr info` over a long static tail reads HDF5 once, not once per frame.
    mutable uint32_t boundsIndex = UINT32_MAX;
    mutable Box3d boundsValue;  // no sample can hold more bytes than the file: bounds allocations

    [[noreturn]] void bad(const std::string& what) const {
        throw FormatError(file + ": " + what);
    }
    [[noreturn]] void badHdf5(const std::string& what) const {
        throw FormatError(file + ": " + what + ": " + abc::hdf5ErrorText());
    }

    // Every HDF5 failure ends the read: after a failed operation on a damaged file HDF5's
    // cached state of that object may be broken (HDF5 1.10 frees garbage when a failed link
    // iteration is retried on the same group), so nothing is retried and no error is taken
    // for "absent".
    bool hasAttr(hid_t loc, const std::string& name) const {
        const htri_t r = H5Aexists(loc, name.c_str());
        if (r < 0) badHdf5("cannot look up attribute " + name + " (damaged file?)");
        return r > 0;
    }
    bool hasLink(hid_t loc, const std::string& name) const {
        // H5Lexists fails (rather than saying no) when an intermediate group of a path is
        // missing: check each component.
        size_t start = 0;
        while (true) {
            const size_t slash = name.find('/', start);
            const std::string part = name.substr(0, slash);
            const htri_t r = H5Lexists(loc, part.c_str(), H5P_DEFAULT);
            if (r < 0) badHdf5("cannot look up " + part + " (damaged file?)");
            if (r == 0) return false;
            if (slash == std::string::npos) return true;
            start = slash + 1;
        }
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

    /// A compound property group other than `.geom` (`.arbGeomParams`, `.userProperties`)
    /// and its path for messages; the property functions below default to `.geom`.
    struct Loc {
        hid_t id = -1;
        std::string path;
    };
    hid_t locId(const Loc* at) const { return at ? at->id : geom.get(); }
    std::string locPath(const Loc* at) const {
        return at ? at->path : info.curvesPath + "/.prop/.geom";
    }

    PropertyInfo readInfo(const std::string& name, int kind, Pod pod, int extent,
                          const Loc* at = nullptr) const {
        const hid_t g = locId(at);
        const std::string where = locPath(at);
        auto words = readNumbers<uint32_t>(g, name + ".info", H5T_NATIVE_UINT32, where, false);
        const bool hasSmp0 = kind == 1 ? hasAttr(g, name + ".smp0")
                                       : hasLink(g, name + ".smp0");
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
                   size_t elements, hid_t memType, H5T_class_t cls, void* out,
                   const Loc* at = nullptr) const {
        const hid_t g = locId(at);
        const std::string rel =
            index == 0 ? name + ".smp0" : name + ".smpi/" + abc::sampleName(index);
        const std::string path = locPath(at) + "/" + rel;
        if (index > 0 && !hasLink(g, name + ".smpi")) bad("missing " + name + ".smpi group");
        if (!hasLink(g, rel)) bad("missing sample dataset " + path);
        Hid ds(H5Dopen2(g, rel.c_str(), H5P_DEFAULT));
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
    size_t arrayElements(const std::string& name, const PropertyInfo& pi, uint32_t index,
                         const Loc* at = nullptr) const {
        const hid_t g = locId(at);
        const std::string rel =
            index == 0 ? name + ".smp0" : name + ".smpi/" + abc::sampleName(index);
        if (!hasLink(g, rel)) bad("missing sample dataset " + locPath(at) + "/" + rel);
        Hid ds(H5Dopen2(g, rel.c_str(), H5P_DEFAULT));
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
                              hid_t memType, const Loc* at = nullptr) const {
        const hid_t loc = locId(at);
        const std::string where = locPath(at);
        if (index == 0) return readNumbers<T>(loc, name + ".smp0", memType, where, true);
        const std::string g = name + ".smpi";
        if (!hasLink(loc, g)) bad("missing " + where + "/" + g + " group");
        Hid grp(H5Gopen2(loc, g.c_str(), H5P_DEFAULT));
        if (!grp.valid()) badHdf5("cannot open group " + where + "/" + g);
        const std::string s = abc::sampleName(index);
        if (!hasAttr(grp, s)) bad("missing sample " + where + "/" + g + "@" + s);
        return readNumbers<T>(grp, s, memType, where + "/" + g, true);
    }

    /// Children of an object group in creation order (name order when untracked), skipping
    /// `.prop`. The link count is checked first: no object of a curve cache has more than
    /// kMaxChildren children.
    std::vector<std::string> children(hid_t group, const std::string& where) const {
        constexpr hsize_t kMaxChildren = 1u << 16;
        H5G_info_t gi;
        if (H5Gget_info(group, &gi) < 0) badHdf5("cannot read the group of object " + where);
        if (gi.nlinks > kMaxChildren)
            bad("object " + where + " claims " + std::to_string(gi.nlinks) +
                " children (damaged file?)");
        // The callback runs inside HDF5's C code: no C++ exception may leave it. It stores
        // what went wrong and stops the iteration; the error is rethrown here afterwards.
        struct Listing {
            std::vector<std::string> names;
            std::exception_ptr error;
            hsize_t limit;
        } list{{}, nullptr, gi.nlinks};
        auto cb = [](hid_t, const char* name, const H5L_info_t*, void* data) noexcept -> herr_t {
            auto* l = static_cast<Listing*>(data);
            try {
                if (!name || l->names.size() >= l->limit) return 1;  // stop: more than it said
                l->names.emplace_back(name);
                return 0;
            } catch (...) {
                l->error = std::current_exception();
                return -1;
            }
        };
        // HDF5 1.10 builds a table of nlinks entries for an iteration over a group's compact
        // link storage, and when one link message fails to decode it frees the entries it
        // never filled: a crash on a damaged file. A lookup of a name that does not exist
        // decodes every link message without such a table and fails cleanly instead; after it
        // the iteration only reads messages already decoded.
        if (H5Lexists(group, " hairsr: no such link ", H5P_DEFAULT) < 0)
            badHdf5("cannot read the links of object " + where + " (damaged file?)");
        // One iteration only (see hasAttr): in creation order when the group tracks it, else
        // in name order.
        unsigned order = 0;
        {
            Hid gcpl(H5Gget_create_plist(group));
            if (!gcpl.valid() || H5Pget_link_creation_order(gcpl, &order) < 0)
                badHdf5("cannot read the creation properties of object " + where);
        }
        const H5_index_t index =
            (order & H5P_CRT_ORDER_TRACKED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
        const herr_t st = H5Literate(group, index, H5_ITER_INC, nullptr, cb, &list);
        if (list.error) std::rethrow_exception(list.error);
        if (st < 0) badHdf5("cannot list the children of object " + where + " (damaged file?)");
        std::vector<std::string> out;
        for (auto& n : list.names)
            if (n != ".prop") out.push_back(n);
        return out;
    }

    /// Checks that the samples `pi` says are stored (indices firstChanged..lastChanged in
    /// `<name>.smpi`: datasets or hard links for an array, attributes for a scalar) can exist:
    /// the group must hold at least that many. A `.info` that claims more is a damaged file,
    /// and must not make a reader loop over billions of samples.
    void checkStoredSamples(const std::string& name, const PropertyInfo& pi, bool array) const {
        const std::string where = info.curvesPath + "/.prop/.geom/" + name;
        // Samples after the last stored one repeat it, so a count is not bounded by the file
        // size; it is bounded here (ten million samples: 115 hours at 24 fps) so that reading
        // every sample of a cache ends in reasonable time.
        constexpr uint32_t kMaxSamples = 10000000;
        if (pi.numSamples > kMaxSamples)
            bad("property " + where + " claims " + std::to_string(pi.numSamples) +
                " samples (more than the 10,000,000 a cache may hold; damaged file?)");
        if (pi.lastChanged == 0) return;  // only .smp0 is stored
        const uint64_t stored = uint64_t(pi.lastChanged) - pi.firstChanged + 1;
        const std::string g = name + ".smpi";
        if (!hasLink(geom, g))
            bad("property " + where + " claims samples up to " + std::to_string(pi.lastChanged) +
                " but has no " + g + " group");
        Hid grp(H5Gopen2(geom, g.c_str(), H5P_DEFAULT));
        if (!grp.valid()) badHdf5("cannot open group " + where + ".smpi");
        uint64_t have = 0;
        if (array) {
            H5G_info_t gi;
            if (H5Gget_info(grp, &gi) < 0) badHdf5("cannot read group " + where + ".smpi");
            have = gi.nlinks;
        } else {
            H5O_info_t oi;
            if (H5Oget_info2(grp, &oi, H5O_INFO_NUM_ATTRS) < 0)
                badHdf5("cannot read group " + where + ".smpi");
            have = uint64_t(oi.num_attrs);
        }
        if (have < stored)
            bad("property " + where + " claims " + std::to_string(stored) +
                " stored samples (" + std::to_string(pi.firstChanged) + " to " +
                std::to_string(pi.lastChanged) + ") but " + g + " holds " +
                std::to_string(have));
    }

    bool findCurves(hid_t group, const std::string& path, int depth, int& budget) {
        if (depth > 64 || --budget < 0) return false;
        for (const std::string& name : children(group, "/ABC" + (path.empty() ? "" : path))) {
            Hid obj(H5Oopen(group, name.c_str(), H5P_DEFAULT));
            if (!obj.valid()) badHdf5("cannot open object /ABC" + path + "/" + name);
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
        char magic[8] = {0};
        {
            // A regular, readable file: HDF5 would block on a FIFO and give no reason for a
            // symlink loop or a missing read permission.
            std::FILE* fp = openInputFile(path, "", &fileBytes);
            const size_t got = std::fread(magic, 1, sizeof magic, fp);
            std::fclose(fp);
            if (got < 8) bad("too short to be an Alembic archive (" + std::to_string(got) +
                             " bytes)");
        }
        const htri_t isHdf5 = H5Fis_hdf5(file.c_str());
        if (isHdf5 < 0) badHdf5("HDF5 cannot read its superblock (truncated or damaged?)");
        if (isHdf5 == 0)
            bad("not an Alembic archive: neither the HDF5 signature nor the Ogawa magic");
        // Through the module's safe read-only driver (hdf5_util.h): a damaged address must
        // give an error, not a read from a wild offset.
        Hid fapl(abc::safeReadFapl());
        if (!fapl.valid()) badHdf5("cannot set up HDF5 file access");
        fileId = Hid(H5Fopen(file.c_str(), H5F_ACC_RDONLY, fapl));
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
        while (info.timeSamplings < 1 << 16 &&
               hasAttr(fileId, std::to_string(info.timeSamplings + 1) + ".time"))
            ++info.timeSamplings;

        if (!hasLink(fileId, "ABC")) bad("no /ABC group (not an Alembic archive)");
        Hid top(H5Gopen2(fileId, "ABC", H5P_DEFAULT));
        if (!top.valid()) badHdf5("/ABC is not a group");
        if (auto meta = readString(top, ".prop.meta", "/ABC")) {
            auto kv = parseMeta(*meta);
            info.application = kv["_ai_Application"];
            info.description = kv["_ai_Description"];
            info.alembicVersion = kv["_ai_AlembicVersion"];
            info.metresPerUnit = abc::parseMetresPerUnit(kv[abc::kUnitsMetaKey]);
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
        readExtras();

        checkStoredSamples("P", pInfo, true);
        checkStoredSamples(".selfBnds", boundsInfo, false);
        if (info.hasWidths) checkStoredSamples("width", widthInfo, true);
        if (info.hasVelocities) checkStoredSamples(".velocities", velInfo, true);
        // Every sample of the schema has its bounds (Alembic and CurveCacheWriter write both).
        if (boundsInfo.numSamples != pInfo.numSamples)
            bad(info.curvesPath + ": P has " + std::to_string(pInfo.numSamples) +
                " samples but .selfBnds has " + std::to_string(boundsInfo.numSamples));
        if (pInfo.timeSampling < info.maxSamples.size() &&
            int64_t(pInfo.numSamples) > info.maxSamples[pInfo.timeSampling])
            bad(info.curvesPath + ": P claims " + std::to_string(pInfo.numSamples) +
                " samples, more than abc_max_samples (" +
                std::to_string(info.maxSamples[pInfo.timeSampling]) + ") of its time sampling " +
                std::to_string(pInfo.timeSampling));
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
        abc::checkLinearCurves(file, info.curvesPath, basis[0], basis[1], basis[2]);
    }

    // hairsr's conventions beyond the core schema (docs/formats.md): `uv`, the
    // .arbGeomParams and the .userProperties of the curves.
    PropertyInfo uvInfo;
    Hid arb;                      // .geom/.arbGeomParams, when present
    std::vector<PropertyInfo> arbInfo;  // [info.attributes]

    /// True when `name` in `loc` is a compound property (`.info` = [0]) with its group.
    bool isCompound(hid_t loc, const std::string& name, const std::string& where) const {
        if (!hasAttr(loc, name + ".info")) return false;
        auto w = readNumbers<uint32_t>(loc, name + ".info", H5T_NATIVE_UINT32, where, false);
        return w.size() == 1 && w[0] == 0 && hasLink(loc, name);
    }

    void readExtras() {
        const std::string geomPath = info.curvesPath + "/.prop/.geom";
        if (hasAttr(geom, "uv.info") && !isCompound(geom, "uv", geomPath)) {
            uvInfo = readInfo("uv", 2, Pod::F32, 2);
            auto meta = readString(geom, "uv.meta", geomPath);
            info.uvScope = abc::geoScopeOf(meta ? *meta : std::string());
        }
        if (isCompound(geom, ".userProperties", geomPath)) {
            Hid up(H5Gopen2(geom, ".userProperties", H5P_DEFAULT));
            if (!up.valid()) badHdf5("cannot open " + geomPath + "/.userProperties");
            const std::string name = abc::kUnitsUserProperty;
            const Loc at{up.get(), geomPath + "/.userProperties"};
            if (hasAttr(up, name + ".info") && hasAttr(up, name + ".smp0")) {
                auto words = readNumbers<uint32_t>(up, name + ".info", H5T_NATIVE_UINT32,
                                                   at.path, false);
                PropertyInfo pi;
                if (abc::decodeInfo(words.data(), words.size(), true, pi) && pi.kind == 1 &&
                    pi.extent == 1 && (pi.pod == Pod::F64 || pi.pod == Pod::F32)) {
                    auto v = readScalar<double>(name, pi, 0, H5T_NATIVE_DOUBLE, &at);
                    if (v.size() == 1 && std::isfinite(v[0]) && v[0] > 0) info.metresPerUnit = v[0];
                }
            }
        }
        if (isCompound(geom, ".arbGeomParams", geomPath)) {
            arb = Hid(H5Gopen2(geom, ".arbGeomParams", H5P_DEFAULT));
            if (!arb.valid()) badHdf5("cannot open " + geomPath + "/.arbGeomParams");
            const std::string where = geomPath + "/.arbGeomParams";
            std::vector<std::string> names;
            auto cb = [](hid_t, const char* n, const H5A_info_t*, void* data) -> herr_t {
                const std::string a(n);
                if (a.size() > 5 && a.compare(a.size() - 5, 5, ".info") == 0)
                    static_cast<std::vector<std::string>*>(data)->push_back(a.substr(0, a.size() - 5));
                return 0;
            };
            hsize_t idx = 0;
            if (H5Aiterate2(arb, H5_INDEX_NAME, H5_ITER_INC, &idx, cb, &names) < 0)
                badHdf5("cannot list the attributes of " + where);
            if (names.size() > 10000) bad(where + " holds more than 10000 parameters");
            for (const std::string& n : names) {
                CurveAttributeInfo a;
                a.name = n;
                auto meta = readString(arb, n + ".meta", where);
                a.scope = abc::geoScopeOf(meta ? *meta : std::string());
                PropertyInfo pi;
                auto words = readNumbers<uint32_t>(arb, n + ".info", H5T_NATIVE_UINT32, where, false);
                const bool hasSmp0 = hasLink(arb, n + ".smp0");
                if (words.size() == 1 && words[0] == 0) {
                    a.indexed = true;  // .vals + .indices: listed, not read
                } else if (!abc::decodeInfo(words.data(), words.size(), hasSmp0, pi) ||
                           pi.kind != 2) {
                    bad("parameter " + where + "/" + n + " has a malformed .info (or is not an "
                        "array property)");
                } else {
                    a.pod = podName(pi.pod);
                    a.extent = pi.extent;
                }
                info.attributes.push_back(std::move(a));
                arbInfo.push_back(pi);
            }
        }
    }

    CurveAttribute attribute(const std::string& name) const {
        for (size_t i = 0; i < info.attributes.size(); ++i) {
            const CurveAttributeInfo& a = info.attributes[i];
            if (a.name != name) continue;
            const std::string path = info.curvesPath + "/.prop/.geom/.arbGeomParams/" + name;
            if (a.indexed) bad("attribute " + path + " is indexed (.vals + .indices): not read");
            const PropertyInfo& pi = arbInfo[i];
            if (pi.pod != Pod::I32 && pi.pod != Pod::F32)
                bad("attribute " + path + " holds " + podName(pi.pod) +
                    "; hairsr reads int32 and float32 attributes");
            if (pi.extent > 4)
                bad("attribute " + path + " has extent " + std::to_string(pi.extent) +
                    " (at most 4)");
            if (pi.numSamples == 0 || !hasLink(arb, name + ".smp0"))
                bad("attribute " + path + " has no samples");
            const Loc at{arb.get(), info.curvesPath + "/.prop/.geom/.arbGeomParams"};
            const size_t n = arrayElements(name, pi, 0, &at);
            const size_t expected = a.scope == "uni"   ? info.nVertices.size()
                                    : a.scope == "con" ? 1
                                    : (a.scope == "vtx" || a.scope == "var") ? points
                                                                             : size_t(-1);
            if (n != expected)
                bad("attribute " + path + " (scope " + a.scope + ") holds " +
                    std::to_string(n) + " elements for " +
                    std::to_string(info.nVertices.size()) + " curves and " +
                    std::to_string(points) + " points");
            CurveAttribute out;
            out.name = name;
            out.scope = a.scope;
            out.extent = pi.extent;
            out.isInt = pi.pod == Pod::I32;
            if (out.isInt) {
                out.ints.resize(n * size_t(pi.extent));
                readArray(name, pi, 0, n, H5T_NATIVE_INT32, H5T_INTEGER, out.ints.data(), &at);
            } else {
                out.floats.resize(n * size_t(pi.extent));
                readArray(name, pi, 0, n, H5T_NATIVE_FLOAT, H5T_FLOAT, out.floats.data(), &at);
            }
            return out;
        }
        throw ValueError(file + ": curves " + info.curvesPath + " have no attribute '" + name +
                         "' in .arbGeomParams");
    }

    std::vector<Vec2f> rootUVs() const {
        if (info.uvScope.empty()) return {};
        const size_t n = arrayElements("uv", uvInfo, 0);
        std::vector<Vec2f> v(n);
        readArray("uv", uvInfo, 0, n, H5T_NATIVE_FLOAT, H5T_FLOAT, v.data());
        return abc::rootUVsFromScope(info, info.uvScope, v);
    }
};

namespace {
/// True when `path` is a regular file that starts with the Ogawa magic.
bool startsWithOgawa(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return false;
    std::ifstream in(path, std::ios::binary);
    char magic[5] = {};
    in.read(magic, sizeof magic);
    return abc::ogawa::hasOgawaMagic(magic, size_t(in.gcount()));
}
}  // namespace

CurveCacheReader::CurveCacheReader() = default;

CurveCacheReader::CurveCacheReader(const std::filesystem::path& path) {
    checkInputFile(path);  // missing, a FIFO, a device, a directory: one clear line, no blocking open
    if (startsWithOgawa(path)) {
        mOgawa = std::make_unique<OgawaCurves>(std::make_shared<const abc::ogawa::Reader>(path));
        return;
    }
    mImpl = std::make_unique<Impl>();
    QuietHdf5 quiet;
    mImpl->file = path.string();
    try {
        mImpl->open(path);
    } catch (...) {
        // Close the file's ids now, while HDF5's error printing is still off.
        mImpl->geom.reset();
        mImpl->fileId.reset();
        H5Eclear2(H5E_DEFAULT);
        throw;
    }
}

std::unique_ptr<CurveCacheReader> CurveCacheReader::fromOgawaBytes(const std::string& name,
                                                                   std::vector<uint8_t> bytes) {
    std::unique_ptr<CurveCacheReader> r(new CurveCacheReader());
    r->mOgawa = std::make_unique<OgawaCurves>(
        std::make_shared<const abc::ogawa::Reader>(name, std::move(bytes)));
    return r;
}

CurveCacheReader::~CurveCacheReader() {
    if (!mImpl) return;
    QuietHdf5 quiet;
    mImpl->arb.reset();
    mImpl->geom.reset();
    mImpl->fileId.reset();
}

std::string CurveCacheReader::fileName() const { return mOgawa ? mOgawa->fileName() : mImpl->file; }

const CurveCacheInfo& CurveCacheReader::info() const {
    return mOgawa ? mOgawa->info() : mImpl->info;
}

double CurveCacheReader::sampleTime(int sample) const {
    return info().startTime + double(sample) / info().fps;
}

void CurveCacheReader::readPositions(int sample, std::vector<Vec3f>& out) const {
    if (mOgawa) return mOgawa->readPositions(sample, out);
    QuietHdf5 quiet;
    const Impl& m = *mImpl;
    m.checkSample(sample);
    out.resize(m.points);
    m.readArray("P", m.pInfo, m.resolve(m.pInfo, sample), m.points, H5T_NATIVE_FLOAT,
                H5T_FLOAT, out.data());
}

void CurveCacheReader::readVelocities(int sample, std::vector<Vec3f>& out) const {
    if (mOgawa) return mOgawa->readVelocities(sample, out);
    QuietHdf5 quiet;
    const Impl& m = *mImpl;
    m.checkSample(sample);
    out.assign(m.points, Vec3f());
    if (!m.info.hasVelocities) return;
    m.readArray(".velocities", m.velInfo, m.resolve(m.velInfo, sample), m.points,
                H5T_NATIVE_FLOAT, H5T_FLOAT, out.data());
}

std::vector<float> CurveCacheReader::widths() const {
    if (mOgawa) return mOgawa->widths();
    QuietHdf5 quiet;
    const Impl& m = *mImpl;
    if (!m.info.hasWidths) return {};
    const size_t n = m.arrayElements("width", m.widthInfo, 0);
    std::vector<float> out(n);
    m.readArray("width", m.widthInfo, 0, n, H5T_NATIVE_FLOAT, H5T_FLOAT, out.data());
    return out;
}

Box3d CurveCacheReader::bounds(int sample) const {
    if (mOgawa) return mOgawa->bounds(sample);
    const Impl& m = *mImpl;
    m.checkSample(sample);
    const uint32_t index = m.resolve(m.boundsInfo, sample);
    if (index == m.boundsIndex) return m.boundsValue;
    QuietHdf5 quiet;
    auto v = m.readScalar<double>(".selfBnds", m.boundsInfo, index, H5T_NATIVE_DOUBLE);
    if (v.size() != 6) m.bad(".selfBnds sample " + std::to_string(sample) + " is not 6 doubles");
    Box3d b;
    b.min = Vec3d(v[0], v[1], v[2]);
    b.max = Vec3d(v[3], v[4], v[5]);
    m.boundsIndex = index;
    m.boundsValue = b;
    return b;
}

std::vector<Vec2f> CurveCacheReader::rootUVs() const {
    if (mOgawa) return mOgawa->rootUVs();
    QuietHdf5 quiet;
    return mImpl->rootUVs();
}

CurveAttribute CurveCacheReader::attribute(const std::string& name) const {
    if (mOgawa) return mOgawa->attribute(name);
    QuietHdf5 quiet;
    return mImpl->attribute(name);
}

namespace {
std::vector<int32_t> uniformInts(const CurveCacheReader& r, const char* name) {
    const CurveAttributeInfo* a = r.info().attribute(name);
    if (!a || a->indexed || a->scope != "uni" || a->pod != "int32" || a->extent != 1) return {};
    return r.attribute(name).ints;
}
}  // namespace

std::vector<int32_t> CurveCacheReader::strandIds() const { return uniformInts(*this, abc::kStrandIdName); }
std::vector<int32_t> CurveCacheReader::guideIds() const { return uniformInts(*this, abc::kGuideIdName); }

StrandSet CurveCacheReader::frame(int sample) const {
    std::vector<Vec3f> p;
    readPositions(sample, p);
    return abc::assembleFrame(mOgawa ? mOgawa->fileName() : mImpl->file, info(), std::move(p),
                              widths(), rootUVs(), guideIds());
}

}  // namespace hairsr
