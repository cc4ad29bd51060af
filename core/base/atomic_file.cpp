// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/base/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

#include "core/base/error.h"

namespace hairsr {

namespace {
std::atomic<int> gCounter{0};
}

AtomicFile::AtomicFile(std::filesystem::path target) : mTarget(std::move(target)) {
    std::filesystem::path dir = mTarget.parent_path();
    std::string name = "." + mTarget.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                       "-" + std::to_string(gCounter++);
    mTemp = dir.empty() ? std::filesystem::path(name) : dir / name;
}

AtomicFile::~AtomicFile() {
    if (!mCommitted) discard();
}

void AtomicFile::commit() {
    if (std::rename(mTemp.c_str(), mTarget.c_str()) != 0)
        throw IoError(mTarget.string() + ": cannot rename the finished temporary file " +
                      mTemp.string() + " onto it: " + std::strerror(errno));
    mCommitted = true;
}

void AtomicFile::discard() noexcept {
    std::error_code ec;
    std::filesystem::remove(mTemp, ec);
}

}  // namespace hairsr
