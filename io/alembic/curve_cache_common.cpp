// SPDX-License-Identifier: GPL-3.0-or-later
// The parts of the curve cache shared by the HDF5 and Ogawa back ends.
#include "io/alembic/curve_cache_common.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "core/base/error.h"
#include "core/base/input_file.h"
#include "io/alembic/ogawa_archive.h"
#include "io/alembic/ogawa_file.h"

namespace hairsr {

CacheFormat parseCacheFormat(const std::string& name) {
    std::string n = name;
    std::transform(n.begin(), n.end(), n.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (n == "hdf") return CacheFormat::Hdf5;
    return parseEnum(kCacheFormatNames, n, "cache format");
}

const char* cacheFormatName(CacheFormat format) { return enumName(kCacheFormatNames, format); }

CacheFormat detectCacheFormat(const std::filesystem::path& path) {
    checkInputFile(path);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path.string() + ": cannot open for reading");
    char magic[8] = {};
    in.read(magic, sizeof magic);
    const auto got = size_t(in.gcount());
    static const char kHdf5[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
    if (got == 8 && std::memcmp(magic, kHdf5, 8) == 0) return CacheFormat::Hdf5;
    if (abc::ogawa::hasOgawaMagic(magic, got)) return CacheFormat::Ogawa;
    throw FormatError(path.string() + ": not an Alembic archive: neither the HDF5 signature nor "
                      "the Ogawa magic at its start");
}

const CurveAttributeInfo* CurveCacheInfo::attribute(const std::string& name) const {
    for (const auto& a : attributes)
        if (a.name == name) return &a;
    return nullptr;
}

}  // namespace hairsr

namespace hairsr::abc {

void checkLinearCurves(const std::string& file, const std::string& path, int type, int wrap,
                       int basis) {
    static const char* const kBasis[] = {"no basis", "bezier", "b-spline", "catmull-rom",
                                         "hermite", "power"};
    const std::string basisName =
        basis >= 0 && basis <= 5 ? kBasis[basis] : "basis " + std::to_string(basis);
    if (type == 0)
        throw FormatError(file + ": curves " + path + " are cubic (" + basisName +
                          ", curveBasisAndType type 0); hairsr reads linear curves only: "
                          "export them as linear (polyline) curves");
    if (type != 1)
        throw FormatError(file + ": curves " + path +
                          (type == 2 ? std::string(" have variable order (curveBasisAndType type 2)")
                                     : " have unknown curve type " + std::to_string(type)) +
                          "; hairsr reads linear curves only");
    if (wrap != 0)
        throw FormatError(file + ": curves " + path + " are periodic (closed, wrap " +
                          std::to_string(wrap) + "); hairsr reads open strands only");
}

double parseMetresPerUnit(const std::string& text) {
    if (text.empty()) return 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || !(v > 0)) return 0;
    return v;
}

std::string geoScopeOf(const std::string& meta) {
    const auto kv = parseMetadata(meta);
    auto it = kv.find("geoScope");
    return it == kv.end() || it->second.empty() ? std::string("con") : it->second;
}

std::vector<Vec2f> rootUVsFromScope(const CurveCacheInfo& info, const std::string& scope,
                                    const std::vector<Vec2f>& values) {
    const size_t curves = info.nVertices.size();
    if (scope == "uni") return values.size() == curves ? values : std::vector<Vec2f>();
    if (scope == "con") return values.size() == 1 ? std::vector<Vec2f>(curves, values[0])
                                                   : std::vector<Vec2f>();
    if (scope == "vtx" || scope == "var") {
        if (values.size() != info.pointCount()) return {};
        std::vector<Vec2f> out(curves);
        size_t o = 0;
        for (size_t c = 0; c < curves; ++c) {
            out[c] = info.nVertices[c] > 0 ? values[o] : Vec2f();
            o += size_t(std::max(info.nVertices[c], 0));
        }
        return out;
    }
    return {};
}

StrandSet assembleFrame(const std::string& file, const CurveCacheInfo& info,
                        std::vector<Vec3f> positions, const std::vector<float>& w,
                        std::vector<Vec2f> rootUVs, std::vector<int32_t> guideIds) {
    const size_t curves = info.nVertices.size();
    StrandSet s;
    s.offsets.resize(curves + 1);
    s.offsets[0] = 0;
    for (size_t c = 0; c < curves; ++c)
        s.offsets[c + 1] = s.offsets[c] + uint32_t(std::max(info.nVertices[c], 0));
    const size_t points = s.offsets.back();
    if (positions.size() != points)
        throw FormatError(file + ": " + std::to_string(positions.size()) + " positions for " +
                          std::to_string(points) + " points");
    s.positions = std::move(positions);
    if (w.size() == points) {
        s.widths = w;
    } else if (w.size() == 1) {
        s.widths.assign(points, w[0]);
    } else if (w.size() == curves && !w.empty()) {
        s.widths.resize(points);
        for (size_t c = 0; c < curves; ++c)
            std::fill(s.widths.begin() + s.offsets[c], s.widths.begin() + s.offsets[c + 1], w[c]);
    } else if (!w.empty()) {
        throw FormatError(file + ": width holds " + std::to_string(w.size()) + " values for " +
                          std::to_string(points) + " points and " + std::to_string(curves) +
                          " curves");
    }
    if (rootUVs.size() == curves) s.rootUVs = std::move(rootUVs);
    if (guideIds.size() == curves) s.guideIds = std::move(guideIds);
    return s;
}

}  // namespace hairsr::abc
