// SPDX-License-Identifier: GPL-3.0-or-later
// Bounds-checked little-endian binary input and atomic binary output for the curve formats.
// Every read states what it reads; a read past the end throws FormatError with the file name,
// the byte offset and that description, so readers never trust a count they have not checked
// against size().
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <type_traits>

#include "core/base/atomic_file.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "hairsr's curve formats assume a little-endian host"
#endif

namespace hairsr {

class BinaryReader {
public:
    /// Opens `path`; throws IoError when it is missing or cannot be read.
    explicit BinaryReader(const std::filesystem::path& path);
    BinaryReader(const BinaryReader&) = delete;
    BinaryReader& operator=(const BinaryReader&) = delete;
    ~BinaryReader();

    uint64_t size() const { return mSize; }
    uint64_t tell() const { return mPos; }
    uint64_t remaining() const { return mSize - mPos; }
    const std::string& name() const { return mName; }

    /// Throws FormatError unless `bytes` more bytes exist at the current offset.
    void require(uint64_t bytes, const std::string& what) const;
    /// Moves to `offset` (<= size()); throws FormatError otherwise.
    void seek(uint64_t offset, const std::string& what);
    /// Reads `bytes` bytes into `dst` after require().
    void read(void* dst, uint64_t bytes, const std::string& what);
    template <typename T>
    T value(const std::string& what) {
        static_assert(std::is_trivially_copyable_v<T>);
        T v;
        read(&v, sizeof v, what);
        return v;
    }
    /// FormatError "<file>: byte <offset>: <message>".
    [[noreturn]] void fail(const std::string& message, uint64_t offset) const;

private:
    std::string mName;
    std::FILE* mFp = nullptr;
    uint64_t mSize = 0;
    uint64_t mPos = 0;
};

/// Buffered binary output into an AtomicFile; nothing appears under the target name before
/// commit().
class BinaryWriter {
public:
    explicit BinaryWriter(const std::filesystem::path& target);
    BinaryWriter(const BinaryWriter&) = delete;
    BinaryWriter& operator=(const BinaryWriter&) = delete;
    ~BinaryWriter();

    void write(const void* data, size_t bytes);
    template <typename T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        write(&v, sizeof v);
    }
    void zeros(size_t bytes);
    uint64_t tell() const { return mWritten; }
    /// Flushes, closes and renames onto the target. Throws IoError.
    void commit();

private:
    void drain();
    AtomicFile mFile;
    std::FILE* mFp = nullptr;
    std::string mBuf;
    uint64_t mWritten = 0;
};

std::string formatBytes(uint64_t bytes);

}  // namespace hairsr
