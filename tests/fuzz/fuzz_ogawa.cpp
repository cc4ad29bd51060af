// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz harness of the Ogawa reader (io/alembic): the input is taken as a whole Ogawa archive
// held in memory and read as a curve cache, every sample of every property hairsr reads. A
// hairsr::Error is a correct answer to a bad file; anything else (a crash, a sanitizer
// report, another exception, a huge allocation) is a bug. Seeds: tests/fuzz/corpus/ogawa/.
//
// Built as a libFuzzer target where the fuzz CMake provides one; the io/alembic unit tests
// also compile it and run it over the corpus and mutations of it (ogawa_corrupt_test.cpp).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    try {
        auto reader = hairsr::CurveCacheReader::fromOgawaBytes(
            "fuzz.abc", std::vector<uint8_t>(data, data + size));
        const hairsr::CurveCacheInfo& info = reader->info();
        std::vector<hairsr::Vec3f> p;
        const int frames = std::min(info.frames, 64);
        for (int j = 0; j < frames; ++j) {
            reader->readPositions(j, p);
            reader->readVelocities(j, p);
            reader->bounds(j);
        }
        reader->widths();
        reader->rootUVs();
        reader->strandIds();
        reader->guideIds();
        for (const auto& a : info.attributes) {
            try {
                reader->attribute(a.name);
            } catch (const hairsr::Error&) {
                // an attribute hairsr does not read (type, scope) is a clean refusal too
            }
        }
        if (info.frames > 0) reader->frame(0).validate("fuzz");
    } catch (const hairsr::Error&) {
    }
    return 0;
}
