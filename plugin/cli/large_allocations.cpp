// SPDX-License-Identifier: GPL-3.0-or-later
// The tools' global operator new: every allocation as the standard library makes it (malloc),
// and a large one (kHugePageAdviceBytes and up: dense frames, per-point arrays of the groom,
// level sets) advised for transparent huge pages before anything touches it
// (core/base/huge_pages.h). A fresh block from malloc is untouched, so its first writes fault
// in 2 MiB pages instead of 4 KiB ones. The standard operator delete frees it (free()). Linked
// into the executables only: the library allocates as its host program does.
#include <cstdlib>
#include <new>

#include "core/base/huge_pages.h"

namespace {

void* allocate(std::size_t size) {
    if (size == 0) size = 1;
    for (;;) {
        if (void* p = std::malloc(size)) {
            if (size >= hairsr::kHugePageAdviceBytes) hairsr::adviseHugePages(p, size);
            return p;
        }
        std::new_handler handler = std::get_new_handler();
        if (!handler) throw std::bad_alloc();
        handler();
    }
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
