// SPDX-License-Identifier: GPL-3.0-or-later
// Fuzz target: the UscData reader (readCurves with CurveFormat::UscData) on arbitrary bytes.
#include "io/curves/curve_formats.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace hairsr;
    const auto& path = fuzz::writeInput(data, size, ".data");
    return fuzz::expectCleanResult(path.string(), [&] {
        CurveReadInfo info;
        StrandSet s = readCurves(path, CurveFormat::UscData, 1.0, &info);
        s.validate("fuzz");  // whatever is returned is a valid strand set
    });
}
