// SPDX-License-Identifier: GPL-3.0-or-later
// Format names, detection, and the dispatch of readCurves()/writeCurves() to the codecs.
#include "io/curves/curve_formats.h"

#include "io/alembic/curve_cache.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>

#include "core/base/error.h"
#include "core/base/input_file.h"
#include "io/curves/curve_codecs.h"
#include "io/mesh/mesh_import.h"

namespace hairsr {

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

/// By extension only; Auto when the extension is not one of ours.
CurveFormat formatFromExtension(const std::filesystem::path& path) {
    const std::string ext = lower(path.extension().string());
    if (ext == ".hair") return CurveFormat::CyHair;
    if (ext == ".data") return CurveFormat::UscData;
    if (ext == ".tfx") return CurveFormat::TressFx;
    if (ext == ".obj") return CurveFormat::ObjPolylines;
    if (ext == ".abc") return CurveFormat::AlembicCache;
    return CurveFormat::Auto;
}

const char kHdf5Signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};

}  // namespace

CurveFormat parseCurveFormat(const std::string& name) {
    const std::string n = lower(name);
    if (n == "auto") return CurveFormat::Auto;
    if (n == "hair" || n == "cyhair") return CurveFormat::CyHair;
    if (n == "data" || n == "usc") return CurveFormat::UscData;
    if (n == "tfx" || n == "tressfx") return CurveFormat::TressFx;
    if (n == "obj") return CurveFormat::ObjPolylines;
    if (n == "abc" || n == "alembic") return CurveFormat::AlembicCache;
    throw ValueError("unknown curve format '" + name +
                     "': expected one of auto, hair, data, tfx, obj, abc");
}

std::string curveFormatName(CurveFormat f) {
    switch (f) {
        case CurveFormat::Auto: return "auto";
        case CurveFormat::CyHair: return "hair";
        case CurveFormat::UscData: return "data";
        case CurveFormat::TressFx: return "tfx";
        case CurveFormat::ObjPolylines: return "obj";
        case CurveFormat::AlembicCache: return "abc";
    }
    return "unknown";
}

CurveFormat detectCurveFormat(const std::filesystem::path& path) {
    char magic[8] = {};
    size_t got = 0;
    {
        std::FILE* fp = openInputFile(path);  // refuses FIFOs, devices, directories, ...
        got = std::fread(magic, 1, sizeof magic, fp);
        std::fclose(fp);
    }
    if (got >= 4 && std::memcmp(magic, "HAIR", 4) == 0) return CurveFormat::CyHair;
    // Alembic archives of either back end, whatever the extension says.
    if (got >= 8 && std::memcmp(magic, kHdf5Signature, 8) == 0) return CurveFormat::AlembicCache;
    if (got >= 5 && std::memcmp(magic, "Ogawa", 5) == 0) return CurveFormat::AlembicCache;
    const CurveFormat byExt = formatFromExtension(path);
    // TressFX has no magic, but its version field (float 4.0) is a strong hint when the
    // extension says nothing (a USC strand count of 0x40800000 would need 4 GB).
    float version = 0;
    std::memcpy(&version, magic, 4);
    if (byExt == CurveFormat::Auto && got >= 4 && version == 4.0f) return CurveFormat::TressFx;
    if (byExt == CurveFormat::Auto)
        throw FormatError(path.string() + ": cannot tell its curve format: no known magic and "
                          "the extension '" + path.extension().string() +
                          "' is not one of .hair, .data, .tfx, .obj, .abc (name the format)");
    return byExt;
}

StrandSet readCurves(const std::filesystem::path& path, CurveFormat format, double unitScale,
                     CurveReadInfo* infoOut) {
    if (!(std::isfinite(unitScale) && unitScale > 0))
        throw ValueError(path.string() + ": unitScale must be a finite factor > 0, got " +
                         std::to_string(unitScale));
    if (format == CurveFormat::Auto) format = detectCurveFormat(path);
    CurveReadInfo info;
    info.format = format;
    StrandSet strands;
    switch (format) {
        case CurveFormat::CyHair: strands = readCyHair(path, info); break;
        case CurveFormat::UscData: strands = readUscData(path, info); break;
        case CurveFormat::TressFx: strands = readTressFx(path, info); break;
        case CurveFormat::ObjPolylines:
            strands = readPolylines(path);
            info.fileStrands = strands.strandCount();
            break;
        case CurveFormat::AlembicCache:
            // A curve cache (HDF5 or Ogawa) as a groom: its first frame, with the root UVs
            // and guide ids it carries.
            strands = CurveCacheReader(path).frame(0);
            info.fileStrands = strands.strandCount();
            break;
        case CurveFormat::Auto: break;
    }
    if (unitScale != 1.0) {
        for (Vec3f& p : strands.positions) p = Vec3f(Vec3d(p) * unitScale);
        for (float& w : strands.widths) w = float(double(w) * unitScale);
    }
    strands.validate(path.string());
    if (infoOut) *infoOut = std::move(info);
    return strands;
}

void writeCurves(const std::filesystem::path& path, const StrandSet& strands, CurveFormat format) {
    if (format == CurveFormat::Auto) {
        format = formatFromExtension(path);
        if (format == CurveFormat::Auto)
            throw ValueError(path.string() + ": cannot tell the curve format to write from the "
                             "extension '" + path.extension().string() +
                             "' (use .hair, .data, .tfx or .obj, or name the format)");
    }
    if (format == CurveFormat::AlembicCache)
        throw FormatError(path.string() + ": writeCurves does not write Alembic caches; use "
                          "io/alembic's cache writer");
    strands.validate("writeCurves " + path.string());
    switch (format) {
        case CurveFormat::CyHair: writeCyHair(path, strands); break;
        case CurveFormat::UscData: writeUscData(path, strands); break;
        case CurveFormat::TressFx: writeTressFx(path, strands); break;
        case CurveFormat::ObjPolylines: writeObjPolylines(path, strands); break;
        default: break;
    }
}

}  // namespace hairsr
