// SPDX-License-Identifier: GPL-3.0-or-later
// Alembic archives on the Ogawa container (AbcCoreOgawa, Ogawa file version 0 written by
// Alembic 1.8): objects, compound / scalar / array properties, time samplings and indexed
// metadata, read and written by hairsr's own small codec (no Alembic library is packaged for
// Debian 12). Private to io/alembic; the layout is described in docs/formats.md ("Ogawa").
//
// Root group: [data int32 0 (file version), data int32 library version (10812 = 1.8.12),
//   group top object, data archive metadata, data time samplings, data indexed metadata].
// Object group: [group top compound, child object groups..., data child headers + 32 bytes
//   of hashes]. Compound group: [child property groups..., data property headers].
// Scalar property group: one data per stored sample, [16-byte key][values]. Array property
// group: two per stored sample, [16-byte key][values] and its dimensions (empty: rank 1).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "io/alembic/abc_archive.h"
#include "io/alembic/ogawa_file.h"

namespace hairsr::abc {

/// Alembic's POD enum extends past Pod::F64 with string (12) and wstring (13): readable
/// headers, unreadable samples here.
constexpr int kPodString = 12, kPodWstring = 13;

/// A property header as Ogawa stores it.
struct OgawaProperty {
    std::string name, meta;
    std::string path;        ///< for messages: "/hair/dense/.geom/P"
    int kind = 0;            ///< 0 compound, 1 scalar, 2 array
    bool scalarLike = false, homogenous = false;
    int pod = 0;             ///< POD code 0..13 (Pod, then string, wstring)
    int extent = 0;
    uint32_t numSamples = 0, firstChanged = 0, lastChanged = 0, timeSampling = 0;
    uint64_t group = 0;      ///< reference of the property's group

    /// Samples the group stores (the first/last-changed rule of the layout doc, section 3.5).
    uint32_t storedSamples() const;
    /// The stored sample that sample `index` (< numSamples) reads.
    uint32_t storedIndex(uint32_t index) const;
};

struct OgawaObject {
    std::string name, path, meta;  ///< path "/" for the top object
    uint64_t group = 0;
};

struct OgawaTimeSampling {
    uint32_t maxSamples = 0;
    double timePerCycle = 1.0;   ///< Alembic's acyclic marker is DBL_MAX / 32
    std::vector<double> times;   ///< the stored times (uniform: the start time)
    bool acyclic() const;
    bool uniform() const { return !acyclic() && times.size() == 1; }
};

/// Reads the structure of an Ogawa archive on demand. Every count and offset is checked
/// against the file (ogawa::Reader); object and property trees are never walked recursively
/// here (callers walk them with their own depth limit). Throws FormatError naming the file and
/// the object or property.
class OgawaArchiveReader {
public:
    explicit OgawaArchiveReader(std::shared_ptr<const ogawa::Reader> file);

    const std::string& fileName() const { return mFile->name(); }
    uint64_t fileSize() const { return mFile->size(); }
    int32_t fileVersion() const { return mFileVersion; }
    int32_t libraryVersion() const { return mLibraryVersion; }
    const std::string& archiveMeta() const { return mArchiveMeta; }
    /// [0] is the identity sampling Alembic always stores first.
    const std::vector<OgawaTimeSampling>& timeSamplings() const { return mTimeSamplings; }

    OgawaObject top() const;
    std::vector<OgawaObject> children(const OgawaObject& object) const;
    /// The properties of an object's top compound, or of a compound property.
    std::vector<OgawaProperty> properties(const OgawaObject& object) const;
    std::vector<OgawaProperty> properties(const OgawaProperty& compound) const;

    /// Copies scalar sample `index` (extent x POD bytes) into `out`.
    void readScalar(const OgawaProperty& p, uint32_t index, void* out) const;
    /// Elements (each `extent` PODs) of array sample `index`.
    uint64_t arrayElements(const OgawaProperty& p, uint32_t index) const;
    /// Copies array sample `index` into `out`, which holds `elements` x extent PODs; throws
    /// FormatError when the sample holds a different count.
    void readArray(const OgawaProperty& p, uint32_t index, void* out, uint64_t elements) const;
    /// The 16-byte key stored before sample `index` (all zero for an empty array sample).
    std::array<uint8_t, 16> sampleKey(const OgawaProperty& p, uint32_t index) const;
    /// File offset of sample `index`'s data block (0 for empty): equal offsets are shared
    /// (de-duplicated) samples.
    uint64_t sampleRef(const OgawaProperty& p, uint32_t index) const;

private:
    std::vector<OgawaProperty> readHeaders(uint64_t compoundGroup, const std::string& path) const;
    uint64_t sampleData(const OgawaProperty& p, uint32_t index, bool dims) const;
    [[noreturn]] void bad(const std::string& what) const;

    std::shared_ptr<const ogawa::Reader> mFile;
    std::vector<uint64_t> mRoot;
    int32_t mFileVersion = 0, mLibraryVersion = 0;
    std::string mArchiveMeta;
    std::vector<OgawaTimeSampling> mTimeSamplings;
    std::vector<std::string> mIndexedMeta;  // [0] is the empty metadata
};

/// Writes an Alembic archive on Ogawa with the interface of ArchiveWriter (abc_archive.h):
/// samples stream to the file as they are set (repeats and identical samples anywhere in the
/// archive share one data block, as Alembic does it); the property and object headers, time
/// samplings and metadata are written by close(). Memory: per property one reference per
/// stored sample, plus one map entry per distinct sample. Throws IoError naming the file.
class OgawaArchiveWriter {
public:
    using Handle = int;

    /// `bypassPageCache`: large writes go around the page cache where the file system allows
    /// it (direct_write.h).
    OgawaArchiveWriter(const std::filesystem::path& file, const std::string& archiveMeta,
                       int32_t libraryVersion = 10812, bool bypassPageCache = false);
    OgawaArchiveWriter(const OgawaArchiveWriter&) = delete;
    OgawaArchiveWriter& operator=(const OgawaArchiveWriter&) = delete;
    ~OgawaArchiveWriter();

    uint32_t addUniformTimeSampling(double timePerSample, double startTime);
    Handle top() const { return 0; }
    Handle createObject(Handle parent, const std::string& name, const std::string& meta);
    Handle properties(Handle object);
    Handle createCompound(Handle parentCompound, const std::string& name,
                          const std::string& meta);
    Handle createArray(Handle compound, const std::string& name, Pod pod, int extent,
                       const std::string& meta, uint32_t timeSampling);
    Handle createScalar(Handle compound, const std::string& name, Pod pod, int extent,
                        const std::string& meta, uint32_t timeSampling);
    void setArraySample(Handle property, const void* data, size_t elements);
    void setScalarSample(Handle property, const void* data);
    void repeatSample(Handle property);
    uint32_t numSamples(Handle property) const;
    /// Sample data blocks written / samples that reused an earlier block.
    size_t blocksWritten() const;
    size_t blocksShared() const;
    /// Writes the headers, time samplings and metadata and freezes the file. Idempotent.
    void close();

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

/// Alembic metadata text ("k=v;k=v") as a map; items without '=' are skipped.
std::map<std::string, std::string> parseMetadata(const std::string& text);

}  // namespace hairsr::abc
