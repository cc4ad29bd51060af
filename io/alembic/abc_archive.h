// SPDX-License-Identifier: GPL-3.0-or-later
// The generic half of the Alembic-HDF5 writer: objects, compound / scalar / array properties,
// time samplings, MurmurHash3 sample keys, Alembic's first/last-changed-index bookkeeping with
// lazy hard-linked repeats, and archive-wide de-duplication of array samples keyed by
// (bytes, POD, digest). CurveCacheWriter builds the curves schema on top of it; tests use it
// to reproduce Alembic's reference pattern files. HDF5 stays inside abc_archive.cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

namespace hairsr::abc {

/// Alembic's plain-old-data enum (the value is stored in `.info` bits 2-5).
enum class Pod : uint8_t {
    Bool = 0, U8 = 1, I8 = 2, U16 = 3, I16 = 4, U32 = 5, I32 = 6, U64 = 7, I64 = 8,
    F16 = 9, F32 = 10, F64 = 11,
};
/// Bytes of one POD value.
size_t podBytes(Pod pod);

/// Word 0 of a property's `.info` and the words after it, decoded (see the layout doc §3.5).
struct PropertyInfo {
    int kind = 0;           ///< 0 compound, 1 scalar, 2 array
    bool scalarLike = false;
    Pod pod = Pod::U8;
    int extent = 0;
    uint32_t numSamples = 0, firstChanged = 0, lastChanged = 0, timeSampling = 0;
};
/// Decodes `.info` words; returns false when they are malformed (no words, extent 0, a bad
/// POD, a word count that fits no form). `hasSmp0` says whether `<name>.smp0` exists (the
/// one-sample forms leave numSamples out).
bool decodeInfo(const uint32_t* words, size_t count, bool hasSmp0, PropertyInfo& out);
/// Sample name inside `<name>.smpi`: "0001", ..., "9999", "10000", ...
std::string sampleName(uint32_t index);

/// Writes one archive. Handles are small integers returned by the create functions.
/// All functions throw IoError (naming the file) when HDF5 fails; the HDF5 error stack is
/// never printed. Not copyable.
class ArchiveWriter {
public:
    using Handle = int;

    /// Creates (truncates) `file`. `archiveMeta` is the /ABC `.prop.meta` text (not written
    /// when empty); `releaseVersion` goes to `abc_release_version`. `bypassPageCache`: large
    /// writes go around the page cache where the file system allows it (direct_write.h).
    ArchiveWriter(const std::filesystem::path& file, const std::string& archiveMeta,
                  int32_t releaseVersion = 10812, bool bypassPageCache = false);
    ArchiveWriter(const ArchiveWriter&) = delete;
    ArchiveWriter& operator=(const ArchiveWriter&) = delete;
    /// Closes the HDF5 file if close() did not run (the file is then incomplete).
    ~ArchiveWriter();

    /// Adds a uniform time sampling; returns its index (1, 2, ...).
    uint32_t addUniformTimeSampling(double timePerSample, double startTime);

    /// The archive's top object (/ABC).
    Handle top() const { return 0; }
    /// A child object of `parent` with object metadata `meta` (may be empty).
    Handle createObject(Handle parent, const std::string& name, const std::string& meta);
    /// The top compound (`.prop`) of an object; created on the first call.
    Handle properties(Handle object);
    Handle createCompound(Handle parentCompound, const std::string& name,
                          const std::string& meta);
    Handle createArray(Handle compound, const std::string& name, Pod pod, int extent,
                       const std::string& meta, uint32_t timeSampling);
    Handle createScalar(Handle compound, const std::string& name, Pod pod, int extent,
                        const std::string& meta, uint32_t timeSampling);

    /// Appends an array sample of `elements` elements (each `extent` PODs) from `data`.
    void setArraySample(Handle property, const void* data, size_t elements);
    /// Appends a scalar sample (`extent` PODs).
    void setScalarSample(Handle property, const void* data);
    /// Appends a sample the caller knows equals the previous one (no hashing).
    void repeatSample(Handle property);
    uint32_t numSamples(Handle property) const;

    /// Array samples written as datasets so far / as hard links.
    size_t datasetsWritten() const;
    size_t hardLinksWritten() const;

    /// Writes the `.info` of every scalar/array property and `abc_max_samples`, closes the
    /// file (H5Fclose). Idempotent.
    void close();

private:
    Handle addProperty(bool array, Handle compound, const std::string& name, Pod pod,
                       int extent, const std::string& meta, uint32_t timeSampling);
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace hairsr::abc
