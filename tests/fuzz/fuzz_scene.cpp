// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: scene files (loadScene: the file checks, the size limit, JSON parsing and the
// validation of every key).
#include "io/scene/scene_file.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace hairsr;
    const auto& path = fuzz::writeInput(data, size, ".json");
    return fuzz::expectCleanResult(path.string(), [&] { loadScene(path); });
}
