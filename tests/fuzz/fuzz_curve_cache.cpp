// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the Alembic-HDF5 curve cache reader: open, every frame (at most 8), bounds,
// velocities, widths.
#include <algorithm>

#include "io/alembic/curve_cache.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace hairsr;
    const auto& path = fuzz::writeInput(data, size, ".abc");
    return fuzz::expectCleanResult(path.string(), [&] {
        CurveCacheReader r(path);
        std::vector<Vec3f> v;
        const int frames = std::min(r.info().frames, 8);
        for (int i = 0; i < frames; ++i) {
            StrandSet s = r.frame(i);
            r.readVelocities(i, v);
            r.bounds(i);
        }
    });
}
