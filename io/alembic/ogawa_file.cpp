// SPDX-License-Identifier: GPL-3.0-or-later
// The Ogawa container: bounds-checked block reader and append-only block writer.
#include "io/alembic/ogawa_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/base/error.h"
#include "io/alembic/direct_write.h"

namespace hairsr::abc::ogawa {

namespace {
constexpr uint8_t kMagic[5] = {'O', 'g', 'a', 'w', 'a'};
constexpr uint8_t kFrozen = 0xff;
constexpr uint8_t kVersion[2] = {0, 1};

std::string hex(uint64_t v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%llx", static_cast<unsigned long long>(v));
    return buf;
}

uint64_t le64(const uint8_t* b) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | b[i];
    return v;
}

void putLe64(uint8_t* b, uint64_t v) {
    for (int i = 0; i < 8; ++i) b[i] = uint8_t(v >> (8 * i));
}
}  // namespace

bool hasOgawaMagic(const void* bytes, size_t n) {
    return n >= sizeof kMagic && std::memcmp(bytes, kMagic, sizeof kMagic) == 0;
}

// ---------------------------------------------------------------------------------------------
// Reader

Reader::Reader(const std::filesystem::path& file) : mName(file.string()) {
    // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused just below);
    // reads of regular files ignore the flag.
    mFd = ::open(mName.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (mFd < 0) throw IoError(mName + ": cannot open for reading: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(mFd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(mFd);
        mFd = -1;
        throw IoError(mName + ": not a regular file (an Ogawa archive must be one)");
    }
    mSize = uint64_t(st.st_size);
    try {
        openHeader();
    } catch (...) {
        ::close(mFd);
        mFd = -1;
        throw;
    }
}

Reader::Reader(std::string name, std::vector<uint8_t> bytes)
    : mName(std::move(name)), mBytes(std::move(bytes)), mSize(mBytes.size()) {
    openHeader();
}

Reader::~Reader() {
    if (mFd >= 0) ::close(mFd);
}

void Reader::bad(const std::string& what) const { throw FormatError(mName + ": " + what); }

void Reader::openHeader() {
    if (mSize < kHeaderBytes)
        bad("too short to be an Ogawa archive (" + std::to_string(mSize) + " bytes)");
    uint8_t h[kHeaderBytes];
    readAt(0, kHeaderBytes, h, "the header");
    if (!hasOgawaMagic(h, sizeof h)) bad("not an Ogawa archive (no \"Ogawa\" magic)");
    if (h[5] != kFrozen)
        bad("the Ogawa archive was not closed by its writer (frozen byte " +
            std::to_string(h[5]) + ", not 255): it is incomplete");
    if (h[6] != kVersion[0] || h[7] != kVersion[1])
        bad("unsupported Ogawa version " + std::to_string(h[6]) + "." + std::to_string(h[7]) +
            " (only 0.1 is known)");
    mRoot = le64(h + 8);
    if (isData(mRoot) || mRoot == kEmptyGroup)
        bad("the header's root reference " + hex(mRoot) + " is not a group");
}

void Reader::readAt(uint64_t offset, uint64_t bytes, void* out, const std::string& what) const {
    if (offset > mSize || bytes > mSize - offset)
        bad(what + ": " + std::to_string(bytes) + " bytes at offset " + std::to_string(offset) +
            " run past the end of the " + std::to_string(mSize) + "-byte file");
    if (bytes == 0) return;
    if (mFd < 0) {
        std::memcpy(out, mBytes.data() + offset, size_t(bytes));
        return;
    }
    auto* dst = static_cast<uint8_t*>(out);
    uint64_t done = 0;
    while (done < bytes) {
        const size_t chunk = size_t(std::min<uint64_t>(bytes - done, 1ull << 30));
        const ssize_t got = ::pread(mFd, dst + done, chunk, off_t(offset + done));
        if (got < 0 && errno == EINTR) continue;
        if (got <= 0)
            throw IoError(mName + ": " + what + ": read failed at offset " +
                          std::to_string(offset + done) +
                          (got < 0 ? std::string(": ") + std::strerror(errno)
                                   : std::string(": the file shrank while being read")));
        done += uint64_t(got);
    }
}

uint64_t Reader::groupSize(uint64_t ref, const std::string& what) const {
    if (isData(ref)) bad(what + ": expected a group, found a data reference " + hex(ref));
    if (ref == kEmptyGroup) return 0;
    uint8_t b[8];
    readAt(ref, 8, b, what + " (group at " + std::to_string(ref) + ")");
    const uint64_t n = le64(b);
    // The children must fit between the count and the end of the file: this bounds every
    // allocation made from the count by the file size.
    if (n > (mSize - ref - 8) / 8)
        bad(what + ": the group at offset " + std::to_string(ref) + " claims " +
            std::to_string(n) + " children, more than the file can hold");
    return n;
}

uint64_t Reader::groupChild(uint64_t ref, uint64_t index, const std::string& what) const {
    const uint64_t n = groupSize(ref, what);
    if (index >= n)
        bad(what + ": child " + std::to_string(index) + " of a group of " + std::to_string(n));
    uint8_t b[8];
    readAt(ref + 8 + 8 * index, 8, b, what);
    return le64(b);
}

std::vector<uint64_t> Reader::group(uint64_t ref, const std::string& what) const {
    const uint64_t n = groupSize(ref, what);
    if (n == 0) return {};
    std::vector<uint8_t> raw(size_t(n) * 8);
    readAt(ref + 8, n * 8, raw.data(), what);
    std::vector<uint64_t> out(static_cast<size_t>(n));
    for (size_t i = 0; i < out.size(); ++i) out[i] = le64(raw.data() + 8 * i);
    return out;
}

uint64_t Reader::dataSize(uint64_t ref, const std::string& what) const {
    if (!isData(ref)) bad(what + ": expected data, found a group reference " + hex(ref));
    const uint64_t pos = ref & ~kDataBit;
    if (pos == 0) return 0;
    uint8_t b[8];
    readAt(pos, 8, b, what + " (data at " + std::to_string(pos) + ")");
    const uint64_t n = le64(b);
    if (n > mSize - pos - 8)
        bad(what + ": the data block at offset " + std::to_string(pos) + " claims " +
            std::to_string(n) + " bytes, more than the file holds after it");
    return n;
}

void Reader::readData(uint64_t ref, uint64_t offset, uint64_t bytes, void* out,
                      const std::string& what) const {
    const uint64_t n = dataSize(ref, what);
    if (offset > n || bytes > n - offset)
        bad(what + ": asked for " + std::to_string(bytes) + " bytes at " +
            std::to_string(offset) + " of a " + std::to_string(n) + "-byte data block");
    readAt((ref & ~kDataBit) + 8 + offset, bytes, out, what);
}

std::vector<uint8_t> Reader::data(uint64_t ref, uint64_t maxBytes, const std::string& what) const {
    const uint64_t n = dataSize(ref, what);
    if (n > maxBytes)
        bad(what + ": " + std::to_string(n) + " bytes, more than the " +
            std::to_string(maxBytes) + " such a block may hold");
    std::vector<uint8_t> out(static_cast<size_t>(n));
    if (n) readAt((ref & ~kDataBit) + 8, n, out.data(), what);
    return out;
}

// ---------------------------------------------------------------------------------------------
// Writer

Writer::Writer(const std::filesystem::path& file, bool bypassPageCache) : mName(file.string()) {
    mFile = std::fopen(mName.c_str(), "wb");
    if (!mFile) throw IoError(mName + ": cannot create: " + std::strerror(errno));
    mDirect = std::make_unique<DirectWriter>(fileno(mFile), bypassPageCache);
    // Sample blocks are large and written once: a big buffer keeps the syscalls few.
    std::setvbuf(mFile, nullptr, _IOFBF, 1 << 20);
    uint8_t h[kHeaderBytes] = {};
    std::memcpy(h, kMagic, sizeof kMagic);
    h[5] = 0;  // not frozen until finish()
    h[6] = kVersion[0];
    h[7] = kVersion[1];
    write(h, sizeof h);
}

Writer::~Writer() {
    mDirect.reset();  // before the descriptor it writes through
    if (mFile) std::fclose(mFile);
}

void Writer::fail(const std::string& what) const {
    throw IoError(mName + ": " + what + ": " + std::strerror(errno));
}

void Writer::write(const void* bytes, size_t n) {
    if (n == 0) return;
    if (!mFile) throw IoError(mName + ": write after the archive was closed");
    if (n >= DirectWriter::kMinDirectBytes && mDirect->directEnabled()) {
        // A sample block: what the stream holds first, then the block at its offset, and the
        // stream moved past it.
        if (std::fflush(mFile) != 0) fail("write failed at offset " + std::to_string(mPos));
        if (!mDirect->writeAt(bytes, n, mPos)) fail("write failed at offset " + std::to_string(mPos));
        if (std::fseek(mFile, long(mPos + n), SEEK_SET) != 0)
            fail("seek failed at offset " + std::to_string(mPos + n));
    } else if (std::fwrite(bytes, 1, n, mFile) != n) {
        fail("write failed at offset " + std::to_string(mPos));
    }
    mPos += n;
}

void Writer::writeAt(uint64_t offset, const void* bytes, size_t n) {
    if (std::fseek(mFile, long(offset), SEEK_SET) != 0 || std::fwrite(bytes, 1, n, mFile) != n)
        fail("rewriting the header failed");
}

uint64_t Writer::addData(const void* const* parts, const size_t* sizes, size_t count) {
    uint64_t total = 0;
    for (size_t i = 0; i < count; ++i) total += sizes[i];
    if (total == 0) return kEmptyData;
    const uint64_t at = mPos;
    uint8_t b[8];
    putLe64(b, total);
    write(b, 8);
    for (size_t i = 0; i < count; ++i) write(parts[i], sizes[i]);
    return at | kDataBit;
}

uint64_t Writer::addGroup(const std::vector<uint64_t>& children) {
    if (children.empty()) return kEmptyGroup;
    const uint64_t at = mPos;
    std::vector<uint8_t> b(8 * (children.size() + 1));
    putLe64(b.data(), children.size());
    for (size_t i = 0; i < children.size(); ++i) putLe64(b.data() + 8 * (i + 1), children[i]);
    write(b.data(), b.size());
    return at;
}

void Writer::finish(uint64_t root) {
    if (!mFile) return;
    uint8_t b[8];
    putLe64(b, root);
    writeAt(8, b, 8);
    const uint8_t frozen = kFrozen;
    writeAt(5, &frozen, 1);
    if (std::fflush(mFile) != 0) fail("flush failed");
    mDirect.reset();
    std::FILE* f = mFile;
    mFile = nullptr;
    if (std::fclose(f) != 0) fail("close failed");
}

}  // namespace hairsr::abc::ogawa
