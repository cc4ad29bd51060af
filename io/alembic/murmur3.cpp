// SPDX-License-Identifier: GPL-3.0-or-later
// MurmurHash3_x64_128 (Austin Appleby's public-domain MurmurHash3 design), seed 0: the hash
// Alembic stores as the 16-byte `key` of every array sample. Written from the algorithm's
// description; input is read as little-endian 64-bit blocks.
#include <cstring>

#include "io/alembic/curve_cache.h"

namespace hairsr {

namespace {
inline uint64_t rotl64(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }

inline uint64_t fmix64(uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ULL;
    k ^= k >> 33;
    return k;
}

[[maybe_unused]] inline uint64_t load64(const uint8_t* p) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
    return v;
}
}  // namespace

void murmur3x64_128(const void* data, size_t bytes, uint64_t out[2]) {
    constexpr uint64_t c1 = 0x87c37b91114253d5ULL;
    constexpr uint64_t c2 = 0x4cf5ad432745937fULL;
    const auto* p = static_cast<const uint8_t*>(data);
    const size_t blocks = bytes / 16;
    uint64_t h1 = 0, h2 = 0;

    for (size_t b = 0; b < blocks; ++b) {
        uint64_t k1, k2;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
        std::memcpy(&k1, p + 16 * b, 8);
        std::memcpy(&k2, p + 16 * b + 8, 8);
#else
        k1 = load64(p + 16 * b);
        k2 = load64(p + 16 * b + 8);
#endif
        k1 *= c1; k1 = rotl64(k1, 31); k1 *= c2; h1 ^= k1;
        h1 = rotl64(h1, 27); h1 += h2; h1 = h1 * 5 + 0x52dce729;
        k2 *= c2; k2 = rotl64(k2, 33); k2 *= c1; h2 ^= k2;
        h2 = rotl64(h2, 31); h2 += h1; h2 = h2 * 5 + 0x38495ab5;
    }

    const uint8_t* tail = p + 16 * blocks;
    const size_t rest = bytes & 15;
    uint64_t k1 = 0, k2 = 0;
    for (size_t i = rest; i > 8; --i) k2 = (k2 << 8) | tail[i - 1];
    for (size_t i = rest < 8 ? rest : 8; i > 0; --i) k1 = (k1 << 8) | tail[i - 1];
    if (rest > 8) {
        k2 *= c2; k2 = rotl64(k2, 33); k2 *= c1; h2 ^= k2;
    }
    if (rest > 0) {
        k1 *= c1; k1 = rotl64(k1, 31); k1 *= c2; h1 ^= k1;
    }

    h1 ^= uint64_t(bytes);
    h2 ^= uint64_t(bytes);
    h1 += h2;
    h2 += h1;
    h1 = fmix64(h1);
    h2 = fmix64(h2);
    h1 += h2;
    h2 += h1;
    out[0] = h1;
    out[1] = h2;
}

}  // namespace hairsr
