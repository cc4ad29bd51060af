// SPDX-License-Identifier: GPL-3.0-or-later
// CurveCacheReader on Ogawa: finds the first curves object, checks its schema properties and
// reads samples through OgawaArchiveReader (which checks every offset and count).
#include "io/alembic/ogawa_curves.h"

#include <cmath>
#include <cstring>
#include <map>

#include "core/base/error.h"
#include "io/alembic/curve_cache_common.h"

namespace hairsr {

using abc::OgawaObject;
using abc::OgawaProperty;
using abc::Pod;

namespace {
constexpr int kMaxDepth = 64;           // object nesting walked when looking for curves
constexpr size_t kMaxObjects = 100000;  // objects visited at most
constexpr size_t kMaxPathLength = 16384; // bytes of an object path searched below

const char* podText(int pod) {
    static const char* const kNames[] = {"bool",  "uint8",   "int8",    "uint16", "int16",
                                         "uint32", "int32",  "uint64",  "int64",  "float16",
                                         "float32", "float64", "string", "wstring"};
    return pod >= 0 && pod <= 13 ? kNames[pod] : "unknown";
}

bool isCurvesObject(const std::string& meta) {
    const auto kv = abc::parseMetadata(meta);
    auto title = kv.find("schemaObjTitle");
    auto schema = kv.find("schema");
    return (title != kv.end() && title->second == "AbcGeom_Curve_v2:.geom") ||
           (schema != kv.end() && schema->second == "AbcGeom_Curve_v2");
}
}  // namespace

CurveCacheReader::OgawaCurves::OgawaCurves(std::shared_ptr<const abc::ogawa::Reader> file)
    : mArchive(std::move(file)) {
    mInfo.format = CacheFormat::Ogawa;
    const auto kv = abc::parseMetadata(mArchive.archiveMeta());
    auto get = [&](const char* k) {
        auto it = kv.find(k);
        return it == kv.end() ? std::string() : it->second;
    };
    mInfo.application = get("_ai_Application");
    mInfo.description = get("_ai_Description");
    mInfo.alembicVersion = get("_ai_AlembicVersion");
    mInfo.metresPerUnit = abc::parseMetresPerUnit(get(abc::kUnitsMetaKey));
    const auto& ts = mArchive.timeSamplings();
    mInfo.timeSamplings = int(ts.size()) - 1;
    for (const auto& t : ts) mInfo.maxSamples.push_back(int64_t(t.maxSamples));
    findCurves();
    readGeom();
}

void CurveCacheReader::OgawaCurves::bad(const std::string& what) const {
    throw FormatError(mArchive.fileName() + ": " + what);
}

void CurveCacheReader::OgawaCurves::findCurves() {
    // Depth-first, children in file order (as the HDF5 reader does), without recursion. The
    // stack holds group references and indices into `nodes` (name + parent, for the path),
    // and both are bounded by kMaxObjects: a cyclic or exploding object graph costs at most
    // that many header reads and entries. Names are interned, so a small cyclic file cannot
    // make them fill memory.
    struct Node {
        int name;
        int parent;
    };
    std::vector<std::string> names{""};
    std::map<std::string, int> nameIds;
    auto intern = [&](const std::string& n) {
        auto [it, fresh] = nameIds.emplace(n, int(names.size()));
        if (fresh) names.push_back(n);
        return it->second;
    };
    struct Item {
        uint64_t group;
        int node, depth;
        bool curves;
    };
    std::vector<Node> nodes{{0, -1}};
    std::vector<Item> stack{{mArchive.top().group, 0, 0, false}};
    auto pathOf = [&](int n) {
        std::string path;
        for (; n > 0; n = nodes[size_t(n)].parent)
            path = "/" + names[size_t(nodes[size_t(n)].name)] + path;
        return path.empty() ? std::string("/") : path;
    };
    while (!stack.empty()) {
        const Item it = stack.back();
        stack.pop_back();
        if (it.curves) {
            mCurves.group = it.group;
            mCurves.path = pathOf(it.node);
            mCurves.name = names[size_t(nodes[size_t(it.node)].name)];
            mInfo.curvesPath = mCurves.path;
            return;
        }
        if (it.depth >= kMaxDepth) continue;
        OgawaObject o;
        o.group = it.group;
        o.path = pathOf(it.node);
        if (o.path.size() > kMaxPathLength) continue;  // as deep as the depth limit allows
        const auto kids = mArchive.children(o);
        if (nodes.size() + kids.size() > kMaxObjects)
            bad("more than " + std::to_string(kMaxObjects) + " objects searched for curves");
        for (auto k = kids.rbegin(); k != kids.rend(); ++k) {
            nodes.push_back({intern(k->name), it.node});
            stack.push_back({k->group, int(nodes.size() - 1), it.depth + 1, isCurvesObject(k->meta)});
        }
    }
    bad("no curves object (AbcGeom_Curve_v2) in the archive");
}

void CurveCacheReader::OgawaCurves::readGeom() {
    const std::string& path = mInfo.curvesPath;
    const OgawaProperty* geom = nullptr;
    const auto top = mArchive.properties(mCurves);
    for (const auto& p : top)
        if (p.name == ".geom" && p.kind == 0) geom = &p;
    if (!geom) bad("curves object " + path + " has no .geom compound");
    const auto props = mArchive.properties(*geom);
    auto find = [&](const char* name) -> const OgawaProperty* {
        for (const auto& p : props)
            if (p.name == name) return &p;
        return nullptr;
    };
    auto require = [&](const char* name, int kind, Pod pod, int extent) {
        const OgawaProperty* p = find(name);
        if (!p) bad("curves " + path + " have no " + name + " property");
        if (p->kind != kind)
            bad("property " + p->path + " is a " +
                (p->kind == 0 ? "compound" : p->kind == 1 ? "scalar" : "array") +
                " property, expected " + (kind == 1 ? "scalar" : "array"));
        if (p->pod != int(pod) || p->extent != extent)
            bad("property " + p->path + " holds " + podText(p->pod) + " x " +
                std::to_string(p->extent) + ", expected " + podText(int(pod)) + " x " +
                std::to_string(extent));
        if (p->numSamples == 0) bad("property " + p->path + " has no samples");
        return *p;
    };
    mP = require("P", 2, Pod::F32, 3);
    mNVertices = require("nVertices", 2, Pod::I32, 1);
    mBasis = require("curveBasisAndType", 1, Pod::U8, 4);
    mBounds = require(".selfBnds", 1, Pod::F64, 6);
    if (mNVertices.firstChanged != 0)
        bad(path + ": nVertices changes over time (varying topology is not supported)");
    if (const OgawaProperty* w = find("width"); w && w->kind != 0) {
        mWidth = require("width", 2, Pod::F32, 1);
        mInfo.hasWidths = true;
        mInfo.widthScope = abc::geoScopeOf(w->meta);
    }
    if (find(".velocities")) {
        mVelocities = require(".velocities", 2, Pod::F32, 3);
        mInfo.hasVelocities = true;
    }
    if (const OgawaProperty* uv = find("uv"); uv && uv->kind == 2 && uv->numSamples > 0) {
        mUv = require("uv", 2, Pod::F32, 2);
        mHasUv = true;
        mInfo.uvScope = abc::geoScopeOf(uv->meta);
    }
    if (const OgawaProperty* arb = find(".arbGeomParams"); arb && arb->kind == 0) {
        for (const auto& p : mArchive.properties(*arb)) {
            CurveAttributeInfo a;
            a.name = p.name;
            a.scope = abc::geoScopeOf(p.meta);
            a.indexed = p.kind == 0;
            if (p.kind == 0) {
                // An indexed parameter: the type is that of its .vals.
                for (const auto& v : mArchive.properties(p))
                    if (v.name == ".vals") {
                        a.pod = podText(v.pod);
                        a.extent = v.extent;
                    }
            } else {
                a.pod = podText(p.pod);
                a.extent = p.extent;
            }
            mInfo.attributes.push_back(std::move(a));
            mArb.push_back(p);
        }
    }
    if (const OgawaProperty* up = find(".userProperties"); up && up->kind == 0) {
        for (const auto& p : mArchive.properties(*up)) {
            if (p.name != abc::kUnitsUserProperty || p.kind != 1 || p.extent != 1 ||
                p.numSamples == 0)
                continue;
            double v = 0;
            if (p.pod == int(Pod::F64)) {
                mArchive.readScalar(p, 0, &v);
            } else if (p.pod == int(Pod::F32)) {
                float f = 0;
                mArchive.readScalar(p, 0, &f);
                v = f;
            }
            if (std::isfinite(v) && v > 0) mInfo.metresPerUnit = v;
        }
    }

    mInfo.frames = int(mP.numSamples);
    const auto& t = mArchive.timeSamplings()[mP.timeSampling];
    if (!t.uniform())
        bad("time sampling " + std::to_string(mP.timeSampling) +
            " is cyclic or acyclic; only uniform sampling is supported");
    mInfo.fps = 1.0 / t.timePerCycle;
    mInfo.startTime = t.times[0];
    mInfo.firstFrame = int(std::lround(mInfo.startTime * mInfo.fps));

    const uint64_t curves = mArchive.arrayElements(mNVertices, 0);
    mInfo.nVertices.resize(size_t(curves));
    mArchive.readArray(mNVertices, 0, mInfo.nVertices.data(), curves);
    uint64_t total = 0;
    for (size_t s = 0; s < mInfo.nVertices.size(); ++s) {
        if (mInfo.nVertices[s] < 0)
            bad("nVertices[" + std::to_string(s) + "] = " + std::to_string(mInfo.nVertices[s]) +
                " is negative");
        total += uint64_t(mInfo.nVertices[s]);
    }
    if (total > 0xffffffffull) bad("more than 2^32-1 points");
    if (total * 12 > mArchive.fileSize())
        bad("nVertices adds up to " + std::to_string(total) + " points, more than the " +
            std::to_string(mArchive.fileSize()) + "-byte file can hold");
    mPoints = size_t(total);
    uint8_t basis[4];
    mArchive.readScalar(mBasis, 0, basis);
    mInfo.curveType = basis[0];
    mInfo.wrap = basis[1];
    mInfo.basis = basis[2];
    abc::checkLinearCurves(mArchive.fileName(), path, basis[0], basis[1], basis[2]);
}

void CurveCacheReader::OgawaCurves::checkSample(int sample) const {
    if (sample < 0 || sample >= mInfo.frames)
        throw ValueError(mArchive.fileName() + ": sample " + std::to_string(sample) +
                         " is outside [0, " + std::to_string(mInfo.frames) + ")");
}

uint32_t CurveCacheReader::OgawaCurves::clamp(const OgawaProperty& p, int sample) {
    return std::min(uint32_t(sample), p.numSamples - 1);
}

void CurveCacheReader::OgawaCurves::readPositions(int sample, std::vector<Vec3f>& out) const {
    checkSample(sample);
    out.resize(mPoints);  // bounded: mPoints x 12 bytes fit in the file
    mArchive.readArray(mP, uint32_t(sample), out.data(), mPoints);
}

void CurveCacheReader::OgawaCurves::readVelocities(int sample, std::vector<Vec3f>& out) const {
    checkSample(sample);
    out.assign(mPoints, Vec3f());
    if (!mInfo.hasVelocities) return;
    mArchive.readArray(mVelocities, clamp(mVelocities, sample), out.data(), mPoints);
}

std::vector<float> CurveCacheReader::OgawaCurves::widths() const {
    if (!mInfo.hasWidths) return {};
    const uint64_t n = mArchive.arrayElements(mWidth, 0);
    std::vector<float> out(static_cast<size_t>(n));
    mArchive.readArray(mWidth, 0, out.data(), n);
    return out;
}

Box3d CurveCacheReader::OgawaCurves::bounds(int sample) const {
    checkSample(sample);
    double v[6];
    mArchive.readScalar(mBounds, clamp(mBounds, sample), v);
    Box3d b;
    b.min = Vec3d(v[0], v[1], v[2]);
    b.max = Vec3d(v[3], v[4], v[5]);
    return b;
}

std::vector<Vec2f> CurveCacheReader::OgawaCurves::rootUVs() const {
    if (!mHasUv) return {};
    const uint64_t n = mArchive.arrayElements(mUv, 0);
    std::vector<Vec2f> values(static_cast<size_t>(n));
    mArchive.readArray(mUv, 0, values.data(), n);
    return abc::rootUVsFromScope(mInfo, mInfo.uvScope, values);
}

CurveAttribute CurveCacheReader::OgawaCurves::attribute(const std::string& name) const {
    for (size_t i = 0; i < mArb.size(); ++i) {
        const OgawaProperty& p = mArb[i];
        if (p.name != name) continue;
        const CurveAttributeInfo& a = mInfo.attributes[i];
        if (a.indexed) bad("attribute " + p.path + " is indexed (.vals + .indices): not read");
        if (p.pod != int(Pod::I32) && p.pod != int(Pod::F32))
            bad("attribute " + p.path + " holds " + podText(p.pod) +
                "; hairsr reads int32 and float32 attributes");
        if (p.extent > 4) bad("attribute " + p.path + " has extent " + std::to_string(p.extent) + " (at most 4)");
        CurveAttribute out;
        out.name = p.name;
        out.scope = a.scope;
        out.extent = p.extent;
        out.isInt = p.pod == int(Pod::I32);
        if (p.numSamples == 0) bad("attribute " + p.path + " has no samples");
        const uint64_t n = mArchive.arrayElements(p, 0);
        const size_t expected = a.scope == "uni"   ? mInfo.nVertices.size()
                                : a.scope == "con" ? 1
                                : (a.scope == "vtx" || a.scope == "var") ? mPoints
                                                                         : size_t(-1);
        if (n != expected)
            bad("attribute " + p.path + " (scope " + a.scope + ") holds " + std::to_string(n) +
                " elements for " + std::to_string(mInfo.nVertices.size()) + " curves and " +
                std::to_string(mPoints) + " points");
        const size_t values = size_t(n) * size_t(p.extent);
        if (out.isInt) {
            out.ints.resize(values);
            mArchive.readArray(p, 0, out.ints.data(), n);
        } else {
            out.floats.resize(values);
            mArchive.readArray(p, 0, out.floats.data(), n);
        }
        return out;
    }
    throw ValueError(mArchive.fileName() + ": curves " + mInfo.curvesPath +
                     " have no attribute '" + name + "' in .arbGeomParams");
}

}  // namespace hairsr
