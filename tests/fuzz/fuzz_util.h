// SPDX-License-Identifier: GPL-3.0-or-later
// Shared by the fuzz harnesses (tests/fuzz/fuzz_*.cpp): each defines LLVMFuzzerTestOneInput,
// which libFuzzer drives (scripts/fuzz.sh, -DHAIRSR_FUZZ=ON with clang) and which
// replay_main.cpp calls once per file of a corpus in the normal build (ctest). A harness
// passes when every input is either read or rejected with a hairsr::Error whose message names
// the file; anything else (another exception, a crash, a sanitizer report) aborts the process.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include "core/base/error.h"

namespace hairsr::fuzz {

/// A per-process scratch file with extension `ext` (".hair", ...) holding `data`: on /dev/shm
/// when it exists (no disk traffic), else in the temporary folder. Removed at exit.
inline const std::filesystem::path& writeInput(const uint8_t* data, size_t size, const char* ext) {
    static std::filesystem::path path;
    static std::string lastExt;
    if (path.empty() || lastExt != ext) {
        std::error_code ec;
        const std::filesystem::path dir =
            std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0
                ? std::filesystem::path("/dev/shm")
                : std::filesystem::temp_directory_path();
        if (!path.empty()) std::filesystem::remove(path, ec);
        path = dir / ("hairsr_fuzz_" + std::to_string(::getpid()) + ext);
        lastExt = ext;
        static bool registered = false;
        if (!registered) {
            registered = true;
            std::atexit([] {
                std::error_code e;
                std::filesystem::remove(path, e);
            });
        }
    }
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) {
        std::perror("fuzz: cannot write the input file");
        std::abort();
    }
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
}

/// Runs `read`; a hairsr::Error must name the file (`name`) and be one line; any other
/// exception aborts (libFuzzer then keeps the input as a crasher).
template <class Fn>
int expectCleanResult(const std::string& name, Fn&& read) {
    try {
        read();
    } catch (const Error& e) {
        const std::string m = e.what();
        if (m.rfind(name + ": ", 0) != 0 || m.find('\n') != std::string::npos || m.size() > 2000) {
            std::fprintf(stderr, "fuzz: malformed error message: %.300s\n", m.c_str());
            std::abort();
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "fuzz: not a hairsr::Error: %s\n", e.what());
        std::abort();
    } catch (...) {
        std::fprintf(stderr, "fuzz: unknown exception\n");
        std::abort();
    }
    return 0;
}

}  // namespace hairsr::fuzz
