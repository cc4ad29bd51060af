// SPDX-License-Identifier: GPL-3.0-or-later
// Transparent huge pages for large buffers. A dense frame is tens of megabytes, and its first
// touch costs one page fault per 4 KiB page: on a virtual machine that is ~10 us a fault (a
// fresh 38 MB buffer took 108 ms to fill, 12 ms with huge pages; docs/benchmarks.md, "Page
// faults"). Where the kernel gives huge pages only on request (transparent_hugepage "madvise",
// Debian's default on many clouds), asking for them on a buffer not yet touched makes its
// faults 512 times fewer.
#pragma once

#include <cstddef>

namespace hairsr {

/// The smallest buffer adviseHugePages() acts on (8 MiB: a few huge pages at least).
constexpr size_t kHugePageAdviceBytes = size_t(8) << 20;

/// Asks the kernel to back the 2 MiB-aligned part of [p, p + bytes) with transparent huge pages
/// (Linux madvise(MADV_HUGEPAGE)); pages already touched stay as they are. Does nothing below
/// kHugePageAdviceBytes, on other systems, or when the environment sets HAIRSR_HUGE_PAGES=0.
/// Never fails: the advice is only advice.
void adviseHugePages(void* p, size_t bytes);

/// Whether adviseHugePages() asks the kernel anything (Linux, and not turned off).
bool hugePageAdviceOn();

}  // namespace hairsr
