// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/base/input_file.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/base/error.h"

namespace hairsr {

namespace {

std::string prefix(const std::filesystem::path& path, const std::string& what) {
    return path.string() + ": " + (what.empty() ? std::string() : what + ": ");
}

/// The reason a path cannot be opened, from errno of stat(2) / open(2).
std::string reason(int err) {
    switch (err) {
    case ENOENT: return "no such file";
    case ENOTDIR: return "a component of the path is not a directory";
    case ELOOP: return "too many levels of symbolic links (a symlink loop?)";
    case EACCES: return "permission denied (cannot read it)";
    case ENAMETOOLONG: return "the path is too long";
    default: return std::strerror(err);
    }
}

/// Empty when `st` describes a regular file, else what it is instead.
std::string notRegular(const struct stat& st) {
    if (S_ISREG(st.st_mode)) return {};
    if (S_ISDIR(st.st_mode)) return "is a directory, not a file";
    if (S_ISFIFO(st.st_mode)) return "is a FIFO (named pipe), not a regular file";
    if (S_ISSOCK(st.st_mode)) return "is a socket, not a regular file";
    if (S_ISCHR(st.st_mode)) return "is a character device, not a regular file";
    if (S_ISBLK(st.st_mode)) return "is a block device, not a regular file";
    return "is not a regular file";
}

}  // namespace

uint64_t checkInputFile(const std::filesystem::path& path, const std::string& what) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) throw IoError(prefix(path, what) + reason(errno));
    const std::string bad = notRegular(st);
    if (!bad.empty()) throw IoError(prefix(path, what) + bad);
    if (::access(path.c_str(), R_OK) != 0) throw IoError(prefix(path, what) + reason(errno));
    return uint64_t(st.st_size);
}

std::FILE* openInputFile(const std::filesystem::path& path, const std::string& what,
                         uint64_t* size) {
    checkInputFile(path, what);
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw IoError(prefix(path, what) + "cannot be opened for reading: " + reason(errno));
    struct stat st;
    if (::fstat(fd, &st) != 0) {
        const int err = errno;
        ::close(fd);
        throw IoError(prefix(path, what) + "cannot tell its size: " + std::strerror(err));
    }
    const std::string bad = notRegular(st);
    if (!bad.empty()) {
        ::close(fd);
        throw IoError(prefix(path, what) + bad);
    }
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
    std::FILE* fp = ::fdopen(fd, "rb");
    if (!fp) {
        const int err = errno;
        ::close(fd);
        throw IoError(prefix(path, what) + "cannot be opened for reading: " + std::strerror(err));
    }
    if (size) *size = uint64_t(st.st_size);
    return fp;
}

std::string shortForMessage(const std::string& text, size_t maxChars) {
    std::string out;
    const size_t n = std::min(text.size(), maxChars);
    out.reserve(n + 32);
    for (size_t i = 0; i < n; ++i) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        out += (c < 32 || c == 127) ? '?' : char(c);
    }
    if (text.size() > maxChars) out += "... (" + std::to_string(text.size()) + " bytes)";
    return out;
}

}  // namespace hairsr
