// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: OBJ polylines (readCurves with CurveFormat::ObjPolylines, through assimp).
#include "io/curves/curve_formats.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace hairsr;
    const auto& path = fuzz::writeInput(data, size, ".obj");
    return fuzz::expectCleanResult(path.string(), [&] {
        StrandSet s = readCurves(path, CurveFormat::ObjPolylines);
        s.validate("fuzz");
    });
}
