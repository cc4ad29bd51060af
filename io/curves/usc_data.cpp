// SPDX-License-Identifier: GPL-3.0-or-later
// USC-HairSalon `.data` (Hu, Ma, Luo, Li 2015, "Single-View Hair Modeling Using a Hairstyle
// Database"): int32 strand count, then per strand an int32 point count and float32 x,y,z.
// There is no magic, so the exact size check is what tells a wrong file from a right one.
#include <climits>

#include "core/base/error.h"
#include "io/curves/binary_io.h"
#include "io/curves/curve_codecs.h"

namespace hairsr {

StrandSet readUscData(const std::filesystem::path& path, CurveReadInfo& info) {
    BinaryReader in(path);
    const int32_t count = in.value<int32_t>("the strand count");
    if (count < 0)
        in.fail("negative strand count " + std::to_string(count) + " (is this a USC .data file?)",
                0);
    const uint64_t S = uint64_t(count);
    if (4 * S > in.remaining())
        in.fail("the strand count " + std::to_string(S) + " needs at least " +
                    formatBytes(4 + 4 * S) + ", the file has " + formatBytes(in.size()) +
                    " (is this a USC .data file?)",
                0);

    StrandSet out;
    out.offsets.reserve(S + 1);
    // At most (size - 4 - 4 S) / 12 points fit in the file: a safe reservation.
    out.positions.reserve(size_t((in.remaining() - 4 * S) / 12));
    size_t empty = 0;
    for (uint64_t s = 0; s < S; ++s) {
        const uint64_t at = in.tell();
        const int32_t n = in.value<int32_t>("the point count of strand " + std::to_string(s));
        if (n < 0)
            in.fail("strand " + std::to_string(s) + ": negative point count " + std::to_string(n),
                    at);
        const uint64_t bytes = 12 * uint64_t(n);
        const uint64_t later = 4 * (S - s - 1);  // the point counts of the strands still to come
        if (bytes + later > in.remaining())
            in.fail("strand " + std::to_string(s) + ": point count " + std::to_string(n) +
                        " needs " + formatBytes(bytes) + " (plus " + formatBytes(later) +
                        " for the " + std::to_string(S - s - 1) +
                        " strands after it) but only " + formatBytes(in.remaining()) +
                        " remain",
                    at);
        if (n <= 1) {  // an empty follicle
            ++empty;
            in.seek(in.tell() + bytes, "strand " + std::to_string(s));
            continue;
        }
        if (out.positions.size() + uint64_t(n) > UINT32_MAX)
            in.fail("more than 2^32-1 points in all", at);
        const size_t first = out.positions.size();
        out.positions.resize(first + size_t(n));
        in.read(out.positions.data() + first, bytes, "the points of strand " + std::to_string(s));
        out.offsets.push_back(uint32_t(out.positions.size()));
    }
    if (in.remaining() != 0)
        in.fail("counts do not add up: " + formatBytes(in.remaining()) + " follow the last of " +
                    std::to_string(S) + " strands",
                in.tell());
    info.fileStrands = S;
    info.emptyFollicles = empty;
    return out;
}

void writeUscData(const std::filesystem::path& path, const StrandSet& strands) {
    const std::string where = "writeCurves " + path.string() + " (USC .data)";
    if (strands.strandCount() > size_t(INT32_MAX))
        throw ValueError(where + ": more than 2^31-1 strands");
    BinaryWriter out(path);
    out.value(int32_t(strands.strandCount()));
    for (size_t s = 0; s < strands.strandCount(); ++s) {
        const uint32_t n = strands.pointsOf(s);
        if (n > uint32_t(INT32_MAX))
            throw ValueError(where + ": strand " + std::to_string(s) + " has more than 2^31-1 points");
        out.value(int32_t(n));
        out.write(strands.positions.data() + strands.first(s), size_t(n) * 12);
    }
    out.commit();
}

}  // namespace hairsr
