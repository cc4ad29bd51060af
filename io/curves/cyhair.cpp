// SPDX-License-Identifier: GPL-3.0-or-later
// cyHair `.hair` (Cem Yuksel's hair model files): a 128-byte header, then the arrays its flags
// name, in the order segments, points, thickness, transparency, colours.
#include <cmath>
#include <cstring>

#include "core/base/error.h"
#include "io/curves/binary_io.h"
#include "io/curves/curve_codecs.h"

namespace hairsr {

namespace {

constexpr uint32_t kHasSegments = 1, kHasPoints = 2, kHasThickness = 4, kHasTransparency = 8,
                   kHasColors = 16;
constexpr uint32_t kKnownFlags = 31;
constexpr uint64_t kHeaderBytes = 128;

#pragma pack(push, 1)
struct CyHairHeader {
    char magic[4];
    uint32_t strands;
    uint32_t points;
    uint32_t flags;
    uint32_t defaultSegments;
    float defaultThickness;
    float defaultTransparency;
    float defaultColor[3];
    char info[88];
};
#pragma pack(pop)
static_assert(sizeof(CyHairHeader) == kHeaderBytes);
static_assert(sizeof(Vec3f) == 12);

std::string printable(const char* s, size_t n) {
    std::string out;
    for (size_t i = 0; i < n; ++i) {
        unsigned char c = static_cast<unsigned char>(s[i]);
        if (c >= 32 && c < 127) {
            out += char(c);
        } else {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", c);
            out += hex;
        }
    }
    return out;
}

}  // namespace

StrandSet readCyHair(const std::filesystem::path& path, CurveReadInfo& info) {
    BinaryReader in(path);
    auto h = in.value<CyHairHeader>("the 128-byte cyHair header");
    if (std::memcmp(h.magic, "HAIR", 4) != 0)
        in.fail("not a cyHair file: magic is '" + printable(h.magic, 4) + "', expected 'HAIR'", 0);
    if (h.flags & ~kKnownFlags)
        in.fail("unknown array flags 0x" + [&] {
            char b[16];
            std::snprintf(b, sizeof b, "%x", h.flags);
            return std::string(b);
        }() + " (known: 1 segments, 2 points, 4 thickness, 8 transparency, 16 colours)", 12);
    if (!(h.flags & kHasPoints)) in.fail("the file has no point array (flag 2 not set)", 12);

    const uint64_t S = h.strands, P = h.points;
    const uint64_t expected = kHeaderBytes + ((h.flags & kHasSegments) ? 2 * S : 0) + 12 * P +
                              ((h.flags & kHasThickness) ? 4 * P : 0) +
                              ((h.flags & kHasTransparency) ? 4 * P : 0) +
                              ((h.flags & kHasColors) ? 12 * P : 0);
    if (expected != in.size())
        in.fail(std::string(expected > in.size() ? "truncated or counts do not add up"
                                                 : "counts do not add up") +
                    ": the header's " + std::to_string(S) + " strands, " + std::to_string(P) +
                    " points and array flags " + std::to_string(h.flags) + " need " +
                    formatBytes(expected) + ", the file has " + formatBytes(in.size()),
                4);

    // Without a segments array, the strand count must agree with the point count before it
    // sizes anything (a header claiming 2^28 strands of 16 points must not allocate 1 GB).
    if (!(h.flags & kHasSegments) && S * (uint64_t(h.defaultSegments) + 1) != P)
        in.fail("counts do not add up: " + std::to_string(S) + " strands x (" +
                    std::to_string(h.defaultSegments) + " default segments + 1) = " +
                    std::to_string(S * (uint64_t(h.defaultSegments) + 1)) +
                    " points, the header says " + std::to_string(P),
                16);
    StrandSet out;
    out.offsets.resize(S + 1);  // bounded: 2*S <= file size, or S <= P (checked above)
    out.offsets[0] = 0;
    if (h.flags & kHasSegments) {
        std::vector<uint16_t> seg(S);
        in.read(seg.data(), 2 * S, "the segments array");
        uint64_t total = 0;
        for (uint64_t s = 0; s < S; ++s) {
            total += uint64_t(seg[s]) + 1;
            if (total > P)
                in.fail("counts do not add up: strand " + std::to_string(s) + " ends at point " +
                            std::to_string(total) + " but the header says " + std::to_string(P) +
                            " points",
                        kHeaderBytes + 2 * s);
            out.offsets[s + 1] = uint32_t(total);
        }
        if (total != P)
            in.fail("counts do not add up: the segments array holds " + std::to_string(total) +
                        " points, the header says " + std::to_string(P),
                    kHeaderBytes);
    } else {
        const uint64_t per = uint64_t(h.defaultSegments) + 1;
        if (S * per != P)
            in.fail("counts do not add up: " + std::to_string(S) + " strands x (" +
                        std::to_string(h.defaultSegments) + " default segments + 1) = " +
                        std::to_string(S * per) + " points, the header says " +
                        std::to_string(P),
                    16);
        for (uint64_t s = 0; s < S; ++s) out.offsets[s + 1] = uint32_t((s + 1) * per);
    }

    out.positions.resize(P);
    in.read(out.positions.data(), 12 * P, "the points array");
    if (h.flags & kHasThickness) {
        out.widths.resize(P);
        in.read(out.widths.data(), 4 * P, "the thickness array");
    } else if (P > 0 && std::isfinite(h.defaultThickness) && h.defaultThickness > 0) {
        out.widths.assign(P, h.defaultThickness);
    }
    // Transparency and colours follow; the size check above has already bounded them.
    info.fileStrands = S;
    return out;
}

void writeCyHair(const std::filesystem::path& path, const StrandSet& strands) {
    const std::string where = "writeCurves " + path.string() + " (cyHair)";
    for (size_t s = 0; s < strands.strandCount(); ++s) {
        uint32_t n = strands.pointsOf(s);
        if (n < 1 || n > 65536)
            throw ValueError(where + ": strand " + std::to_string(s) + " has " +
                             std::to_string(n) +
                             " points; cyHair stores 1 to 65,536 points per strand (uint16 "
                             "segment counts)");
    }
    if (strands.strandCount() > UINT32_MAX)
        throw ValueError(where + ": more than 2^32-1 strands");
    CyHairHeader h{};
    std::memcpy(h.magic, "HAIR", 4);
    h.strands = uint32_t(strands.strandCount());
    h.points = uint32_t(strands.pointCount());
    h.flags = kHasSegments | kHasPoints | (strands.widths.empty() ? 0 : kHasThickness);
    h.defaultSegments = strands.strandCount() ? strands.pointsOf(0) - 1 : 0;
    h.defaultThickness = 0;  // no widths: the reader returns none
    h.defaultTransparency = 0;
    std::snprintf(h.info, sizeof h.info, "hairsr");

    BinaryWriter out(path);
    out.value(h);
    std::vector<uint16_t> seg(strands.strandCount());
    for (size_t s = 0; s < seg.size(); ++s) seg[s] = uint16_t(strands.pointsOf(s) - 1);
    out.write(seg.data(), seg.size() * 2);
    out.write(strands.positions.data(), strands.positions.size() * 12);
    if (!strands.widths.empty()) out.write(strands.widths.data(), strands.widths.size() * 4);
    out.commit();
}

}  // namespace hairsr
