// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the TressFx reader (readCurves with CurveFormat::TressFx) on arbitrary bytes.
#include "io/curves/curve_formats.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace hairsr;
    const auto& path = fuzz::writeInput(data, size, ".tfx");
    return fuzz::expectCleanResult(path.string(), [&] {
        CurveReadInfo info;
        StrandSet s = readCurves(path, CurveFormat::TressFx, 1.0, &info);
        s.validate("fuzz");  // whatever is returned is a valid strand set
    });
}
