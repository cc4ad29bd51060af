// SPDX-License-Identifier: GPL-3.0-or-later
// CurveCacheWriter: the AbcGeom Xform + Curves schemas on top of abc::ArchiveWriter (HDF5) or
// abc::OgawaArchiveWriter (Ogawa), which share one interface (Sink below).
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <optional>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "io/alembic/abc_archive.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/curve_cache_common.h"
#include "io/alembic/ogawa_archive.h"

#ifndef HAIRSR_VERSION
#define HAIRSR_VERSION "0.0.0"
#endif

namespace hairsr {

namespace {
using abc::Pod;

/// The archive calls the curve writer makes, for either back end.
class Sink {
public:
    using Handle = int;
    virtual ~Sink() = default;
    virtual uint32_t addUniformTimeSampling(double timePerSample, double startTime) = 0;
    virtual Handle top() const = 0;
    virtual Handle createObject(Handle parent, const std::string& name, const std::string& meta) = 0;
    virtual Handle properties(Handle object) = 0;
    virtual Handle createCompound(Handle parent, const std::string& name, const std::string& meta) = 0;
    virtual Handle createArray(Handle compound, const std::string& name, Pod pod, int extent,
                               const std::string& meta, uint32_t ts) = 0;
    virtual Handle createScalar(Handle compound, const std::string& name, Pod pod, int extent,
                                const std::string& meta, uint32_t ts) = 0;
    virtual void setArraySample(Handle p, const void* data, size_t elements) = 0;
    virtual void setScalarSample(Handle p, const void* data) = 0;
    virtual void repeatSample(Handle p) = 0;
    virtual void close() = 0;
};

template <typename Archive>
class SinkOf final : public Sink {
public:
    SinkOf(const std::filesystem::path& file, const std::string& meta, bool bypassPageCache)
        : mA(file, meta, abc::kAlembicReleaseVersion, bypassPageCache) {}
    uint32_t addUniformTimeSampling(double tps, double start) override {
        return mA.addUniformTimeSampling(tps, start);
    }
    Handle top() const override { return mA.top(); }
    Handle createObject(Handle parent, const std::string& name, const std::string& meta) override {
        return mA.createObject(parent, name, meta);
    }
    Handle properties(Handle object) override { return mA.properties(object); }
    Handle createCompound(Handle parent, const std::string& name, const std::string& meta) override {
        return mA.createCompound(parent, name, meta);
    }
    Handle createArray(Handle c, const std::string& name, Pod pod, int extent,
                       const std::string& meta, uint32_t ts) override {
        return mA.createArray(c, name, pod, extent, meta, ts);
    }
    Handle createScalar(Handle c, const std::string& name, Pod pod, int extent,
                        const std::string& meta, uint32_t ts) override {
        return mA.createScalar(c, name, pod, extent, meta, ts);
    }
    void setArraySample(Handle p, const void* data, size_t elements) override {
        mA.setArraySample(p, data, elements);
    }
    void setScalarSample(Handle p, const void* data) override { mA.setScalarSample(p, data); }
    void repeatSample(Handle p) override { mA.repeatSample(p); }
    void close() override { mA.close(); }

private:
    Archive mA;
};

constexpr const char* kXformMeta = "schema=AbcGeom_Xform_v3;schemaObjTitle=AbcGeom_Xform_v3:.xform";
constexpr const char* kCurvesMeta =
    "schema=AbcGeom_Curve_v2;schemaBaseType=AbcGeom_GeomBase_v1;"
    "schemaObjTitle=AbcGeom_Curve_v2:.geom";
constexpr const char* kGeomMeta = "schema=AbcGeom_Curve_v2;schemaBaseType=AbcGeom_GeomBase_v1";
constexpr const char* kWidthMeta =
    "arrayExtent=1;geoScope=vtx;isGeomParam=true;podExtent=1;podName=float32_t";
/// A float2 per curve, as OV2fGeomParam writes it with uniform scope.
constexpr const char* kUvMeta =
    "arrayExtent=1;geoScope=uni;interpretation=vector;isGeomParam=true;podExtent=2;"
    "podName=float32_t";

/// Metadata of a per-curve (uniform) geometry parameter, in Alembic's sorted key order.
std::string uniformParamMeta(bool isInt, int extent) {
    return std::string("arrayExtent=1;geoScope=uni;isGeomParam=true;podExtent=") +
           std::to_string(extent) + ";podName=" + (isInt ? "int32_t" : "float32_t");
}

/// Shortest decimal text that reads back as `v`.
std::string exactText(double v) {
    char buf[64];
    for (int digits = 15; digits <= 17; ++digits) {
        std::snprintf(buf, sizeof buf, "%.*g", digits, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}
/// Linear, non-periodic; basis bytes as OCurves writes them by default (layout doc §3.11).
constexpr uint8_t kBasisAndType[4] = {1, 0, 1, 1};

void checkMetaValue(const std::string& file, const char* option, const std::string& v) {
    if (v.find_first_of(";=") != std::string::npos)
        throw ValueError(file + ": CurveCacheOptions." + option + " '" + v +
                         "' must not contain ';' or '=' (Alembic metadata separators)");
}

void checkObjectName(const std::string& file, const char* option, const std::string& v) {
    if (v.empty() || v.find('/') != std::string::npos || v == ".prop" || v == "." || v == "..")
        throw ValueError(file + ": CurveCacheOptions." + option + " '" + v +
                         "' is not a valid object name (non-empty, no '/', not '.prop')");
}

std::string nowCtime() {
    std::time_t t = std::time(nullptr);
    std::tm tm{};
    localtime_r(&t, &tm);
    char buf[64];
    std::strftime(buf, sizeof buf, "%a %b %e %H:%M:%S %Y", &tm);
    return buf;
}
}  // namespace

struct CurveCacheWriter::Impl {
    CurveCacheOptions opt;
    std::string file;  // the target, for messages
    std::vector<int32_t> nVertices;
    std::vector<float> widths;  // freed after frame 0
    size_t points = 0;
    AtomicFile atomic;
    std::unique_ptr<Sink> archive;  // destroyed before `atomic` removes the file
    Sink::Handle hP = -1, hNVertices = -1, hBasis = -1, hBounds = -1, hWidth = -1,
                 hVelocities = -1, hUv = -1, hUnits = -1;
    std::vector<Sink::Handle> hAttributes;  // [opt.attributes]; their values freed after frame 0
    std::vector<Vec3f> previous;    // [points] last frame, for backward-difference velocities
    std::vector<Vec3f> velocities;  // [points] scratch
    int frames = 0;
    bool finished = false, failed = false;

    explicit Impl(const std::filesystem::path& path) : file(path.string()), atomic(path) {}

    /// Strand and point-in-strand of global point `i`.
    std::pair<size_t, size_t> locate(size_t i) const {
        size_t start = 0;
        for (size_t s = 0; s < nVertices.size(); ++s) {
            if (i < start + size_t(nVertices[s])) return {s, i - start};
            start += size_t(nVertices[s]);
        }
        return {nVertices.size(), 0};
    }

    void checkFinite(const Vec3f* v, const char* what) const {
        for (size_t i = 0; i < points; ++i) {
            if (isFinite(v[i])) continue;
            auto [s, k] = locate(i);
            char buf[128];
            std::snprintf(buf, sizeof buf, "(%g, %g, %g)", double(v[i].x), double(v[i].y),
                          double(v[i].z));
            throw ValueError(file + ": frame " + std::to_string(opt.firstFrame + frames) +
                             " (sample " + std::to_string(frames) + "), strand " +
                             std::to_string(s) + ", point " + std::to_string(k) + ": " + what +
                             " " + buf + " is not finite");
        }
    }
};

CurveCacheWriter::CurveCacheWriter(const std::filesystem::path& path,
                                   std::vector<int32_t> nVertices, std::vector<float> widths,
                                   CurveCacheOptions options)
    : mImpl(std::make_unique<Impl>(path)) {
    Impl& m = *mImpl;
    m.opt = std::move(options);
    const std::string& f = m.file;
    if (!(std::isfinite(m.opt.fps) && m.opt.fps > 0))
        throw ValueError(f + ": CurveCacheOptions.fps = " + std::to_string(m.opt.fps) +
                         " samples/s must be finite and > 0");
    const bool exactTime = m.opt.timePerSample != 0 || m.opt.startTime != 0;
    if (exactTime && !(std::isfinite(m.opt.timePerSample) && m.opt.timePerSample > 0 &&
                       std::isfinite(m.opt.startTime)))
        throw ValueError(f + ": CurveCacheOptions.timePerSample = " +
                         std::to_string(m.opt.timePerSample) + " s must be finite and > 0 " +
                         "(and startTime finite)");
    checkMetaValue(f, "application", m.opt.application);
    checkMetaValue(f, "description", m.opt.description);
    checkMetaValue(f, "dateWritten", m.opt.dateWritten);
    checkObjectName(f, "xformName", m.opt.xformName);
    checkObjectName(f, "curvesName", m.opt.curvesName);
    if (!(std::isfinite(m.opt.metresPerUnit) && m.opt.metresPerUnit > 0))
        throw ValueError(f + ": CurveCacheOptions.metresPerUnit = " +
                         std::to_string(m.opt.metresPerUnit) + " must be finite and > 0");
    if (!std::isfinite(m.opt.defaultWidth))
        throw ValueError(f + ": CurveCacheOptions.defaultWidth must be finite (scene units)");

    uint64_t total = 0;
    for (size_t s = 0; s < nVertices.size(); ++s) {
        if (nVertices[s] < 1)
            throw ValueError(f + ": strand " + std::to_string(s) + " has " +
                             std::to_string(nVertices[s]) + " points (nVertices must be >= 1)");
        total += uint64_t(nVertices[s]);
    }
    if (total > std::numeric_limits<uint32_t>::max())
        throw ValueError(f + ": " + std::to_string(total) + " points exceed the limit of 2^32-1");
    m.points = size_t(total);
    if (!widths.empty() && widths.size() != m.points)
        throw ValueError(f + ": " + std::to_string(widths.size()) + " widths for " +
                         std::to_string(m.points) + " points (give one per point, or none)");
    for (size_t i = 0; i < widths.size(); ++i)
        if (!std::isfinite(widths[i]) || widths[i] < 0) {
            m.nVertices = nVertices;
            auto [s, k] = m.locate(i);
            throw ValueError(f + ": strand " + std::to_string(s) + ", point " +
                             std::to_string(k) + ": width " + std::to_string(widths[i]) +
                             " scene units must be finite and >= 0");
        }
    const size_t curveCount = nVertices.size();
    auto perCurve = [&](const char* option, size_t values, size_t extent) {
        if (values != 0 && values != curveCount * extent)
            throw ValueError(f + ": CurveCacheOptions." + option + " holds " +
                             std::to_string(values) + " values for " + std::to_string(curveCount) +
                             " curves (give " + std::to_string(extent) + " per curve, or none)");
    };
    perCurve("rootUVs", m.opt.rootUVs.size(), 1);
    perCurve("strandIds", m.opt.strandIds.size(), 1);
    perCurve("guideIds", m.opt.guideIds.size(), 1);
    for (size_t c = 0; c < m.opt.rootUVs.size(); ++c)
        if (!std::isfinite(m.opt.rootUVs[c].x) || !std::isfinite(m.opt.rootUVs[c].y))
            throw ValueError(f + ": strand " + std::to_string(c) + ": root uv is not finite");
    std::vector<std::string> names{abc::kStrandIdName, abc::kGuideIdName};
    for (size_t i = 0; i < m.opt.attributes.size(); ++i) {
        const CurveAttribute& a = m.opt.attributes[i];
        const std::string what = "CurveCacheOptions.attributes[" + std::to_string(i) + "] '" +
                                 a.name + "'";
        if (a.name.empty() || a.name.find('/') != std::string::npos)
            throw ValueError(f + ": " + what + ": a name must be non-empty without '/'");
        for (const auto& n : names)
            if (n == a.name)
                throw ValueError(f + ": " + what + ": the name is " +
                                 (n == abc::kStrandIdName || n == abc::kGuideIdName
                                      ? "reserved (use strandIds / guideIds)"
                                      : "used twice"));
        names.push_back(a.name);
        if (a.extent < 1 || a.extent > 4)
            throw ValueError(f + ": " + what + ": extent " + std::to_string(a.extent) +
                             " is outside [1, 4]");
        if (a.scope != "uni")
            throw ValueError(f + ": " + what + ": scope '" + a.scope +
                             "': the writer stores per-curve attributes only (uni)");
        if ((a.isInt ? a.floats.size() : a.ints.size()) != 0)
            throw ValueError(f + ": " + what + ": values in both ints and floats");
        const size_t values = a.isInt ? a.ints.size() : a.floats.size();
        if (values != curveCount * size_t(a.extent))
            throw ValueError(f + ": " + what + " holds " + std::to_string(values) +
                             " values for " + std::to_string(curveCount) + " curves x extent " +
                             std::to_string(a.extent));
        if (!a.isInt)
            for (size_t k = 0; k < a.floats.size(); ++k)
                if (!std::isfinite(a.floats[k]))
                    throw ValueError(f + ": " + what + ": strand " +
                                     std::to_string(k / size_t(a.extent)) + ": value not finite");
    }
    m.nVertices = std::move(nVertices);
    m.widths = std::move(widths);
    if (m.widths.empty() && m.points > 0) {
        // Widths are always written: TDs' tools (and renderers) expect them.
        const double w = m.opt.defaultWidth > 0 ? m.opt.defaultWidth
                                                : kDefaultHairWidthMetres / m.opt.metresPerUnit;
        if (!(std::isfinite(w) && w <= double(std::numeric_limits<float>::max())))
            throw ValueError(f + ": the default width " + std::to_string(w) +
                             " scene units does not fit a float");
        m.widths.assign(m.points, float(w));
    }

    char fps[64];
    std::snprintf(fps, sizeof fps, "%f", m.opt.fps);
    // Alembic sorts the keys and leaves out empty values.
    std::string meta = "_ai_AlembicVersion=" + abc::alembicVersionString();
    if (!m.opt.application.empty()) meta += ";_ai_Application=" + m.opt.application;
    meta += std::string(";_ai_DCC_FPS=") + fps;
    meta += ";_ai_DateWritten=" + (m.opt.dateWritten.empty() ? nowCtime() : m.opt.dateWritten);
    if (!m.opt.description.empty()) meta += ";_ai_Description=" + m.opt.description;
    meta += std::string(";") + abc::kUnitsMetaKey + "=" + exactText(m.opt.metresPerUnit);
    meta += std::string(";") + abc::kVersionMetaKey + "=" + HAIRSR_VERSION;

    if (m.opt.format == CacheFormat::Ogawa)
        m.archive = std::make_unique<SinkOf<abc::OgawaArchiveWriter>>(m.atomic.tempPath(), meta,
                                                                   m.opt.bypassPageCache);
    else
        m.archive = std::make_unique<SinkOf<abc::ArchiveWriter>>(m.atomic.tempPath(), meta,
                                                                   m.opt.bypassPageCache);
    Sink& a = *m.archive;
    const uint32_t ts =
        exactTime ? a.addUniformTimeSampling(m.opt.timePerSample, m.opt.startTime)
                  : a.addUniformTimeSampling(1.0 / m.opt.fps,
                                             double(m.opt.firstFrame) / m.opt.fps);

    auto xform = a.createObject(a.top(), m.opt.xformName, kXformMeta);
    auto xc = a.createCompound(a.properties(xform), ".xform", "schema=AbcGeom_Xform_v3");
    auto inherits = a.createScalar(xc, ".inherits", Pod::Bool, 1, "", ts);
    const uint8_t one = 1;
    a.setScalarSample(inherits, &one);

    auto curves = a.createObject(xform, m.opt.curvesName, kCurvesMeta);
    auto geom = a.createCompound(a.properties(curves), ".geom", kGeomMeta);
    m.hBounds = a.createScalar(geom, ".selfBnds", Pod::F64, 6, "interpretation=box", ts);
    m.hP = a.createArray(geom, "P", Pod::F32, 3, "geoScope=vtx;interpretation=point", ts);
    m.hNVertices = a.createArray(geom, "nVertices", Pod::I32, 1, "", ts);
    m.hBasis = a.createScalar(geom, "curveBasisAndType", Pod::U8, 4, "", ts);
    m.hVelocities = a.createArray(geom, ".velocities", Pod::F32, 3, "interpretation=vector", ts);
    // Empty caches (no points) have no width to give; every other cache has one.
    if (!m.widths.empty()) m.hWidth = a.createArray(geom, "width", Pod::F32, 1, kWidthMeta, ts);
    if (!m.opt.rootUVs.empty()) m.hUv = a.createArray(geom, "uv", Pod::F32, 2, kUvMeta, ts);
    // Ids and attributes: int32 / float32 geometry parameters, one value per curve.
    {
        std::vector<CurveAttribute> all;
        auto ids = [&](const char* name, std::vector<int32_t>& values) {
            if (values.empty()) return;
            CurveAttribute id;
            id.name = name;
            id.isInt = true;
            id.ints = std::move(values);
            all.push_back(std::move(id));
        };
        ids(abc::kStrandIdName, m.opt.strandIds);
        ids(abc::kGuideIdName, m.opt.guideIds);
        for (auto& at : m.opt.attributes) all.push_back(std::move(at));
        m.opt.attributes = std::move(all);
    }
    if (!m.opt.attributes.empty()) {
        auto arb = a.createCompound(geom, ".arbGeomParams", "");
        for (const CurveAttribute& at : m.opt.attributes)
            m.hAttributes.push_back(a.createArray(arb, at.name, at.isInt ? Pod::I32 : Pod::F32,
                                                  at.extent,
                                                  uniformParamMeta(at.isInt, at.extent), ts));
    }
    auto user = a.createCompound(geom, ".userProperties", "");
    m.hUnits = a.createScalar(user, abc::kUnitsUserProperty, Pod::F64, 1, "", ts);
}

CurveCacheWriter::~CurveCacheWriter() {
    if (!mImpl) return;
    mImpl->archive.reset();  // closes the HDF5 file; `atomic` then removes the temporary
}

void CurveCacheWriter::writeFrame(const Vec3f* positions, const Vec3f* velocities) {
    Impl& m = *mImpl;
    if (m.finished)
        throw ValueError(m.file + ": writeFrame() after finish()");
    if (m.failed)
        throw IoError(m.file + ": the cache is unusable after an earlier write failure");
    if (!positions && m.points > 0)
        throw ValueError(m.file + ": frame " + std::to_string(m.opt.firstFrame + m.frames) +
                         ": positions are null");
    // Everything is checked before anything is written: a ValueError leaves the writer usable.
    if (m.points > 0) {
        m.checkFinite(positions, "position");
        if (velocities) {
            m.checkFinite(velocities, "velocity");
        } else if (m.opt.velocitiesGiven) {
            throw ValueError(m.file + ": frame " + std::to_string(m.opt.firstFrame + m.frames) +
                             ": velocities are null (CurveCacheOptions::velocitiesGiven promises them)");
        } else {
            m.velocities.resize(m.points);
            if (m.frames == 0 || m.previous.size() != m.points) {
                std::fill(m.velocities.begin(), m.velocities.end(), Vec3f());
            } else {
                const float fps = float(m.opt.fps);
                for (size_t i = 0; i < m.points; ++i)
                    m.velocities[i] = (positions[i] - m.previous[i]) * fps;
            }
            m.checkFinite(m.velocities.data(), "velocity (backward difference)");
            velocities = m.velocities.data();
        }
    }
    Box3d box;
    if (m.points == 0) {
        box.min = Vec3d(std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                        std::numeric_limits<double>::max());
        box.max = box.min * -1.0;
    }
    for (size_t i = 0; i < m.points; ++i) box.extend(Vec3d(positions[i]));
    const double bounds[6] = {box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z};

    Sink& a = *m.archive;
    try {
        a.setScalarSample(m.hBounds, bounds);
        a.setArraySample(m.hP, positions, m.points);
        if (m.frames == 0) {
            a.setArraySample(m.hNVertices, m.nVertices.data(), m.nVertices.size());
            a.setScalarSample(m.hBasis, kBasisAndType);
            if (m.hWidth >= 0) a.setArraySample(m.hWidth, m.widths.data(), m.widths.size());
            std::vector<float>().swap(m.widths);
            if (m.hUv >= 0) a.setArraySample(m.hUv, m.opt.rootUVs.data(), m.opt.rootUVs.size());
            std::vector<Vec2f>().swap(m.opt.rootUVs);
            for (size_t i = 0; i < m.hAttributes.size(); ++i) {
                CurveAttribute& at = m.opt.attributes[i];
                if (at.isInt)
                    a.setArraySample(m.hAttributes[i], at.ints.data(), at.elements());
                else
                    a.setArraySample(m.hAttributes[i], at.floats.data(), at.elements());
                std::vector<int32_t>().swap(at.ints);
                std::vector<float>().swap(at.floats);
            }
            a.setScalarSample(m.hUnits, &m.opt.metresPerUnit);
        } else {
            a.repeatSample(m.hNVertices);
            a.repeatSample(m.hBasis);
            if (m.hWidth >= 0) a.repeatSample(m.hWidth);
            if (m.hUv >= 0) a.repeatSample(m.hUv);
            for (auto h : m.hAttributes) a.repeatSample(h);
            a.repeatSample(m.hUnits);
        }
        a.setArraySample(m.hVelocities, velocities, m.points);
    } catch (...) {
        m.failed = true;
        throw;
    }
    if (m.points > 0 && !m.opt.velocitiesGiven) m.previous.assign(positions, positions + m.points);
    ++m.frames;
}

void CurveCacheWriter::finish() {
    Impl& m = *mImpl;
    if (m.finished) return;
    if (m.failed)
        throw IoError(m.file + ": cannot finish a cache after an earlier write failure");
    if (m.frames == 0)
        throw ValueError(m.file + ": finish() with no frame written (a cache needs >= 1 frame)");
    m.archive->close();
    m.atomic.commit();
    m.finished = true;
    std::vector<Vec3f>().swap(m.previous);
    std::vector<Vec3f>().swap(m.velocities);
}

int CurveCacheWriter::framesWritten() const { return mImpl->frames; }
size_t CurveCacheWriter::curveCount() const { return mImpl->nVertices.size(); }
size_t CurveCacheWriter::pointCount() const { return mImpl->points; }
CacheFormat CurveCacheWriter::format() const { return mImpl->opt.format; }
size_t CurveCacheWriter::bufferedBytes() const {
    size_t attributes = mImpl->opt.rootUVs.capacity() * sizeof(Vec2f);
    for (const auto& a : mImpl->opt.attributes)
        attributes += a.ints.capacity() * sizeof(int32_t) + a.floats.capacity() * sizeof(float);
    return (mImpl->previous.capacity() + mImpl->velocities.capacity()) * sizeof(Vec3f) +
           mImpl->widths.capacity() * sizeof(float) + attributes;
}

}  // namespace hairsr
