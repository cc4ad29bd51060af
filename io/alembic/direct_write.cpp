// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/alembic/direct_write.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace hairsr::abc {

namespace {
/// O_DIRECT wants the file offset, the length and the memory aligned to the device's logical
/// block; 4 KiB covers every block size in use.
constexpr uint64_t kAlign = 4096;
/// The bounce buffer: large enough that each write(2) moves megabytes.
constexpr size_t kBounceBytes = size_t(8) << 20;
}  // namespace

bool pwriteAll(int fd, const void* data, size_t n, uint64_t offset) noexcept {
    const auto* p = static_cast<const unsigned char*>(data);
    size_t done = 0;
    while (done < n) {
        const ssize_t w = ::pwrite(fd, p + done, n - done, off_t(offset + done));
        if (w < 0 && errno == EINTR) continue;
        if (w < 0) return false;
        if (w == 0) {
            errno = EIO;
            return false;
        }
        done += size_t(w);
    }
    return true;
}

DirectWriter::DirectWriter(int fd, bool enable) noexcept : mFd(fd), mEnabled(enable) {}

DirectWriter::~DirectWriter() {
    if (mDirectFd >= 0) ::close(mDirectFd);
    std::free(mBounce);
}

bool DirectWriter::openDirect() noexcept {
    if (mDirectFd >= 0) return true;
    if (!mEnabled) return false;
    mEnabled = false;  // until everything below holds
    // Never more access than the caller's descriptor has (a reopen could grant it).
    const int mode = ::fcntl(mFd, F_GETFL);
    if (mode < 0 || ((mode & O_ACCMODE) != O_WRONLY && (mode & O_ACCMODE) != O_RDWR)) return false;
    // The same open file again, by descriptor: no second look-up of a name that may have moved.
    char path[64];
    std::snprintf(path, sizeof path, "/proc/self/fd/%d", mFd);
    const int fd = ::open(path, O_WRONLY | O_DIRECT | O_CLOEXEC);
    if (fd < 0) return false;  // O_DIRECT refused (EINVAL) or no /proc: ordinary writes
    struct stat a, b;
    if (::fstat(mFd, &a) != 0 || ::fstat(fd, &b) != 0 || a.st_dev != b.st_dev ||
        a.st_ino != b.st_ino) {
        ::close(fd);
        return false;
    }
    void* mem = nullptr;
    if (::posix_memalign(&mem, kAlign, kBounceBytes) != 0) {
        ::close(fd);
        return false;
    }
    mBounce = static_cast<unsigned char*>(mem);
    mDirectFd = fd;
    mEnabled = true;
    return true;
}

bool DirectWriter::writeDirect(const unsigned char* data, size_t n, uint64_t offset) noexcept {
    size_t done = 0;
    while (done < n) {
        const size_t chunk = std::min(kBounceBytes, n - done);
        std::memcpy(mBounce, data + done, chunk);
        const ssize_t w = ::pwrite(mDirectFd, mBounce, chunk, off_t(offset + done));
        if (w < 0 && errno == EINTR) continue;
        if (w == ssize_t(chunk)) {
            done += chunk;
            mDirectBytes += chunk;
            continue;
        }
        if (w < 0 && errno != EINVAL) return false;
        // EINVAL (a block size above 4 KiB) or a short write: the rest the ordinary way, and
        // no more O_DIRECT for this file.
        if (w > 0) {
            done += size_t(w);
            mDirectBytes += uint64_t(w);
        }
        mEnabled = false;
        return pwriteAll(mFd, data + done, n - done, offset + done);
    }
    return true;
}

bool DirectWriter::writeAt(const void* data, size_t n, uint64_t offset) noexcept {
    if (!mEnabled || n < kMinDirectBytes) return pwriteAll(mFd, data, n, offset);
    const uint64_t begin = (offset + kAlign - 1) / kAlign * kAlign;
    const uint64_t end = (offset + n) / kAlign * kAlign;
    if (end <= begin || !openDirect()) return pwriteAll(mFd, data, n, offset);
    const auto* p = static_cast<const unsigned char*>(data);
    const size_t head = size_t(begin - offset);
    const size_t tail = size_t(offset + n - end);
    // The partial pages at both ends go through the page cache; the whole pages between
    // them do not, and no page is written both ways.
    if (head && !pwriteAll(mFd, p, head, offset)) return false;
    if (!writeDirect(p + head, size_t(end - begin), begin)) return false;
    return !tail || pwriteAll(mFd, p + (end - offset), tail, end);
}

}  // namespace hairsr::abc
