// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the CyHair reader (readCurves with CurveFormat::CyHair) on arbitrary bytes.
#include "io/curves/curve_formats.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace hairsr;
    const auto& path = fuzz::writeInput(data, size, ".hair");
    return fuzz::expectCleanResult(path.string(), [&] {
        CurveReadInfo info;
        StrandSet s = readCurves(path, CurveFormat::CyHair, 1.0, &info);
        s.validate("fuzz");  // whatever is returned is a valid strand set
    });
}
