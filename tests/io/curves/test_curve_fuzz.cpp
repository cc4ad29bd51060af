// SPDX-License-Identifier: GPL-3.0-or-later
// A small mutation fuzz of every curve reader: valid files with bytes flipped, words replaced by
// extreme counts, or cut short, a few hundred times each. Every read must either succeed with
// strands that pass validate() or throw hairsr::Error: never crash, never throw anything else
// (std::bad_alloc included), never allocate from an unchecked count.
#include <cstdio>

#include "core/base/error.h"
#include "io/curves/curve_formats.h"
#include "tests/io/curves/test_util.h"

namespace hairsr {
namespace {
namespace fs = std::filesystem;

class CurveFuzz : public test::TempDirTest {
protected:
    /// Mutates `good` `rounds` times and reads each mutant as `format`. Returns how many reads
    /// threw hairsr::Error (the rest succeeded).
    int fuzz(const std::vector<char>& good, const std::string& name, CurveFormat format,
             int rounds, uint32_t seed) {
        std::mt19937 rng(seed);
        const std::vector<uint32_t> extremes = {0u, 1u, 2u, 0x7FFFFFFFu, 0x80000000u,
                                                0xFFFFFFFFu, 0x10000000u, 65535u};
        int errors = 0;
        const fs::path f = path(name);
        for (int r = 0; r < rounds; ++r) {
            std::vector<char> b = good;
            std::uniform_int_distribution<size_t> at(0, b.size() - 1);
            switch (rng() % 4) {
                case 0:  // flip a few bits
                    for (int k = 1 + int(rng() % 4); k > 0; --k) b[at(rng)] ^= char(1 << (rng() % 8));
                    break;
                case 1:  // an extreme 32-bit word, mostly in the header
                {
                    size_t off = (rng() % 2 ? rng() % 40 : at(rng)) & ~size_t(3);
                    if (off + 4 <= b.size()) {
                        uint32_t v = extremes[rng() % extremes.size()];
                        std::memcpy(b.data() + off, &v, 4);
                    }
                    break;
                }
                case 2:  // cut short
                    b.resize(at(rng));
                    break;
                default:  // random bytes in a random range
                {
                    size_t a = at(rng), n = std::min<size_t>(1 + rng() % 16, b.size() - a);
                    for (size_t i = 0; i < n; ++i) b[a + i] = char(rng());
                    break;
                }
            }
            test::writeBytes(f, b);
            try {
                StrandSet s = readCurves(f, format);
                s.validate("fuzz");  // a success must be a valid set
            } catch (const Error&) {
                ++errors;
            } catch (const std::exception& e) {
                ADD_FAILURE() << name << " round " << r << ": non-hairsr exception: " << e.what();
            }
        }
        std::printf("[   INFO   ] %s: %d of %d mutants rejected with hairsr::Error, %d read\n",
                    name.c_str(), errors, rounds, rounds - errors);
        return errors;
    }
};

TEST_F(CurveFuzz, CyHair) {
    std::mt19937 rng(21);
    writeCurves(path("g.hair"), test::randomStrands(rng, 12, 1, 12, true));
    const int errors = fuzz(test::readBytes(path("g.hair")), "f.hair", CurveFormat::CyHair, 400, 1);
    EXPECT_GT(errors, 100);  // most mutants are caught (bit flips in floats may pass)
}

TEST_F(CurveFuzz, UscData) {
    std::mt19937 rng(22);
    writeCurves(path("g.data"), test::randomStrands(rng, 12, 1, 12, false));
    const int errors = fuzz(test::readBytes(path("g.data")), "f.data", CurveFormat::UscData, 400, 2);
    EXPECT_GT(errors, 100);
}

TEST_F(CurveFuzz, TressFx) {
    std::mt19937 rng(23);
    writeCurves(path("g.tfx"), test::randomStrands(rng, 12, 8, 8, true, true));
    const int errors = fuzz(test::readBytes(path("g.tfx")), "f.tfx", CurveFormat::TressFx, 400, 3);
    EXPECT_GT(errors, 50);
}

TEST_F(CurveFuzz, ObjPolylines) {
    std::mt19937 rng(24);
    writeCurves(path("g.obj"), test::randomStrands(rng, 6, 2, 6, false));
    fuzz(test::readBytes(path("g.obj")), "f.obj", CurveFormat::ObjPolylines, 200, 4);
}

}  // namespace
}  // namespace hairsr
