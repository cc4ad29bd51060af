// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/curves/binary_io.h"

#include <cerrno>
#include <cstring>
#include <sys/stat.h>

#include "core/base/error.h"
#include "core/base/input_file.h"

namespace hairsr {

BinaryReader::BinaryReader(const std::filesystem::path& path) : mName(path.string()) {
    // Refuses FIFOs, devices, directories, symlink loops and unreadable files with a message
    // that names the file (a FIFO is never opened in blocking mode).
    mFp = openInputFile(path, "", &mSize);
}

BinaryReader::~BinaryReader() {
    if (mFp) std::fclose(mFp);
}

std::string formatBytes(uint64_t bytes) { return std::to_string(bytes) + " bytes"; }

void BinaryReader::fail(const std::string& message, uint64_t offset) const {
    throw FormatError(mName + ": byte " + std::to_string(offset) + ": " + message);
}

void BinaryReader::require(uint64_t bytes, const std::string& what) const {
    if (bytes > remaining())
        fail("truncated: " + what + " needs " + formatBytes(bytes) + " but only " +
                 formatBytes(remaining()) + " remain (the file has " + formatBytes(mSize) + ")",
             mPos);
}

void BinaryReader::seek(uint64_t offset, const std::string& what) {
    if (offset > mSize)
        fail(what + " lies at byte " + std::to_string(offset) + ", past the end of the file (" +
                 formatBytes(mSize) + ")",
             mPos);
    if (::fseeko(mFp, off_t(offset), SEEK_SET) != 0)
        throw IoError(mName + ": cannot seek to byte " + std::to_string(offset));
    mPos = offset;
}

void BinaryReader::read(void* dst, uint64_t bytes, const std::string& what) {
    require(bytes, what);
    if (bytes == 0) return;
    if (std::fread(dst, 1, size_t(bytes), mFp) != bytes)
        throw IoError(mName + ": read error at byte " + std::to_string(mPos) + " (" + what +
                      "): the file changed or the device failed");
    mPos += bytes;
}

BinaryWriter::BinaryWriter(const std::filesystem::path& target) : mFile(target) {
    mFp = std::fopen(mFile.tempPath().c_str(), "wb");
    if (!mFp)
        throw IoError(target.string() + ": cannot create the temporary file " +
                      mFile.tempPath().string() + ": " + std::strerror(errno));
    mBuf.reserve(1 << 20);
}

BinaryWriter::~BinaryWriter() {
    if (mFp) std::fclose(mFp);
}

void BinaryWriter::write(const void* data, size_t bytes) {
    mBuf.append(static_cast<const char*>(data), bytes);
    mWritten += bytes;
    if (mBuf.size() >= (1 << 20)) drain();
}

void BinaryWriter::zeros(size_t bytes) {
    mBuf.append(bytes, '\0');
    mWritten += bytes;
    if (mBuf.size() >= (1 << 20)) drain();
}

void BinaryWriter::drain() {
    if (mBuf.empty()) return;
    if (std::fwrite(mBuf.data(), 1, mBuf.size(), mFp) != mBuf.size())
        throw IoError(mFile.target().string() + ": writing failed: " + std::strerror(errno));
    mBuf.clear();
}

void BinaryWriter::commit() {
    drain();
    int rc = std::fclose(mFp);
    mFp = nullptr;
    if (rc != 0)
        throw IoError(mFile.target().string() + ": writing failed: " + std::strerror(errno));
    mFile.commit();
}

}  // namespace hairsr
