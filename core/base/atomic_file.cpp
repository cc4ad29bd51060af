// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/base/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <sys/types.h>
#include <unistd.h>

#include "core/base/error.h"

namespace hairsr {

namespace {
std::atomic<int> gCounter{0};

/// This host's name, reduced to characters that are safe in a file name ("" if unknown).
const std::string& hostName() {
    static const std::string name = [] {
        char buf[256] = {0};
        if (::gethostname(buf, sizeof buf - 1) != 0) return std::string();
        std::string s;
        for (const char* p = buf; *p && s.size() < 64; ++p) {
            const char c = *p;
            const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                            (c >= '0' && c <= '9') || c == '-' || c == '_';
            s += ok ? c : '_';
        }
        return s;
    }();
    return name;
}

/// Parses the decimal digits at `s[pos...]`; returns false when there are none or too many.
bool digits(const std::string& s, size_t& pos, long long& value) {
    const size_t start = pos;
    value = 0;
    while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9' && pos - start < 18)
        value = value * 10 + (s[pos++] - '0');
    return pos > start && (pos == s.size() || s[pos] < '0' || s[pos] > '9');
}
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target) : mTarget(std::move(target)) {
    removeStaleTemporaries(mTarget);
    std::filesystem::path dir = mTarget.parent_path();
    std::string name = "." + mTarget.filename().string() + ".tmp-" + std::to_string(::getpid()) +
                       "-" + std::to_string(gCounter++);
    if (!hostName().empty()) name += "." + hostName();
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

int AtomicFile::removeStaleTemporaries(const std::filesystem::path& target) noexcept {
    int removed = 0;
    try {
        const std::string stem = "." + target.filename().string() + ".tmp-";
        if (target.filename().empty()) return 0;
        std::filesystem::path dir = target.parent_path();
        if (dir.empty()) dir = ".";
        std::error_code ec;
        std::filesystem::directory_iterator it(dir, ec), end;
        for (; !ec && it != end; it.increment(ec)) {
            const std::string name = it->path().filename().string();
            if (name.size() <= stem.size() || name.compare(0, stem.size(), stem) != 0) continue;
            size_t pos = stem.size();
            long long pid = 0, counter = 0;
            if (!digits(name, pos, pid) || pos >= name.size() || name[pos] != '-') continue;
            ++pos;
            if (!digits(name, pos, counter)) continue;
            if (pos < name.size()) {  // ".HOST": only this host's processes can be checked
                if (name[pos] != '.' || name.compare(pos + 1, std::string::npos, hostName()) != 0)
                    continue;
            }
            if (pid <= 0 || pid > 0x7fffffffLL || pid == ::getpid()) continue;
            if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours)
            std::error_code rec;
            std::error_code tec;
            if (!std::filesystem::is_regular_file(it->symlink_status(tec))) continue;
            if (std::filesystem::remove(it->path(), rec)) ++removed;
        }
    } catch (...) {
        // Best effort: a directory that cannot be listed is left alone.
    }
    return removed;
}

}  // namespace hairsr
