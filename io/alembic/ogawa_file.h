// SPDX-License-Identifier: GPL-3.0-or-later
// The Ogawa container, Alembic's other back end (AbcCoreOgawa), at the byte level; private to
// io/alembic (layout: docs/formats.md, "Ogawa").
//
// An Ogawa file is a 16-byte header ("Ogawa", a frozen byte 0xff once the writer closed it,
// version bytes 0 1, the little-endian uint64 offset of the root group) followed by two kinds
// of blocks, each addressed by a uint64 reference:
//   group  [uint64 n][n uint64 child references]          (reference 0: the empty group)
//   data   [uint64 size][size bytes]                      (reference with bit 63 set;
//                                                          0x8000000000000000: empty data)
// Everything above that (objects, properties, samples) is ogawa_archive.h's business.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace hairsr::abc {
class DirectWriter;
}

namespace hairsr::abc::ogawa {

constexpr uint64_t kDataBit = 0x8000000000000000ull;
constexpr uint64_t kEmptyGroup = 0;
constexpr uint64_t kEmptyData = kDataBit;
constexpr size_t kHeaderBytes = 16;

inline bool isData(uint64_t ref) { return (ref & kDataBit) != 0; }

/// True when `bytes` (at least 5 of them) start with the Ogawa magic.
bool hasOgawaMagic(const void* bytes, size_t n);

/// Read-only, bounds-checked access to one Ogawa file (on disk or in memory). Every offset and
/// size read from the file is checked against the file size before use; failures throw
/// FormatError naming the file, the block and its offset. Thread-compatible: const methods
/// may run concurrently (pread on a file descriptor).
class Reader {
public:
    /// Opens `file`: IoError when it is missing, not a regular file or unreadable;
    /// FormatError when it is not a frozen (cleanly closed) Ogawa file of version 1.
    explicit Reader(const std::filesystem::path& file);
    /// Reads the bytes of a whole file already in memory (`name` for messages).
    Reader(std::string name, std::vector<uint8_t> bytes);
    Reader(const Reader&) = delete;
    Reader& operator=(const Reader&) = delete;
    ~Reader();

    const std::string& name() const { return mName; }
    uint64_t size() const { return mSize; }
    /// Reference of the root group.
    uint64_t root() const { return mRoot; }

    /// Child references of the group `ref` (empty for the empty group). `what` names the
    /// group in messages. Throws FormatError for a data reference or a group that does not
    /// fit in the file.
    std::vector<uint64_t> group(uint64_t ref, const std::string& what) const;
    /// Child `index` of the group `ref` (reads one reference, not the whole group); the count
    /// is checked against the file and `index` against the count.
    uint64_t groupChild(uint64_t ref, uint64_t index, const std::string& what) const;
    /// Children of the group `ref` (its count, checked against the file).
    uint64_t groupSize(uint64_t ref, const std::string& what) const;
    /// Byte count of the data block `ref` (0 for the empty data); checked to fit the file.
    uint64_t dataSize(uint64_t ref, const std::string& what) const;
    /// Copies `bytes` bytes starting `offset` bytes into the data block `ref`.
    void readData(uint64_t ref, uint64_t offset, uint64_t bytes, void* out,
                  const std::string& what) const;
    /// The whole data block, refused (FormatError) when larger than `maxBytes`.
    std::vector<uint8_t> data(uint64_t ref, uint64_t maxBytes, const std::string& what) const;

private:
    void readAt(uint64_t offset, uint64_t bytes, void* out, const std::string& what) const;
    [[noreturn]] void bad(const std::string& what) const;
    void openHeader();

    std::string mName;
    int mFd = -1;
    std::vector<uint8_t> mBytes;  // in-memory mode
    uint64_t mSize = 0, mRoot = 0;
};

/// Appends blocks to a new Ogawa file, in the order they are given (children before their
/// group, as Ogawa requires nothing else). finish() writes the root reference and the frozen
/// byte; until then the file reads as not frozen. Throws IoError naming the file when a
/// write fails.
class Writer {
public:
    /// Creates (truncates) `file`. `bypassPageCache`: large data blocks go around the page
    /// cache where the file system allows it (direct_write.h).
    explicit Writer(const std::filesystem::path& file, bool bypassPageCache = false);
    Writer(const Writer&) = delete;
    Writer& operator=(const Writer&) = delete;
    /// Closes the file if finish() did not run (it is then incomplete and not frozen).
    ~Writer();

    /// Writes one data block made of `parts` (concatenated); returns its reference, or
    /// kEmptyData (nothing written) when the total is 0 bytes.
    uint64_t addData(const void* const* parts, const size_t* sizes, size_t count);
    uint64_t addData(const void* bytes, size_t size) { return addData(&bytes, &size, 1); }
    /// Writes one group; returns its reference, or kEmptyGroup when `children` is empty.
    uint64_t addGroup(const std::vector<uint64_t>& children);
    /// Bytes written so far.
    uint64_t size() const { return mPos; }
    /// Points the header at `root`, sets the frozen byte, flushes and closes the file.
    void finish(uint64_t root);

private:
    void write(const void* bytes, size_t n);
    void writeAt(uint64_t offset, const void* bytes, size_t n);
    [[noreturn]] void fail(const std::string& what) const;

    std::string mName;
    std::FILE* mFile = nullptr;
    std::unique_ptr<DirectWriter> mDirect;  // large blocks, around the page cache
    uint64_t mPos = 0;
};

}  // namespace hairsr::abc::ogawa
