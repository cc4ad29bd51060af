// SPDX-License-Identifier: GPL-3.0-or-later
// Synthetic SR data sets for the training tests (the samples come from tests/core/sr).
#pragma once

#include "core/learn/sr_dataset.h"
#include "tests/core/sr/sr_test_util.h"

namespace hairsr::test {

inline SrDataset syntheticSet(uint64_t first, int n, int h = 8, int w = 8, int factor = 2) {
    SrDataset ds;
    for (int i = 0; i < n; ++i) ds.append(syntheticSample(first + uint64_t(i), h, w, factor));
    return ds;
}

}  // namespace hairsr::test
