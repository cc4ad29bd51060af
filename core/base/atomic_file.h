// SPDX-License-Identifier: GPL-3.0-or-later
// Outputs are written to a temporary name beside the target and renamed when complete, so a
// failed or cancelled run never leaves a truncated file under the final name.
#pragma once

#include <filesystem>
#include <string>

namespace hairsr {

class AtomicFile {
public:
    /// Chooses a temporary path in the target's directory (`.NAME.tmp-PID-N`). Nothing is
    /// created yet; the writer creates `tempPath()` itself.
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

private:
    std::filesystem::path mTarget;
    std::filesystem::path mTemp;
    bool mCommitted = false;
};

}  // namespace hairsr
