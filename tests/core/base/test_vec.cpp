// SPDX-License-Identifier: GPL-3.0-or-later
// roundToFloat(): a point rounded to float and computed with again keeps its rounding in the
// chain that GCC 12.2's SLP vectorizer miscompiles at -O2 (it stores the rounded x and y but
// goes on with the unrounded doubles). The chain is the length projection's: store the
// sample, measure it against its parent, make it the next parent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>

#include "core/base/vec.h"

using namespace hairsr;

namespace {

struct Chain {
    Vec3f* stored;
    Vec3d parent, p;
    double len, err;
};

__attribute__((noinline)) void storeSample(Chain& c) {
    const Vec3f s = roundToFloat(c.p);
    *c.stored = s;
    const double L = distance(Vec3d(s), c.parent);
    c.err = std::max(c.err, c.len > 0 ? std::fabs(L - c.len) / c.len : L);
    c.parent = Vec3d(s);
}

/// float(x) through memory the optimiser must not skip.
double viaFloat(double x) {
    volatile float f = float(x);
    return double(f);
}

}  // namespace

TEST(Vec, RoundToFloatKeepsItsRoundingInAVectorisedChain) {
    Vec3f slot;
    Chain c{&slot, Vec3d(0, 0, 0), Vec3d(0.78533748262524161, 0.1234567890123, -0.98765432101), 0.05, 0};
    storeSample(c);
    EXPECT_EQ(c.parent.x, viaFloat(0.78533748262524161));
    EXPECT_EQ(c.parent.y, viaFloat(0.1234567890123));
    EXPECT_EQ(c.parent.z, viaFloat(-0.98765432101));
    EXPECT_NE(c.parent.x, 0.78533748262524161);  // it was rounded
    EXPECT_EQ(double(slot.x), c.parent.x);
    const Vec3d r(viaFloat(0.78533748262524161), viaFloat(0.1234567890123), viaFloat(-0.98765432101));
    EXPECT_EQ(c.err, std::fabs(length(r) - 0.05) / 0.05);
}
