// SPDX-License-Identifier: GPL-3.0-or-later
// adviseHugePages(): a large untouched buffer is marked for transparent huge pages (the kernel
// reports the mapping THP-eligible), a small one is left alone, and bad arguments are harmless.
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include "core/base/huge_pages.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

using namespace hairsr;

namespace {

#if defined(__linux__)
/// The THP mode in force ("always", "madvise", "never"), or "" when the kernel has none.
std::string thpMode() {
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(in, line);
    const size_t a = line.find('['), b = line.find(']');
    return a == std::string::npos || b == std::string::npos ? "" : line.substr(a + 1, b - a - 1);
}

/// The "THPeligible" and "AnonHugePages" (kB) lines of the mapping that holds `p`.
bool smapsOf(const void* p, int& eligible, long& hugeKb) {
    std::ifstream in("/proc/self/smaps");
    std::string line;
    bool inside = false, found = false;
    const uintptr_t a = reinterpret_cast<uintptr_t>(p);
    while (std::getline(in, line)) {
        uintptr_t lo = 0, hi = 0;
        char dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> lo >> dash >> hi && dash == '-' && line.find(':') > line.find(' ')) {
            inside = a >= lo && a < hi;
            continue;
        }
        if (!inside) continue;
        found = true;
        std::istringstream kv(line);
        std::string key;
        kv >> key;
        if (key == "THPeligible:") kv >> eligible;
        if (key == "AnonHugePages:") kv >> hugeKb;
    }
    return found;
}
#endif

}  // namespace

TEST(HugePages, ALargeUntouchedBufferIsMarkedAndASmallOneIsNot) {
#if defined(__linux__)
    const std::string mode = thpMode();
    if (mode.empty() || mode == "never" || !hugePageAdviceOn())
        GTEST_SKIP() << "transparent huge pages are off here (" << mode << ")";
    const size_t bytes = size_t(32) << 20;
    void* big = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    void* small = mmap(nullptr, size_t(1) << 20, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    ASSERT_NE(big, MAP_FAILED);
    ASSERT_NE(small, MAP_FAILED);
    adviseHugePages(big, bytes);
    adviseHugePages(small, size_t(1) << 20);
    int eligibleBig = -1, eligibleSmall = -1;
    long hugeKb = 0, smallKb = 0;
    // The 2 MiB-aligned middle of the large buffer: its own mapping after the advice.
    char* middle = static_cast<char*>(big) + bytes / 2;
    ASSERT_TRUE(smapsOf(middle, eligibleBig, hugeKb));
    ASSERT_TRUE(smapsOf(small, eligibleSmall, smallKb));
    EXPECT_EQ(eligibleBig, 1);
    // "madvise": only advised memory may get huge pages; "always": all of it may.
    if (mode == "madvise") EXPECT_EQ(eligibleSmall, 0);
    munmap(big, bytes);
    munmap(small, size_t(1) << 20);
#else
    GTEST_SKIP() << "huge page advice is Linux only";
#endif
}

TEST(HugePages, NullAndTinyBuffersAreIgnored) {
    adviseHugePages(nullptr, size_t(64) << 20);
    char byte = 0;
    adviseHugePages(&byte, 1);
    adviseHugePages(&byte, 0);
    SUCCEED();
}
