// SPDX-License-Identifier: GPL-3.0-or-later
// AMD TressFX 4 `.tfx`: a 160-byte header (version 4.0, strand count, vertices per strand, byte
// offsets of the arrays), float4 positions with w = inverse mass (0 = pinned), optional strand
// UVs (float2 per strand), vertex UVs (float2 per vertex), strand thickness (float per strand)
// and vertex colours (float4 per vertex).
#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/base/error.h"
#include "io/curves/binary_io.h"
#include "io/curves/curve_codecs.h"

namespace hairsr {

namespace {

constexpr uint64_t kHeaderBytes = 160;

#pragma pack(push, 1)
struct TfxHeader {
    float version;
    uint32_t strands;
    uint32_t verticesPerStrand;
    uint32_t offsetPositions;
    uint32_t offsetStrandUV;
    uint32_t offsetVertexUV;
    uint32_t offsetStrandThickness;
    uint32_t offsetVertexColor;
    uint32_t reserved[32];
};
#pragma pack(pop)
static_assert(sizeof(TfxHeader) == kHeaderBytes);

/// Checks that an optional array [offset, offset + bytes) lies inside the file, after the header.
void checkArray(const BinaryReader& in, uint32_t offset, uint64_t bytes, const char* what,
                uint64_t headerField) {
    if (offset == 0) return;
    if (offset < kHeaderBytes)
        in.fail(std::string("the ") + what + " offset " + std::to_string(offset) +
                    " points into the 160-byte header",
                headerField);
    if (uint64_t(offset) + bytes > in.size())
        in.fail(std::string("truncated or counts do not add up: the ") + what + " (" +
                    formatBytes(bytes) + " at byte " + std::to_string(offset) +
                    ") runs past the end of the file (" + formatBytes(in.size()) + ")",
                headerField);
}

}  // namespace

StrandSet readTressFx(const std::filesystem::path& path, CurveReadInfo& info) {
    BinaryReader in(path);
    auto h = in.value<TfxHeader>("the 160-byte TressFX header");
    if (!(h.version >= 4.0f && h.version < 5.0f))
        in.fail("not a TressFX 4 file: the version field reads " + std::to_string(h.version) +
                    ", expected 4.0",
                0);
    const uint64_t S = h.strands, V = h.verticesPerStrand, P = S * V;
    if (S > 0 && V < 2)
        in.fail(std::to_string(V) + " vertices per strand; a strand needs at least 2", 8);
    if (P > UINT32_MAX || 16 * P > in.size())
        in.fail("counts do not add up: " + std::to_string(S) + " strands x " + std::to_string(V) +
                    " vertices need " + formatBytes(16 * std::min<uint64_t>(P, 1ull << 40)) +
                    (P > UINT32_MAX ? " or more" : "") + " of positions, the file has " +
                    formatBytes(in.size()),
                4);
    if (h.offsetPositions == 0) in.fail("the file has no vertex positions (offset 0)", 12);
    checkArray(in, h.offsetPositions, 16 * P, "vertex position array", 12);
    checkArray(in, h.offsetStrandUV, 8 * S, "strand UV array", 16);
    checkArray(in, h.offsetVertexUV, 8 * P, "vertex UV array", 20);
    checkArray(in, h.offsetStrandThickness, 4 * S, "strand thickness array", 24);
    checkArray(in, h.offsetVertexColor, 16 * P, "vertex colour array", 28);

    // Every size is now bounded by the file's: allocation is safe.
    StrandSet out;
    out.offsets.resize(S + 1);
    for (uint64_t s = 0; s <= S; ++s) out.offsets[s] = uint32_t(s * V);
    out.positions.resize(P);
    info.pinned.assign(P, 0);
    in.seek(h.offsetPositions, "the vertex position array");
    constexpr uint64_t kChunk = 1 << 16;  // float4 vertices per read
    std::vector<float> buf(4 * std::min<uint64_t>(P, kChunk));
    for (uint64_t done = 0; done < P;) {
        const uint64_t n = std::min(kChunk, P - done);
        in.read(buf.data(), 16 * n, "the vertex position array");
        for (uint64_t i = 0; i < n; ++i) {
            out.positions[done + i] = {buf[4 * i], buf[4 * i + 1], buf[4 * i + 2]};
            info.pinned[done + i] = buf[4 * i + 3] == 0.0f ? 1 : 0;
        }
        done += n;
    }
    if (h.offsetStrandUV) {
        in.seek(h.offsetStrandUV, "the strand UV array");
        out.rootUVs.resize(S);
        static_assert(sizeof(Vec2f) == 8);
        in.read(out.rootUVs.data(), 8 * S, "the strand UV array");
        for (uint64_t s = 0; s < S; ++s)
            if (!std::isfinite(out.rootUVs[s].x) || !std::isfinite(out.rootUVs[s].y))
                throw ValueError(path.string() + ": strand " + std::to_string(s) +
                                 ": strand UV is not finite (byte " +
                                 std::to_string(h.offsetStrandUV + 8 * s) + ")");
    }
    if (h.offsetStrandThickness) {
        in.seek(h.offsetStrandThickness, "the strand thickness array");
        std::vector<float> t(S);
        in.read(t.data(), 4 * S, "the strand thickness array");
        out.widths.resize(P);
        for (uint64_t s = 0; s < S; ++s)
            std::fill(out.widths.begin() + long(s * V), out.widths.begin() + long((s + 1) * V),
                      t[s]);
    }
    info.fileStrands = S;
    return out;
}

void writeTressFx(const std::filesystem::path& path, const StrandSet& strands) {
    const std::string where = "writeCurves " + path.string() + " (TressFX 4)";
    const size_t S = strands.strandCount();
    uint32_t V = S ? strands.pointsOf(0) : 4;
    for (size_t s = 0; s < S; ++s)
        if (strands.pointsOf(s) != V)
            throw ValueError(where + ": TressFX needs the same number of points on every strand; "
                             "strand 0 has " + std::to_string(V) + ", strand " +
                             std::to_string(s) + " has " + std::to_string(strands.pointsOf(s)) +
                             ": resample first (resampleByArcLength to 4, 8, 16, 32 or 64)");
    if (V < 4 || V > 64 || (V & (V - 1)) != 0)
        throw ValueError(where + ": TressFX needs a power-of-two number of points per strand "
                         "in 4..64, the strands have " + std::to_string(V) +
                         ": resample first (resampleByArcLength to 4, 8, 16, 32 or 64)");
    const uint64_t P = uint64_t(S) * V;
    const bool uvs = !strands.rootUVs.empty(), thick = !strands.widths.empty();
    if (kHeaderBytes + 16 * P + 8 * uint64_t(S) + 4 * uint64_t(S) > UINT32_MAX)
        throw ValueError(where + ": " + std::to_string(S) +
                         " strands do not fit the 32-bit offsets of a TressFX file");

    TfxHeader h{};
    h.version = 4.0f;
    h.strands = uint32_t(S);
    h.verticesPerStrand = V;
    h.offsetPositions = uint32_t(kHeaderBytes);
    uint64_t at = kHeaderBytes + 16 * P;
    if (uvs) {
        h.offsetStrandUV = uint32_t(at);
        at += 8 * uint64_t(S);
    }
    if (thick) h.offsetStrandThickness = uint32_t(at);

    BinaryWriter out(path);
    out.value(h);
    for (size_t s = 0; s < S; ++s)
        for (uint32_t v = 0; v < V; ++v) {
            const Vec3f& p = strands.positions[strands.first(s) + v];
            const float q[4] = {p.x, p.y, p.z, v < 2 ? 0.0f : 1.0f};
            out.write(q, sizeof q);
        }
    if (uvs) out.write(strands.rootUVs.data(), 8 * size_t(S));
    if (thick)
        for (size_t s = 0; s < S; ++s) {
            double sum = 0;
            for (uint32_t v = 0; v < V; ++v) sum += strands.widths[strands.first(s) + v];
            out.value(float(sum / V));
        }
    out.commit();
}

}  // namespace hairsr
