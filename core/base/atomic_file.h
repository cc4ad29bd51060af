// SPDX-License-Identifier: GPL-3.0-or-later
// Outputs are written to a temporary name beside the target and renamed when complete, so a
// failed or cancelled run never leaves a truncated file under the final name.
#pragma once

#include <filesystem>
#include <string>

namespace hairsr {

class AtomicFile {
public:
    /// Chooses a temporary path in the target's directory (`.NAME.tmp-PID-N.HOST`: this
    /// process's id, a per-process counter, the host name). Nothing is created yet; the writer
    /// creates `tempPath()` itself. First removes the stale temporary files of the same target
    /// (removeStaleTemporaries()): those a killed run (kill -9, a crash, a power cut) left.
    explicit AtomicFile(std::filesystem::path target);
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    /// Removes the temporary file unless commit() succeeded.
    ~AtomicFile();

    const std::filesystem::path& target() const { return mTarget; }
    const std::filesystem::path& tempPath() const { return mTemp; }
    /// Renames the temporary file onto the target. Throws IoError on failure.
    void commit();
    /// Removes the temporary file now (idempotent).
    void discard() noexcept;
    bool committed() const { return mCommitted; }

    /// Removes the temporary files of `target` (`.NAME.tmp-PID-N[.HOST]` in its directory)
    /// whose process no longer exists: written on this host (or with no host in the name) by
    /// a PID that kill(PID, 0) reports as gone. Files of live processes, of other hosts (a
    /// shared file system) and of other targets are never touched. Best effort: never throws.
    /// Returns how many files were removed.
    static int removeStaleTemporaries(const std::filesystem::path& target) noexcept;

private:
    std::filesystem::path mTarget;
    std::filesystem::path mTemp;
    bool mCommitted = false;
};

}  // namespace hairsr
