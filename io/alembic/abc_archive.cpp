// SPDX-License-Identifier: GPL-3.0-or-later
// Generic Alembic-HDF5 archive writer (layout: AbcCoreHDF5 file version -8, see the layout
// doc). The only translation unit of the writer that includes hdf5.h.
#include "io/alembic/abc_archive.h"

#include <array>
#include <cstring>
#include <map>
#include <vector>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/hdf5_util.h"

namespace hairsr::abc {

size_t podBytes(Pod pod) {
    switch (pod) {
    case Pod::Bool: case Pod::U8: case Pod::I8: return 1;
    case Pod::U16: case Pod::I16: case Pod::F16: return 2;
    case Pod::U32: case Pod::I32: case Pod::F32: return 4;
    case Pod::U64: case Pod::I64: case Pod::F64: return 8;
    }
    return 0;
}

std::string sampleName(uint32_t index) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%04u", index);
    return buf;
}

bool decodeInfo(const uint32_t* w, size_t count, bool hasSmp0, PropertyInfo& out) {
    out = PropertyInfo{};
    if (count < 1 || count > 5) return false;
    const uint32_t w0 = w[0];
    if (w0 == 0 && count == 1) {
        out.kind = 0;
        return true;
    }
    const uint32_t type = w0 & 0x3;
    out.kind = type == 1 ? 1 : 2;
    if (type == 0) return false;
    out.scalarLike = type == 3;
    const uint32_t pod = (w0 & 0x3c) >> 2;
    if (pod > uint32_t(Pod::F64)) return false;  // strings and wide strings are not handled
    out.pod = Pod(pod);
    out.extent = int((w0 & 0xff00) >> 8);
    if (out.extent == 0) return false;
    const bool hasTs = (w0 & 0x40) != 0;
    const bool noRepeats = (w0 & 0x80) != 0;
    size_t words = count - 1;  // after word 0
    if (hasTs) {
        if (words < 1) return false;
        out.timeSampling = w[count - 1];
        --words;
    }
    if (words == 0) {
        out.numSamples = hasSmp0 ? 1 : 0;
    } else if (words == 1) {
        out.numSamples = w[1];
    } else if (words == 3) {
        out.numSamples = w[1];
        out.firstChanged = w[2];
        out.lastChanged = w[3];
    } else {
        return false;
    }
    if (words <= 1) {
        if (noRepeats && out.numSamples > 0) {
            out.firstChanged = 1;
            out.lastChanged = out.numSamples - 1;
        } else {
            out.firstChanged = out.lastChanged = 0;
        }
    }
    if (out.numSamples > 0 &&
        (out.lastChanged >= out.numSamples || out.firstChanged > out.lastChanged))
        return false;
    return true;
}

namespace {
constexpr unsigned kOrderFlags = H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED;

struct Object {
    Hid group;
    std::string path;
    int props = -1;  // index of its `.prop` compound
};

struct Compound {
    int object = -1;   // the object whose `.prop` this is, or -1
    int parent = -1;   // parent compound for nested compounds
    std::string name;  // group name inside the parent group
    std::string path;
    Hid group;         // created lazily
};

struct Property {
    bool array = false;
    Pod pod = Pod::U8;
    int extent = 1;
    uint32_t ts = 0;
    int compound = -1;
    std::string name;
    uint32_t n = 0, first = 0, last = 0;
    bool scalarLike = true;
    // the previous sample: array -> its key and a path of its dataset; scalar -> its bytes
    uint64_t prevKey[2] = {0, 0};
    uint64_t prevBytes = 0;
    std::string prevPath;
    std::vector<uint8_t> prevScalar;
    Hid smpi;
};
}  // namespace

struct ArchiveWriter::Impl {
    std::string fileName;
    Hid file;
    Hid gcpl;
    Hid podTypes[12];
    std::vector<Object> objects;
    std::vector<Compound> compounds;
    std::vector<Property> props;
    std::vector<double> timeSamplings;  // time per sample of each stored sampling (1, 2, ...)
    std::map<std::array<uint64_t, 4>, std::string> dedup;  // (bytes, pod, h1, h2) -> path
    size_t datasets = 0, links = 0;
    bool closed = false;

    [[noreturn]] void fail(const std::string& what) const {
        throw IoError(fileName + ": HDF5 failed to " + what + ": " + hdf5ErrorText());
    }
    hid_t check(hid_t id, const std::string& what) const {
        if (id < 0) fail(what);
        return id;
    }
    void check(herr_t st, const char* what, const std::string& name) const {
        if (st < 0) fail(std::string(what) + " " + name);
    }

    hid_t podType(Pod pod) {
        Hid& t = podTypes[int(pod)];
        if (t.valid()) return t;
        switch (pod) {
        case Pod::Bool:
            t = Hid(check(H5Tcopy(H5T_STD_U8LE), "copy a type"));
            check(H5Tset_precision(t, 1), "set precision of", "bool");
            check(H5Tset_offset(t, 0), "set offset of", "bool");
            check(H5Tset_pad(t, H5T_PAD_ZERO, H5T_PAD_ZERO), "set pad of", "bool");
            break;
        case Pod::F16:
            t = Hid(check(H5Tcopy(H5T_IEEE_F32LE), "copy a type"));
            check(H5Tset_fields(t, 15, 10, 5, 0, 10), "set fields of", "float16");
            check(H5Tset_size(t, 2), "set size of", "float16");
            check(H5Tset_ebias(t, 15), "set bias of", "float16");
            break;
        default: {
            hid_t base = -1;
            switch (pod) {
            case Pod::U8: base = H5T_STD_U8LE; break;
            case Pod::I8: base = H5T_STD_I8LE; break;
            case Pod::U16: base = H5T_STD_U16LE; break;
            case Pod::I16: base = H5T_STD_I16LE; break;
            case Pod::U32: base = H5T_STD_U32LE; break;
            case Pod::I32: base = H5T_STD_I32LE; break;
            case Pod::U64: base = H5T_STD_U64LE; break;
            case Pod::I64: base = H5T_STD_I64LE; break;
            case Pod::F32: base = H5T_IEEE_F32LE; break;
            case Pod::F64: base = H5T_IEEE_F64LE; break;
            default: break;
            }
            t = Hid(check(H5Tcopy(base), "copy a type"));
        }
        }
        return t;
    }

    hid_t createGroup(hid_t parent, const std::string& name, const std::string& path) {
        return check(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT),
                     "create group " + path);
    }

    void writeAttr(hid_t loc, const std::string& name, hid_t fileType, hid_t memType,
                   bool scalarSpace, hsize_t n, const void* data, const std::string& where) {
        Hid space(scalarSpace ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr));
        check(space.get(), "create a dataspace for " + where + "@" + name);
        Hid attr(H5Acreate2(loc, name.c_str(), fileType, space, H5P_DEFAULT, H5P_DEFAULT));
        check(attr.get(), "create attribute " + where + "@" + name);
        check(H5Awrite(attr, memType, data), "write attribute", where + "@" + name);
    }
    void writeU32s(hid_t loc, const std::string& name, const std::vector<uint32_t>& v,
                   const std::string& where) {
        writeAttr(loc, name, H5T_STD_U32LE, H5T_NATIVE_UINT32, false, v.size(), v.data(), where);
    }
    /// Fixed-length ASCII, size = strlen, NULLTERM, SCALAR; memory type = file type so that
    /// HDF5 converts nothing and keeps the last character (layout doc §3.8).
    void writeString(hid_t loc, const std::string& name, const std::string& text,
                     const std::string& where) {
        if (text.empty()) return;
        Hid type(check(H5Tcopy(H5T_C_S1), "copy the string type"));
        check(H5Tset_size(type, text.size()), "set string size of", where + "@" + name);
        check(H5Tset_strpad(type, H5T_STR_NULLTERM), "set string pad of", where + "@" + name);
        check(H5Tset_cset(type, H5T_CSET_ASCII), "set charset of", where + "@" + name);
        writeAttr(loc, name, type, type, true, 1, text.data(), where);
    }

    hid_t compoundGroup(int c) {
        Compound& cp = compounds[size_t(c)];
        if (!cp.group.valid()) {
            hid_t parent = cp.object >= 0 ? objects[size_t(cp.object)].group.get()
                                          : compoundGroup(cp.parent);
            cp.group = Hid(createGroup(parent, cp.name, cp.path));
        }
        return cp.group;
    }

    hid_t smpiGroup(Property& p) {
        if (!p.smpi.valid()) {
            const std::string name = p.name + ".smpi";
            const std::string path = compounds[size_t(p.compound)].path + "/" + name;
            if (p.array) {
                p.smpi = Hid(createGroup(compoundGroup(p.compound), name, path));
            } else {
                // Scalar samples are attributes of this group. In a version-1 object header
                // (Alembic's choice) every new attribute scans all earlier ones, which makes
                // thousands of samples quadratic (10k samples: minutes). Tracking attribute
                // creation order gives a version-2 header with dense (B-tree indexed)
                // attribute storage; Alembic reads both (layout doc section 3.4).
                Hid pl(check(H5Pcopy(gcpl), "copy a property list"));
                check(H5Pset_attr_creation_order(pl, H5P_CRT_ORDER_TRACKED),
                      "set attribute creation order on", path);
                p.smpi = Hid(check(H5Gcreate2(compoundGroup(p.compound), name.c_str(),
                                              H5P_DEFAULT, pl, H5P_DEFAULT),
                                   "create group " + path));
            }
        }
        return p.smpi;
    }

    std::string samplePath(const Property& p, uint32_t index) const {
        const std::string& cpath = compounds[size_t(p.compound)].path;
        return index == 0 ? cpath + "/" + p.name + ".smp0"
                          : cpath + "/" + p.name + ".smpi/" + sampleName(index);
    }

    void hardLink(const std::string& target, Property& p, uint32_t index) {
        hid_t loc = index == 0 ? compoundGroup(p.compound) : smpiGroup(p);
        const std::string name = index == 0 ? p.name + ".smp0" : sampleName(index);
        check(H5Lcreate_hard(file, target.c_str(), loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
              "create hard link", samplePath(p, index) + " -> " + target);
        ++links;
    }

    void writeArray(Property& p, uint32_t index, const void* data, size_t elements,
                    const uint64_t key[2]) {
        const uint64_t bytes = uint64_t(elements) * uint64_t(p.extent) * podBytes(p.pod);
        const std::array<uint64_t, 4> id{bytes, uint64_t(p.pod), key[0], key[1]};
        const std::string path = samplePath(p, index);
        auto it = dedup.find(id);
        if (it != dedup.end()) {
            hardLink(it->second, p, index);
        } else {
            hid_t loc = index == 0 ? compoundGroup(p.compound) : smpiGroup(p);
            const std::string name = index == 0 ? p.name + ".smp0" : sampleName(index);
            const hsize_t count = hsize_t(elements) * hsize_t(p.extent);
            Hid space(count == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &count, nullptr));
            check(space.get(), "create a dataspace for " + path);
            const hid_t type = podType(p.pod);
            Hid ds(H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT,
                              H5P_DEFAULT));
            check(ds.get(), "create dataset " + path);
            if (count > 0)
                check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset",
                      path);
            uint8_t keyBytes[16];
            for (int i = 0; i < 8; ++i) {
                keyBytes[i] = uint8_t(key[0] >> (8 * i));
                keyBytes[8 + i] = uint8_t(key[1] >> (8 * i));
            }
            writeAttr(ds, "key", H5T_STD_U8LE, H5T_NATIVE_UINT8, false, 16, keyBytes, path);
            check(ds.reset(), "close dataset", path);
            dedup.emplace(id, path);
            ++datasets;
        }
        p.prevPath = path;
    }

    void writeScalar(Property& p, uint32_t index, const void* data) {
        hid_t loc = index == 0 ? compoundGroup(p.compound) : smpiGroup(p);
        const std::string name = index == 0 ? p.name + ".smp0" : sampleName(index);
        const hid_t type = podType(p.pod);
        writeAttr(loc, name, type, type, p.extent == 1, hsize_t(p.extent), data,
                  index == 0 ? compounds[size_t(p.compound)].path : smpiPathOf(p));
    }
    std::string smpiPathOf(const Property& p) const {
        return compounds[size_t(p.compound)].path + "/" + p.name + ".smpi";
    }

    /// Alembic's rule for a sample that differs from its predecessor: the first change sets
    /// `first` (samples before it read as sample 0); after that, repeats between the last
    /// change and this one are written now, as copies (hard links for arrays). Repeats after
    /// the last change are never written: readers map them to `last`.
    template <typename WriteFn, typename CopyFn>
    void changed(Property& p, WriteFn&& write, CopyFn&& copy) {
        if (p.n > 0) {
            if (p.first == 0)
                p.first = p.n;
            else
                for (uint32_t i = p.last + 1; i < p.n; ++i) copy(i);
        }
        write(p.n);
        p.last = p.n;
    }

    void writeInfo(Property& p) {
        uint32_t w0 = (p.array ? (p.scalarLike && p.n > 0 ? 3u : 2u) : 1u) |
                      (uint32_t(p.pod) << 2) | (uint32_t(p.extent) << 8);
        if (p.ts != 0) w0 |= 0x40;
        if (p.n > 1 && p.first == 1 && p.last == p.n - 1) w0 |= 0x80;
        std::vector<uint32_t> w{w0};
        if (p.n > 1) w.push_back(p.n);
        if (p.first > 1 || (p.last != 0 && p.last + 1 != p.n)) {
            w.push_back(p.first);
            w.push_back(p.last);
        }
        if (p.ts != 0) w.push_back(p.ts);
        writeU32s(compoundGroup(p.compound), p.name + ".info", w,
                  compounds[size_t(p.compound)].path);
    }

    /// Closes the file id. When H5Fclose fails HDF5 keeps the id (and would crash on it at
    /// exit): then it is closed again with writes discarded. Returns false when the first
    /// close failed (the HDF5 error stack still holds why).
    bool closeFile() noexcept {
        if (!file.valid()) return true;
        const hid_t id = file.release();
        if (H5Fclose(id) >= 0) return true;
        const std::string why = hdf5ErrorText();
        if (H5Iis_valid(id) > 0) {
            discardWrites(id);
            H5Fclose(id);
        }
        H5Eclear2(H5E_DEFAULT);
        H5Epush2(H5E_DEFAULT, __FILE__, "closeFile", __LINE__, H5E_ERR_CLS, H5E_FILE,
                 H5E_CANTCLOSEFILE, "%s", why.c_str());
        return false;
    }

    void closeAll() noexcept {
        for (auto& p : props) p.smpi.reset();
        for (auto it = compounds.rbegin(); it != compounds.rend(); ++it) it->group.reset();
        for (auto it = objects.rbegin(); it != objects.rend(); ++it) it->group.reset();
        for (auto& t : podTypes) t.reset();
        gcpl.reset();
    }
};

ArchiveWriter::ArchiveWriter(const std::filesystem::path& path, const std::string& archiveMeta,
                             int32_t releaseVersion, bool bypassPageCache)
    : mImpl(std::make_unique<Impl>()) {
    QuietHdf5 quiet;
    Impl& m = *mImpl;
    m.fileName = path.string();
    {
        // The module's POSIX driver: an abandoned file can then be closed without writing
        // (discardWrites in the destructor).
        Hid fapl(m.check(writerFapl(bypassPageCache), "set up file access"));
        m.file = Hid(H5Fcreate(m.fileName.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl));
        m.check(m.file.get(), "create the file");
    }
    m.gcpl = Hid(m.check(H5Pcreate(H5P_GROUP_CREATE), "create a property list"));
    m.check(H5Pset_link_creation_order(m.gcpl, kOrderFlags), "set link creation order", "");

    const int32_t version = -8;
    m.writeAttr(m.file, "abc_version", H5T_STD_I32LE, H5T_NATIVE_INT32, false, 1, &version, "/");
    m.writeAttr(m.file, "abc_release_version", H5T_STD_I32LE, H5T_NATIVE_INT32, false, 1,
                &releaseVersion, "/");

    Object top;
    top.path = "/ABC";
    top.group = Hid(m.createGroup(m.file, "ABC", top.path));
    const uint32_t zero = 0;
    m.writeAttr(top.group, ".prop.info", H5T_STD_U32LE, H5T_NATIVE_UINT32, false, 1, &zero,
                top.path);
    m.writeString(top.group, ".prop.meta", archiveMeta, top.path);
    m.objects.push_back(std::move(top));
}

ArchiveWriter::~ArchiveWriter() {
    if (!mImpl || !mImpl->file.valid()) return;
    QuietHdf5 quiet;
    // Not closed (an exception, a full disk) or close() failed: the file is incomplete and its
    // owner removes it. Nothing is written any more, so closing cannot fail and leave the file
    // in HDF5's id table (where HDF5 1.10 crashes on it at exit).
    discardWrites(mImpl->file);
    mImpl->closeAll();
    mImpl->closeFile();
    H5Eclear2(H5E_DEFAULT);
}

uint32_t ArchiveWriter::addUniformTimeSampling(double timePerSample, double startTime) {
    QuietHdf5 quiet;
    Impl& m = *mImpl;
    m.timeSamplings.push_back(timePerSample);
    const uint32_t index = uint32_t(m.timeSamplings.size());
    const std::string i = std::to_string(index);
    m.writeAttr(m.file, i + ".ttpc", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, true, 1, &timePerSample,
                "/");
    m.writeAttr(m.file, i + ".time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, false, 1, &startTime,
                "/");
    return index;
}

ArchiveWriter::Handle ArchiveWriter::createObject(Handle parent, const std::string& name,
                                                  const std::string& meta) {
    QuietHdf5 quiet;
    Impl& m = *mImpl;
    Object o;
    o.path = m.objects.at(size_t(parent)).path + "/" + name;
    o.group = Hid(m.createGroup(m.objects[size_t(parent)].group, name, o.path));
    const uint32_t zero = 0;
    m.writeAttr(o.group, ".prop.info", H5T_STD_U32LE, H5T_NATIVE_UINT32, false, 1, &zero, o.path);
    m.writeString(o.group, ".prop.meta", meta, o.path);
    m.objects.push_back(std::move(o));
    return Handle(m.objects.size() - 1);
}

ArchiveWriter::Handle ArchiveWriter::properties(Handle object) {
    Impl& m = *mImpl;
    Object& o = m.objects.at(size_t(object));
    if (o.props < 0) {
        Compound c;
        c.object = object;
        c.name = ".prop";
        c.path = o.path + "/.prop";
        m.compounds.push_back(std::move(c));
        o.props = int(m.compounds.size() - 1);
    }
    return o.props;
}

ArchiveWriter::Handle ArchiveWriter::createCompound(Handle parent, const std::string& name,
                                                    const std::string& meta) {
    QuietHdf5 quiet;
    Impl& m = *mImpl;
    const std::string parentPath = m.compounds.at(size_t(parent)).path;
    hid_t pg = m.compoundGroup(parent);
    const uint32_t zero = 0;
    m.writeAttr(pg, name + ".info", H5T_STD_U32LE, H5T_NATIVE_UINT32, false, 1, &zero,
                parentPath);
    m.writeString(pg, name + ".meta", meta, parentPath);
    Compound c;
    c.parent = parent;
    c.name = name;
    c.path = parentPath + "/" + name;
    m.compounds.push_back(std::move(c));
    return Handle(m.compounds.size() - 1);
}

ArchiveWriter::Handle ArchiveWriter::addProperty(bool array, Handle compound,
                                                 const std::string& name, Pod pod, int extent,
                                                 const std::string& meta, uint32_t ts) {
    Impl& m = *mImpl;
    if (extent < 1 || extent > 255)
        throw ValueError(m.fileName + ": property " + name + ": extent " +
                         std::to_string(extent) + " is outside [1, 255]");
    if (ts > m.timeSamplings.size())
        throw ValueError(m.fileName + ": property " + name + ": time sampling " +
                         std::to_string(ts) + " does not exist");
    QuietHdf5 quiet;
    hid_t g = m.compoundGroup(compound);
    m.writeString(g, name + ".meta", meta, m.compounds[size_t(compound)].path);
    Property p;
    p.array = array;
    p.pod = pod;
    p.extent = extent;
    p.ts = ts;
    p.compound = compound;
    p.name = name;
    m.props.push_back(std::move(p));
    return ArchiveWriter::Handle(m.props.size() - 1);
}

ArchiveWriter::Handle ArchiveWriter::createArray(Handle compound, const std::string& name,
                                                 Pod pod, int extent, const std::string& meta,
                                                 uint32_t ts) {
    return addProperty(true, compound, name, pod, extent, meta, ts);
}

ArchiveWriter::Handle ArchiveWriter::createScalar(Handle compound, const std::string& name,
                                                  Pod pod, int extent, const std::string& meta,
                                                  uint32_t ts) {
    return addProperty(false, compound, name, pod, extent, meta, ts);
}

void ArchiveWriter::setArraySample(Handle property, const void* data, size_t elements) {
    QuietHdf5 quiet;
    Impl& m = *mImpl;
    Property& p = m.props.at(size_t(property));
    const size_t bytes = elements * size_t(p.extent) * podBytes(p.pod);
    uint64_t key[2];
    murmur3x64_128(data, bytes, key);
    const bool same =
        p.n > 0 && bytes == p.prevBytes && key[0] == p.prevKey[0] && key[1] == p.prevKey[1];
    if (!same) {
        m.changed(
            p, [&](uint32_t i) { m.writeArray(p, i, data, elements, key); },
            [&](uint32_t i) {
                const std::string prev = p.prevPath;
                m.hardLink(prev, p, i);
            });
        p.prevKey[0] = key[0];
        p.prevKey[1] = key[1];
        p.prevBytes = bytes;
    }
    p.scalarLike = p.scalarLike && elements == 1;
    ++p.n;
}

void ArchiveWriter::setScalarSample(Handle property, const void* data) {
    QuietHdf5 quiet;
    Impl& m = *mImpl;
    Property& p = m.props.at(size_t(property));
    const size_t bytes = size_t(p.extent) * podBytes(p.pod);
    const auto* b = static_cast<const uint8_t*>(data);
    const bool same = p.n > 0 && std::memcmp(p.prevScalar.data(), b, bytes) == 0;
    if (!same) {
        m.changed(
            p, [&](uint32_t i) { m.writeScalar(p, i, data); },
            [&](uint32_t i) { m.writeScalar(p, i, p.prevScalar.data()); });
        p.prevScalar.assign(b, b + bytes);
    }
    ++p.n;
}

void ArchiveWriter::repeatSample(Handle property) {
    Property& p = mImpl->props.at(size_t(property));
    if (p.n == 0)
        throw ValueError(mImpl->fileName + ": property " + p.name +
                         ": cannot repeat a sample before the first one");
    ++p.n;
}

uint32_t ArchiveWriter::numSamples(Handle property) const {
    return mImpl->props.at(size_t(property)).n;
}

size_t ArchiveWriter::datasetsWritten() const { return mImpl->datasets; }
size_t ArchiveWriter::hardLinksWritten() const { return mImpl->links; }

void ArchiveWriter::close() {
    Impl& m = *mImpl;
    if (m.closed) return;
    QuietHdf5 quiet;
    for (auto& p : m.props) m.writeInfo(p);
    std::vector<int64_t> maxSamples(m.timeSamplings.size() + 1, 0);
    for (const auto& p : m.props)
        maxSamples[p.ts] = std::max<int64_t>(maxSamples[p.ts], int64_t(p.n));
    m.writeAttr(m.file, "abc_max_samples", H5T_STD_I64LE, H5T_NATIVE_INT64, false,
                maxSamples.size(), maxSamples.data(), "/");
    m.closeAll();
    // Flush before closing: a failed flush (a full disk) leaves the file open, and the
    // destructor then closes it without writing; a failed H5Fclose would not.
    if (H5Fflush(m.file, H5F_SCOPE_LOCAL) < 0) m.fail("write the file");
    m.closed = true;
    if (!m.closeFile()) m.fail("close the file");
}

}  // namespace hairsr::abc
