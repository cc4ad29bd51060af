// SPDX-License-Identifier: GPL-3.0-or-later
// Large writes around the page cache (O_DIRECT) for both cache back ends.
//
// A dense frame is tens of megabytes written once and not read back by the bake. Written
// through the page cache, the kernel copies every byte into it (about 1.3 s of CPU per GB
// measured on the 2-core development VM with dd, against 0.09 s with O_DIRECT), and that copy
// competes with the frame loop for the same cores. DirectWriter sends the page-aligned middle
// of each large write through a second descriptor opened with O_DIRECT (through an aligned
// bounce buffer, since the caller's memory is not aligned); the unaligned ends and every small
// write go through the ordinary descriptor. Where the file system refuses O_DIRECT (tmpfs, some
// network mounts) it falls back to ordinary writes, and the file comes out the same either way.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hairsr::abc {

class DirectWriter {
public:
    /// Writes of at least this many bytes take the O_DIRECT path.
    static constexpr size_t kMinDirectBytes = size_t(1) << 20;

    /// `fd` is the file open for writing; it is not owned and must outlive this object.
    /// `enable` false: every write is an ordinary pwrite(2).
    DirectWriter(int fd, bool enable) noexcept;
    ~DirectWriter();
    DirectWriter(const DirectWriter&) = delete;
    DirectWriter& operator=(const DirectWriter&) = delete;

    /// Writes all `n` bytes of `data` at `offset` (the file offset of `fd` is not moved).
    /// Returns false with errno set when a write fails.
    bool writeAt(const void* data, size_t n, uint64_t offset) noexcept;

    /// Bytes written so far around the page cache.
    uint64_t directBytes() const noexcept { return mDirectBytes; }
    /// Whether large writes may still go around the page cache (false once it was refused).
    bool directEnabled() const noexcept { return mEnabled; }

private:
    bool openDirect() noexcept;
    bool writeDirect(const unsigned char* data, size_t n, uint64_t offset) noexcept;

    int mFd;
    bool mEnabled;
    int mDirectFd = -1;
    unsigned char* mBounce = nullptr;
    uint64_t mDirectBytes = 0;
};

/// pwrite(2) of all `n` bytes, retried on EINTR and short writes; false with errno set.
bool pwriteAll(int fd, const void* data, size_t n, uint64_t offset) noexcept;

}  // namespace hairsr::abc
