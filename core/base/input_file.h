// SPDX-License-Identifier: GPL-3.0-or-later
// Opening input files safely: every reader of the library goes through these checks before it
// (or a third-party library such as HDF5 or assimp) touches a file, so that a FIFO, a device,
// a directory, a symlink loop or a file without read permission gives one IoError that names
// the file and says what is wrong, instead of a read that blocks forever or an unnamed error.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace hairsr {

/// Checks that `path` names a regular file (symbolic links followed) that this process may
/// read, without opening anything that could block (a FIFO is never opened). Returns its size
/// in bytes. Throws IoError "PATH: <reason>" otherwise: no such file, a directory, a FIFO, a
/// device or socket, too many levels of symbolic links, permission denied, ...
/// `what` (e.g. "scene file") is put in the message when not empty.
uint64_t checkInputFile(const std::filesystem::path& path, const std::string& what = "");

/// Opens a regular file for reading: open(2) with O_NONBLOCK (so a FIFO that appears between
/// the check and the open cannot block), fstat(2) of what was opened, then blocking mode again.
/// Throws IoError as checkInputFile(). `size` (optional) receives the size in bytes.
/// The caller owns the returned FILE* (std::fclose).
std::FILE* openInputFile(const std::filesystem::path& path, const std::string& what = "",
                         uint64_t* size = nullptr);

/// At most `maxChars` characters of `text` for an error message: the prefix, then
/// "... (N bytes)" when it was cut. Control characters are replaced by '?'.
std::string shortForMessage(const std::string& text, size_t maxChars = 60);

}  // namespace hairsr
