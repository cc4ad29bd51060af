// SPDX-License-Identifier: GPL-3.0-or-later
// Alembic on Ogawa: the header encodings (property info word, object headers, time samplings,
// indexed metadata) and the archive reader and writer built on ogawa_file.h.
#include "io/alembic/ogawa_archive.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"

namespace hairsr::abc {

namespace {

// Property info word (4 bytes, little endian), as AbcCoreOgawa packs it:
constexpr uint32_t kTypeMask = 0x3;            // 0 compound, 1 scalar, 2 array, 3 scalar-like array
constexpr uint32_t kSizeHintShift = 2;         // bits 2-3: 0 -> 1-byte fields, 1 -> 2, 2 -> 4
constexpr uint32_t kPodShift = 4;              // bits 4-7
constexpr uint32_t kHasTimeSampling = 0x100;   // a time-sampling index follows
constexpr uint32_t kNeedsFirstLast = 0x200;    // explicit first / last changed indices follow
constexpr uint32_t kHomogenous = 0x400;
constexpr uint32_t kConstant = 0x800;          // first = last = 0
constexpr uint32_t kExtentShift = 12;          // bits 12-19
constexpr uint32_t kMetaShift = 20;            // bits 20-27: indexed metadata, 0xff inline
constexpr uint32_t kInlineMeta = 0xff;

constexpr uint64_t kMaxHeaderBlock = 256ull << 20;  // headers/metadata blocks: 256 MiB at most
constexpr size_t kMaxIndexedMeta = 254;            // Alembic's limit on indexed strings
constexpr size_t kHashBytes = 32;                  // properties hash + children hash
constexpr size_t kMaxNameBytes = 4096;             // object names (paths are built from them)
constexpr uint64_t kMaxPathBytes = 64ull << 20;    // the paths of one object's children

const double kAcyclicTimePerCycle = DBL_MAX / 32.0;

size_t podSize(int pod) {
    if (pod >= 0 && pod <= int(Pod::F64)) return podBytes(Pod(pod));
    if (pod == kPodString) return 1;
    if (pod == kPodWstring) return 4;
    return 0;
}

/// Bounds-checked little-endian cursor over a header block.
class Cursor {
public:
    Cursor(const std::vector<uint8_t>& b, std::string what) : mB(b), mWhat(std::move(what)) {}
    bool done() const { return mPos >= mB.size(); }
    size_t pos() const { return mPos; }
    uint64_t uint(size_t bytes) {
        need(bytes);
        uint64_t v = 0;
        for (size_t i = bytes; i-- > 0;) v = (v << 8) | mB[mPos + i];
        mPos += bytes;
        return v;
    }
    std::string text(uint64_t n) {
        need(n);
        std::string s(reinterpret_cast<const char*>(mB.data() + mPos), size_t(n));
        mPos += size_t(n);
        return s;
    }
    void need(uint64_t n) const {
        if (n > mB.size() - mPos)
            throw FormatError(mWhat + ": a header field of " + std::to_string(n) +
                              " bytes at byte " + std::to_string(mPos) + " runs past the " +
                              std::to_string(mB.size()) + "-byte block");
    }

private:
    const std::vector<uint8_t>& mB;
    std::string mWhat;
    size_t mPos = 0;
};

void put(std::vector<uint8_t>& out, uint64_t v, size_t bytes) {
    for (size_t i = 0; i < bytes; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

void putText(std::vector<uint8_t>& out, const std::string& s) {
    out.insert(out.end(), s.begin(), s.end());
}

std::string childPath(const std::string& parent, const std::string& name) {
    return parent == "/" ? "/" + name : parent + "/" + name;
}

}  // namespace

std::map<std::string, std::string> parseMetadata(const std::string& text) {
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

uint32_t OgawaProperty::storedSamples() const {
    if (numSamples == 0) return 0;
    if (firstChanged == 0 && lastChanged == 0) return 1;
    return lastChanged - firstChanged + 2;
}

uint32_t OgawaProperty::storedIndex(uint32_t index) const {
    if ((firstChanged == 0 && lastChanged == 0) || index < firstChanged) return 0;
    if (index >= lastChanged) return lastChanged - firstChanged + 1;
    return index - firstChanged + 1;
}

bool OgawaTimeSampling::acyclic() const { return timePerCycle >= kAcyclicTimePerCycle; }

// ---------------------------------------------------------------------------------------------
// Reader

OgawaArchiveReader::OgawaArchiveReader(std::shared_ptr<const ogawa::Reader> file)
    : mFile(std::move(file)) {
    mRoot = mFile->group(mFile->root(), "the root group");
    if (mRoot.size() < 6)
        bad("the root group has " + std::to_string(mRoot.size()) +
            " children; an Alembic archive has 6 (versions, top object, metadata, time "
            "samplings, indexed metadata)");
    auto int32At = [&](size_t i, const char* what) {
        if (!ogawa::isData(mRoot[i]) || mFile->dataSize(mRoot[i], what) != 4)
            bad(std::string(what) + " is not a 4-byte data block");
        uint8_t b[4];
        mFile->readData(mRoot[i], 0, 4, b, what);
        return int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                       uint32_t(b[3]) << 24);
    };
    mFileVersion = int32At(0, "the Alembic-Ogawa file version");
    if (mFileVersion != 0)
        bad("unsupported Alembic-Ogawa file version " + std::to_string(mFileVersion) +
            " (only 0 is known)");
    mLibraryVersion = int32At(1, "the Alembic library version");
    if (ogawa::isData(mRoot[2])) bad("the top object is a data block, not a group");
    if (!ogawa::isData(mRoot[3]) || !ogawa::isData(mRoot[4]) || !ogawa::isData(mRoot[5]))
        bad("the archive metadata, time samplings or indexed metadata is not a data block");

    const auto meta = mFile->data(mRoot[3], kMaxHeaderBlock, "the archive metadata");
    mArchiveMeta.assign(meta.begin(), meta.end());

    const auto ts = mFile->data(mRoot[4], kMaxHeaderBlock, "the time samplings");
    Cursor c(ts, mFile->name() + ": the time samplings");
    while (!c.done()) {
        OgawaTimeSampling t;
        t.maxSamples = uint32_t(c.uint(4));
        const uint64_t tpc = c.uint(8);
        std::memcpy(&t.timePerCycle, &tpc, 8);
        const uint64_t n = c.uint(4);
        c.need(n * 8);  // bounds the allocation by the block size
        t.times.resize(size_t(n));
        for (auto& v : t.times) {
            const uint64_t bits = c.uint(8);
            std::memcpy(&v, &bits, 8);
        }
        if (!(t.timePerCycle > 0) || !std::isfinite(t.timePerCycle) || t.times.empty())
            bad("time sampling " + std::to_string(mTimeSamplings.size()) +
                " has no times or a time per cycle that is not > 0");
        for (double v : t.times)
            if (!std::isfinite(v))
                bad("time sampling " + std::to_string(mTimeSamplings.size()) +
                    " has a time that is not finite");
        mTimeSamplings.push_back(std::move(t));
    }
    if (mTimeSamplings.empty()) bad("no time samplings (Alembic always stores the identity one)");

    mIndexedMeta.emplace_back();
    const auto im = mFile->data(mRoot[5], kMaxHeaderBlock, "the indexed metadata");
    Cursor m(im, mFile->name() + ": the indexed metadata");
    while (!m.done()) {
        const uint64_t n = m.uint(1);
        mIndexedMeta.push_back(m.text(n));
        if (mIndexedMeta.size() > kMaxIndexedMeta + 1)
            bad("more than " + std::to_string(kMaxIndexedMeta) + " indexed metadata strings");
    }
}

void OgawaArchiveReader::bad(const std::string& what) const {
    throw FormatError(mFile->name() + ": " + what);
}

OgawaObject OgawaArchiveReader::top() const {
    OgawaObject o;
    o.name = "ABC";
    o.path = "/";
    o.group = mRoot[2];
    return o;
}

std::vector<OgawaObject> OgawaArchiveReader::children(const OgawaObject& object) const {
    const auto kids = mFile->group(object.group, "object " + object.path);
    if (kids.empty()) return {};
    if (!ogawa::isData(kids.back()))
        bad("object " + object.path + ": its last child is not the child-headers data block");
    const auto b = mFile->data(kids.back(), kMaxHeaderBlock, "object " + object.path + " headers");
    if (b.empty()) return {};
    if (b.size() < kHashBytes)
        bad("object " + object.path + ": the child headers (" + std::to_string(b.size()) +
            " bytes) are shorter than their 32-byte hashes");
    std::vector<uint8_t> headers(b.begin(), b.end() - kHashBytes);
    Cursor c(headers, mFile->name() + ": object " + object.path + " child headers");
    std::vector<OgawaObject> out;
    uint64_t pathBytes = 0;
    while (!c.done()) {
        OgawaObject o;
        o.name = c.text(c.uint(4));
        const uint64_t mi = c.uint(1);
        if (mi == kInlineMeta) {
            o.meta = c.text(c.uint(4));
        } else if (mi < mIndexedMeta.size()) {
            o.meta = mIndexedMeta[size_t(mi)];
        } else {
            bad("object " + childPath(object.path, o.name) + ": metadata index " +
                std::to_string(mi) + " is not in the archive's " +
                std::to_string(mIndexedMeta.size() - 1) + " indexed strings");
        }
        if (o.name.size() > kMaxNameBytes)
            bad("object " + object.path + ": child " + std::to_string(out.size()) +
                " has a name of " + std::to_string(o.name.size()) + " bytes (at most " +
                std::to_string(kMaxNameBytes) + ")");
        if (o.name.empty() || o.name.find('/') != std::string::npos)
            bad("object " + object.path + ": child " + std::to_string(out.size()) +
                " has an invalid name '" + o.name + "'");
        // The children's paths repeat the parent's: bound what a deep, wide tree can cost.
        pathBytes += object.path.size() + 1 + o.name.size();
        if (pathBytes > kMaxPathBytes)
            bad("object " + object.path + ": the paths of its children add up to more than " +
                std::to_string(kMaxPathBytes >> 20) + " MiB");
        o.path = childPath(object.path, o.name);
        // child objects sit at 1..n; child 0 is the top compound, the last the headers
        if (out.size() + 2 > kids.size())
            bad("object " + object.path + ": " + std::to_string(out.size() + 1) +
                " child headers for " + std::to_string(kids.size() - 2) + " child groups");
        o.group = kids[out.size() + 1];
        if (ogawa::isData(o.group)) bad("object " + o.path + ": its group is a data block");
        out.push_back(std::move(o));
    }
    if (out.size() + 2 != kids.size())
        bad("object " + object.path + ": " + std::to_string(out.size()) + " child headers for " +
            std::to_string(kids.size() - 2) + " child groups");
    return out;
}

std::vector<OgawaProperty> OgawaArchiveReader::properties(const OgawaObject& object) const {
    const auto kids = mFile->group(object.group, "object " + object.path);
    if (kids.empty()) return {};
    if (ogawa::isData(kids[0]))
        bad("object " + object.path + ": its first child (the properties) is not a group");
    return readHeaders(kids[0], object.path == "/" ? "" : object.path);
}

std::vector<OgawaProperty> OgawaArchiveReader::properties(const OgawaProperty& compound) const {
    if (compound.kind != 0) bad("property " + compound.path + " is not a compound");
    return readHeaders(compound.group, compound.path);
}

std::vector<OgawaProperty> OgawaArchiveReader::readHeaders(uint64_t groupRef,
                                                           const std::string& path) const {
    const std::string where = "properties of " + (path.empty() ? std::string("/") : path);
    const auto kids = mFile->group(groupRef, where);
    if (kids.empty()) return {};
    if (!ogawa::isData(kids.back())) bad(where + ": the last child is not the headers block");
    const auto b = mFile->data(kids.back(), kMaxHeaderBlock, where);
    Cursor c(b, mFile->name() + ": " + where);
    std::vector<OgawaProperty> out;
    while (!c.done()) {
        const uint32_t info = uint32_t(c.uint(4));
        const uint32_t hint = (info >> kSizeHintShift) & 0x3;
        if (hint == 3) bad(where + ": property " + std::to_string(out.size()) + " has size hint 3");
        const size_t fieldBytes = size_t(1) << hint;
        OgawaProperty p;
        const uint32_t type = info & kTypeMask;
        p.kind = type == 0 ? 0 : type == 1 ? 1 : 2;
        if (p.kind != 0) {
            p.scalarLike = type == 3;
            p.pod = int((info >> kPodShift) & 0xf);
            p.homogenous = (info & kHomogenous) != 0;
            p.extent = int((info >> kExtentShift) & 0xff);
            p.numSamples = uint32_t(c.uint(fieldBytes));
            const bool firstLast = (info & kNeedsFirstLast) != 0;
            const bool constant = (info & kConstant) != 0;
            if (firstLast && constant)
                bad(where + ": property " + std::to_string(out.size()) +
                    " is flagged both constant and with explicit change indices");
            if (firstLast) {
                p.firstChanged = uint32_t(c.uint(fieldBytes));
                p.lastChanged = uint32_t(c.uint(fieldBytes));
            } else if (constant || p.numSamples == 0) {
                p.firstChanged = p.lastChanged = 0;
            } else {
                p.firstChanged = 1;
                p.lastChanged = p.numSamples - 1;
            }
            if (info & kHasTimeSampling) p.timeSampling = uint32_t(c.uint(fieldBytes));
        }
        p.name = c.text(c.uint(fieldBytes));
        const uint32_t mi = (info >> kMetaShift) & 0xff;
        if (mi == kInlineMeta) {
            p.meta = c.text(c.uint(fieldBytes));
        } else if (mi < mIndexedMeta.size()) {
            p.meta = mIndexedMeta[mi];
        } else {
            bad(where + ": property '" + p.name + "' uses metadata index " + std::to_string(mi) +
                ", but the archive has " + std::to_string(mIndexedMeta.size() - 1));
        }
        p.path = path + "/" + p.name;
        if (p.name.empty()) bad(where + ": property " + std::to_string(out.size()) + " has no name");
        if (p.kind != 0) {
            if (p.pod > kPodWstring) bad("property " + p.path + ": unknown POD " + std::to_string(p.pod));
            if (p.extent == 0) bad("property " + p.path + ": extent 0");
            if (p.numSamples > 0 && (p.lastChanged >= p.numSamples ||
                                     p.firstChanged > p.lastChanged ||
                                     (p.firstChanged == 0 && p.lastChanged != 0)))
                bad("property " + p.path + ": change indices " + std::to_string(p.firstChanged) +
                    ".." + std::to_string(p.lastChanged) + " do not fit its " +
                    std::to_string(p.numSamples) + " samples");
            if (p.timeSampling >= mTimeSamplings.size())
                bad("property " + p.path + " uses time sampling " +
                    std::to_string(p.timeSampling) + ", which the archive does not define");
        }
        if (out.size() + 1 >= kids.size())
            bad(where + ": more property headers than property groups (" +
                std::to_string(kids.size() - 1) + ")");
        p.group = kids[out.size()];
        if (ogawa::isData(p.group)) bad("property " + p.path + ": its group is a data block");
        out.push_back(std::move(p));
    }
    if (out.size() + 1 != kids.size())
        bad(where + ": " + std::to_string(out.size()) + " property headers for " +
            std::to_string(kids.size() - 1) + " property groups");
    return out;
}

uint64_t OgawaArchiveReader::sampleData(const OgawaProperty& p, uint32_t index, bool dims) const {
    if (p.kind == 0) bad("property " + p.path + " is a compound: it has no samples");
    if (index >= p.numSamples)
        throw ValueError(mFile->name() + ": property " + p.path + ": sample " +
                         std::to_string(index) + " is outside [0, " +
                         std::to_string(p.numSamples) + ")");
    const std::string what = "property " + p.path;
    const uint64_t blocks = mFile->groupSize(p.group, what);
    const uint32_t stored = p.storedIndex(index);
    const uint64_t per = p.kind == 2 ? 2 : 1;
    if (uint64_t(p.storedSamples()) * per > blocks)
        bad("property " + p.path + ": " + std::to_string(p.storedSamples()) +
            " stored samples expected, its group has " + std::to_string(blocks) + " blocks");
    const uint64_t ref = mFile->groupChild(p.group, stored * per + (dims ? 1 : 0), what);
    if (!ogawa::isData(ref))
        bad("property " + p.path + ": sample " + std::to_string(index) + " is not a data block");
    return ref;
}

void OgawaArchiveReader::readScalar(const OgawaProperty& p, uint32_t index, void* out) const {
    if (p.kind != 1) bad("property " + p.path + " is not a scalar property");
    const size_t bytes = podSize(p.pod) * size_t(p.extent);
    const uint64_t ref = sampleData(p, index, false);
    const std::string what = "property " + p.path + " sample " + std::to_string(index);
    const uint64_t n = mFile->dataSize(ref, what);
    if (p.pod >= kPodString) bad(what + ": string samples are not read by hairsr");
    if (n != 16 + bytes)
        bad(what + ": " + std::to_string(n) + " bytes, expected 16 (key) + " +
            std::to_string(bytes));
    mFile->readData(ref, 16, bytes, out, what);
}

uint64_t OgawaArchiveReader::arrayElements(const OgawaProperty& p, uint32_t index) const {
    if (p.kind != 2) bad("property " + p.path + " is not an array property");
    const std::string what = "property " + p.path + " sample " + std::to_string(index);
    if (p.pod >= kPodString) bad(what + ": string samples are not read by hairsr");
    const uint64_t ref = sampleData(p, index, false);
    const uint64_t n = mFile->dataSize(ref, what);
    if (n == 0) return 0;
    const uint64_t element = podSize(p.pod) * uint64_t(p.extent);
    if (n < 16 || (n - 16) % element != 0)
        bad(what + ": " + std::to_string(n) + " bytes are not a 16-byte key plus whole " +
            std::to_string(element) + "-byte elements");
    const uint64_t elements = (n - 16) / element;
    // Explicit dimensions (rank > 1) must describe the same element count.
    const uint64_t dimsRef = sampleData(p, index, true);
    const uint64_t dn = mFile->dataSize(dimsRef, what + " dimensions");
    if (dn != 0) {
        if (dn % 8 != 0 || dn > 8 * 16) bad(what + ": dimensions of " + std::to_string(dn) + " bytes");
        std::vector<uint8_t> d(static_cast<size_t>(dn));
        mFile->readData(dimsRef, 0, dn, d.data(), what + " dimensions");
        uint64_t product = 1;
        for (size_t i = 0; i < d.size(); i += 8) {
            uint64_t v = 0;
            for (int k = 7; k >= 0; --k) v = (v << 8) | d[i + size_t(k)];
            if (v != 0 && product > UINT64_MAX / v) bad(what + ": dimensions overflow");
            product *= v;
        }
        if (product != elements)
            bad(what + ": dimensions give " + std::to_string(product) + " elements, the data " +
                std::to_string(elements));
    }
    return elements;
}

void OgawaArchiveReader::readArray(const OgawaProperty& p, uint32_t index, void* out,
                                   uint64_t elements) const {
    const uint64_t have = arrayElements(p, index);
    const std::string what = "property " + p.path + " sample " + std::to_string(index);
    if (have != elements)
        bad(what + " holds " + std::to_string(have) + " elements, expected " +
            std::to_string(elements));
    if (elements == 0) return;
    mFile->readData(sampleData(p, index, false), 16,
                    elements * podSize(p.pod) * uint64_t(p.extent), out, what);
}

std::array<uint8_t, 16> OgawaArchiveReader::sampleKey(const OgawaProperty& p,
                                                      uint32_t index) const {
    std::array<uint8_t, 16> key{};
    const uint64_t ref = sampleData(p, index, false);
    const std::string what = "property " + p.path + " sample " + std::to_string(index);
    if (mFile->dataSize(ref, what) >= 16) mFile->readData(ref, 0, 16, key.data(), what);
    return key;
}

uint64_t OgawaArchiveReader::sampleRef(const OgawaProperty& p, uint32_t index) const {
    return sampleData(p, index, false) & ~ogawa::kDataBit;
}

// ---------------------------------------------------------------------------------------------
// Writer

namespace {
struct WObject {
    std::string name, meta, path;
    std::vector<int> children;
    int props = -1;  // its top compound (a WProperty of kind 0)
};

struct WProperty {
    int kind = 0;  // 0 compound, 1 scalar, 2 array
    std::string name, meta, path;
    Pod pod = Pod::U8;
    int extent = 1;
    uint32_t ts = 0;
    std::vector<int> members;   // compound: child properties in creation order
    uint32_t n = 0, first = 0, last = 0;
    bool scalarLike = true;
    uint64_t prevKey[2] = {0, 0};
    uint64_t prevBytes = 0;
    uint64_t prevRef = ogawa::kEmptyData;
    std::vector<uint64_t> blocks;  // scalar: one per stored sample; array: data, dims pairs
    uint64_t digest[2] = {0, 0};   // running content digest over the stored samples' keys
};
}  // namespace

struct OgawaArchiveWriter::Impl {
    std::string fileName;
    ogawa::Writer out;
    std::string archiveMeta;
    uint64_t versionRef = 0, libraryRef = 0;
    std::vector<WObject> objects;
    std::vector<WProperty> props;
    std::vector<double> tsPerSample, tsStart;  // stored samplings 1, 2, ...
    std::map<std::array<uint64_t, 4>, uint64_t> dedup;  // (bytes, pod, h1, h2) -> data ref
    std::vector<std::string> indexed;                    // indexed metadata 1..
    std::map<std::string, uint32_t> indexOf;
    size_t written = 0, shared = 0;
    bool closed = false;

    Impl(const std::filesystem::path& file, bool bypassPageCache)
        : fileName(file.string()), out(file, bypassPageCache) {}

    WProperty& prop(Handle h) {
        if (h < 0 || size_t(h) >= props.size())
            throw ValueError(fileName + ": invalid property handle " + std::to_string(h));
        return props[size_t(h)];
    }

    uint32_t metaIndex(const std::string& meta) {
        if (meta.empty()) return 0;
        auto it = indexOf.find(meta);
        if (it != indexOf.end()) return it->second;
        if (meta.size() > 255 || indexed.size() >= kMaxIndexedMeta) return kInlineMeta;
        indexed.push_back(meta);
        const uint32_t i = uint32_t(indexed.size());
        indexOf.emplace(meta, i);
        return i;
    }

    /// Appends a sample block [key][bytes], de-duplicated archive-wide by (bytes, POD, key).
    uint64_t writeSample(WProperty& p, const void* data, size_t bytes, const uint64_t key[2]) {
        if (p.kind == 2 && bytes == 0) return ogawa::kEmptyData;
        const std::array<uint64_t, 4> id{bytes, uint64_t(p.pod), key[0], key[1]};
        auto it = dedup.find(id);
        if (it != dedup.end()) {
            ++shared;
            return it->second;
        }
        uint8_t k[16];
        for (int i = 0; i < 8; ++i) {
            k[i] = uint8_t(key[0] >> (8 * i));
            k[8 + i] = uint8_t(key[1] >> (8 * i));
        }
        const void* parts[2] = {k, data};
        const size_t sizes[2] = {16, bytes};
        const uint64_t ref = out.addData(parts, sizes, 2);
        dedup.emplace(id, ref);
        ++written;
        return ref;
    }

    void store(WProperty& p, uint64_t ref, const uint64_t key[2]) {
        p.blocks.push_back(ref);
        if (p.kind == 2) p.blocks.push_back(ogawa::kEmptyData);  // rank 1: dims deduced
        const uint64_t chain[4] = {p.digest[0], p.digest[1], key[0], key[1]};
        murmur3x64_128(chain, sizeof chain, p.digest);
    }

    /// Alembic's change bookkeeping (as in ArchiveWriter): the first change sets `first`;
    /// repeats between the last change and a new change are stored as references to the
    /// previous block; repeats after the last change are never stored.
    void changed(WProperty& p, uint64_t ref, const uint64_t key[2]) {
        if (p.n > 0) {
            if (p.first == 0)
                p.first = p.n;
            else
                for (uint32_t i = p.last + 1; i < p.n; ++i) store(p, p.prevRef, p.prevKey);
        }
        store(p, ref, key);
        p.last = p.n;
        p.prevRef = ref;
        p.prevKey[0] = key[0];
        p.prevKey[1] = key[1];
    }

    void addSample(WProperty& p, const void* data, size_t bytes) {
        uint64_t key[2];
        murmur3x64_128(data, bytes, key);
        const bool same = p.n > 0 && bytes == p.prevBytes && key[0] == p.prevKey[0] &&
                          key[1] == p.prevKey[1];
        if (!same) {
            changed(p, writeSample(p, data, bytes, key), key);
            p.prevBytes = bytes;
        }
        ++p.n;
    }

    static size_t hintBytes(uint64_t maxValue, uint32_t* hint) {
        *hint = maxValue <= 0xff ? 0 : maxValue <= 0xffff ? 1 : 2;
        return size_t(1) << *hint;
    }

    /// The header of one property, appended to `hdr`.
    void header(const WProperty& p, std::vector<uint8_t>& hdr) {
        const uint32_t mi = metaIndex(p.meta);
        const bool inlineMeta = mi == kInlineMeta;
        uint64_t maxValue = std::max<uint64_t>(p.name.size(), inlineMeta ? p.meta.size() : 0);
        uint32_t info = 0;
        bool firstLast = false;
        if (p.kind != 0) {
            maxValue = std::max<uint64_t>({maxValue, p.n, p.first, p.last, p.ts});
            const uint32_t type = p.kind == 1 ? 1u : (p.scalarLike && p.n > 0 ? 3u : 2u);
            info |= type | (uint32_t(p.pod) << kPodShift) | (uint32_t(p.extent) << kExtentShift);
            if (p.ts != 0) info |= kHasTimeSampling;
            // Alembic 1.8 marks scalars and one-POD arrays homogenous (the reference files).
            if (p.kind == 1 || p.extent == 1) info |= kHomogenous;
            if (p.first == 0 && p.last == 0)
                info |= kConstant;
            else if (p.first != 1 || p.last + 1 != p.n)
                firstLast = true, info |= kNeedsFirstLast;
        }
        uint32_t hint = 0;
        const size_t fb = hintBytes(maxValue, &hint);
        info |= hint << kSizeHintShift;
        info |= mi << kMetaShift;
        put(hdr, info, 4);
        if (p.kind != 0) {
            put(hdr, p.n, fb);
            if (firstLast) {
                put(hdr, p.first, fb);
                put(hdr, p.last, fb);
            }
            if (p.ts != 0) put(hdr, p.ts, fb);
        }
        put(hdr, p.name.size(), fb);
        putText(hdr, p.name);
        if (inlineMeta) {
            put(hdr, p.meta.size(), fb);
            putText(hdr, p.meta);
        }
    }

    /// Writes a property's group (compounds: members first) and returns its reference;
    /// `digest` receives its content digest.
    uint64_t writeProperty(int index, uint64_t digest[2]) {
        WProperty& p = props[size_t(index)];
        if (p.kind != 0) {
            const uint64_t d[3] = {p.digest[0], p.digest[1], uint64_t(p.n) << 32 | p.last};
            murmur3x64_128(d, sizeof d, digest);
            return out.addGroup(p.blocks);
        }
        std::vector<uint64_t> kids;
        std::vector<uint8_t> hdr;
        std::vector<uint64_t> digests;
        for (int m : p.members) {
            uint64_t d[2];
            kids.push_back(writeProperty(m, d));
            header(props[size_t(m)], hdr);
            digests.push_back(d[0]);
            digests.push_back(d[1]);
        }
        std::vector<uint8_t> all(hdr);
        const auto* db = reinterpret_cast<const uint8_t*>(digests.data());
        all.insert(all.end(), db, db + digests.size() * 8);
        murmur3x64_128(all.data(), all.size(), digest);
        if (kids.empty()) return ogawa::kEmptyGroup;
        kids.push_back(out.addData(hdr.data(), hdr.size()));
        return out.addGroup(kids);
    }

    /// Writes an object's group (properties, then children) and returns its reference;
    /// `hashes` receives [properties digest, children digest] as stored by its parent.
    uint64_t writeObject(int index, uint64_t hashes[4]) {
        const WObject o = objects[size_t(index)];
        uint64_t propDigest[2] = {0, 0};
        const uint64_t propsRef =
            o.props >= 0 ? writeProperty(o.props, propDigest) : ogawa::kEmptyGroup;
        std::vector<uint64_t> kids{propsRef};
        std::vector<uint8_t> hdr;
        std::vector<uint64_t> childHashes;
        for (int c : o.children) {
            uint64_t h[4];
            kids.push_back(writeObject(c, h));
            const WObject& co = objects[size_t(c)];
            put(hdr, co.name.size(), 4);
            putText(hdr, co.name);
            const uint32_t mi = metaIndex(co.meta);
            put(hdr, mi, 1);
            if (mi == kInlineMeta) {
                put(hdr, co.meta.size(), 4);
                putText(hdr, co.meta);
            }
            childHashes.insert(childHashes.end(), h, h + 4);
        }
        uint64_t childDigest[2] = {0, 0};  // Alembic stores zeros for a leaf
        if (!childHashes.empty())
            murmur3x64_128(childHashes.data(), childHashes.size() * 8, childDigest);
        hashes[0] = propDigest[0];
        hashes[1] = propDigest[1];
        hashes[2] = childDigest[0];
        hashes[3] = childDigest[1];
        for (int i = 0; i < 4; ++i) put(hdr, hashes[i], 8);
        kids.push_back(out.addData(hdr.data(), hdr.size()));
        return out.addGroup(kids);
    }

    int addProperty(int kind, Handle compound, const std::string& name, Pod pod, int extent,
                    const std::string& meta, uint32_t ts) {
        WProperty& parent = prop(compound);
        if (parent.kind != 0)
            throw ValueError(fileName + ": " + parent.path + " is not a compound property");
        if (name.empty()) throw ValueError(fileName + ": a property needs a name (in " + parent.path + ")");
        for (int m : parent.members)
            if (props[size_t(m)].name == name)
                throw ValueError(fileName + ": property " + parent.path + "/" + name +
                                 " exists already");
        if (kind != 0 && (extent < 1 || extent > 255))
            throw ValueError(fileName + ": property " + name + ": extent " +
                             std::to_string(extent) + " is outside [1, 255]");
        if (ts > tsPerSample.size())
            throw ValueError(fileName + ": property " + name + ": time sampling " +
                             std::to_string(ts) + " does not exist");
        WProperty p;
        p.kind = kind;
        p.name = name;
        p.meta = meta;
        p.path = parent.path + "/" + name;
        p.pod = pod;
        p.extent = extent;
        p.ts = ts;
        props.push_back(std::move(p));
        const int h = int(props.size() - 1);
        props[size_t(compound)].members.push_back(h);
        return h;
    }
};

OgawaArchiveWriter::OgawaArchiveWriter(const std::filesystem::path& file,
                                       const std::string& archiveMeta, int32_t libraryVersion,
                                       bool bypassPageCache)
    : mImpl(std::make_unique<Impl>(file, bypassPageCache)) {
    Impl& m = *mImpl;
    m.archiveMeta = archiveMeta;
    const int32_t fileVersion = 0;
    m.versionRef = m.out.addData(&fileVersion, 4);
    m.libraryRef = m.out.addData(&libraryVersion, 4);
    WObject top;
    top.name = "ABC";
    top.path = "";
    m.objects.push_back(std::move(top));
}

OgawaArchiveWriter::~OgawaArchiveWriter() = default;

uint32_t OgawaArchiveWriter::addUniformTimeSampling(double timePerSample, double startTime) {
    if (!(std::isfinite(timePerSample) && timePerSample > 0) || !std::isfinite(startTime))
        throw ValueError(mImpl->fileName + ": a uniform time sampling needs a finite time per "
                         "sample > 0 s and a finite start time");
    mImpl->tsPerSample.push_back(timePerSample);
    mImpl->tsStart.push_back(startTime);
    return uint32_t(mImpl->tsPerSample.size());
}

OgawaArchiveWriter::Handle OgawaArchiveWriter::createObject(Handle parent, const std::string& name,
                                                            const std::string& meta) {
    Impl& m = *mImpl;
    if (parent < 0 || size_t(parent) >= m.objects.size())
        throw ValueError(m.fileName + ": invalid object handle " + std::to_string(parent));
    if (name.empty() || name.find('/') != std::string::npos)
        throw ValueError(m.fileName + ": invalid object name '" + name + "'");
    for (int c : m.objects[size_t(parent)].children)
        if (m.objects[size_t(c)].name == name)
            throw ValueError(m.fileName + ": object " + m.objects[size_t(parent)].path + "/" +
                             name + " exists already");
    WObject o;
    o.name = name;
    o.meta = meta;
    o.path = m.objects[size_t(parent)].path + "/" + name;
    m.objects.push_back(std::move(o));
    const int h = int(m.objects.size() - 1);
    m.objects[size_t(parent)].children.push_back(h);
    return h;
}

OgawaArchiveWriter::Handle OgawaArchiveWriter::properties(Handle object) {
    Impl& m = *mImpl;
    WObject& o = m.objects.at(size_t(object));
    if (o.props < 0) {
        WProperty c;
        c.kind = 0;
        c.path = o.path.empty() ? "" : o.path;
        m.props.push_back(std::move(c));
        m.objects[size_t(object)].props = int(m.props.size() - 1);
    }
    return m.objects[size_t(object)].props;
}

OgawaArchiveWriter::Handle OgawaArchiveWriter::createCompound(Handle parent, const std::string& name,
                                                              const std::string& meta) {
    return mImpl->addProperty(0, parent, name, Pod::U8, 0, meta, 0);
}

OgawaArchiveWriter::Handle OgawaArchiveWriter::createArray(Handle compound, const std::string& name,
                                                           Pod pod, int extent,
                                                           const std::string& meta, uint32_t ts) {
    return mImpl->addProperty(2, compound, name, pod, extent, meta, ts);
}

OgawaArchiveWriter::Handle OgawaArchiveWriter::createScalar(Handle compound,
                                                            const std::string& name, Pod pod,
                                                            int extent, const std::string& meta,
                                                            uint32_t ts) {
    return mImpl->addProperty(1, compound, name, pod, extent, meta, ts);
}

void OgawaArchiveWriter::setArraySample(Handle property, const void* data, size_t elements) {
    WProperty& p = mImpl->prop(property);
    if (p.kind != 2) throw ValueError(mImpl->fileName + ": " + p.path + " is not an array property");
    mImpl->addSample(p, data, elements * size_t(p.extent) * podBytes(p.pod));
    p.scalarLike = p.scalarLike && elements == 1;
}

void OgawaArchiveWriter::setScalarSample(Handle property, const void* data) {
    WProperty& p = mImpl->prop(property);
    if (p.kind != 1) throw ValueError(mImpl->fileName + ": " + p.path + " is not a scalar property");
    mImpl->addSample(p, data, size_t(p.extent) * podBytes(p.pod));
}

void OgawaArchiveWriter::repeatSample(Handle property) {
    WProperty& p = mImpl->prop(property);
    if (p.kind == 0 || p.n == 0)
        throw ValueError(mImpl->fileName + ": property " + p.path +
                         ": cannot repeat a sample before the first one");
    ++p.n;
}

uint32_t OgawaArchiveWriter::numSamples(Handle property) const {
    return mImpl->prop(property).n;
}

size_t OgawaArchiveWriter::blocksWritten() const { return mImpl->written; }
size_t OgawaArchiveWriter::blocksShared() const { return mImpl->shared; }

void OgawaArchiveWriter::close() {
    Impl& m = *mImpl;
    if (m.closed) return;
    uint64_t hashes[4];
    const uint64_t topRef = m.writeObject(0, hashes);

    std::vector<uint32_t> maxSamples(m.tsPerSample.size() + 1, 0);
    for (const auto& p : m.props)
        if (p.kind != 0) maxSamples[p.ts] = std::max(maxSamples[p.ts], p.n);
    std::vector<uint8_t> ts;
    auto putDouble = [&](double v) {
        uint64_t bits;
        std::memcpy(&bits, &v, 8);
        put(ts, bits, 8);
    };
    for (size_t i = 0; i < maxSamples.size(); ++i) {
        put(ts, maxSamples[i], 4);
        putDouble(i == 0 ? 1.0 : m.tsPerSample[i - 1]);
        put(ts, 1, 4);
        putDouble(i == 0 ? 0.0 : m.tsStart[i - 1]);
    }
    std::vector<uint8_t> im;
    for (const auto& s : m.indexed) {
        put(im, s.size(), 1);
        putText(im, s);
    }
    const uint64_t metaRef = m.out.addData(m.archiveMeta.data(), m.archiveMeta.size());
    const uint64_t tsRef = m.out.addData(ts.data(), ts.size());
    const uint64_t imRef = m.out.addData(im.data(), im.size());
    const uint64_t root =
        m.out.addGroup({m.versionRef, m.libraryRef, topRef, metaRef, tsRef, imRef});
    m.out.finish(root);
    m.closed = true;
}

}  // namespace hairsr::abc
