// SPDX-License-Identifier: GPL-3.0-or-later
// CurveCacheWriter: the AbcGeom Xform + Curves schemas on top of abc::ArchiveWriter.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <optional>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "io/alembic/abc_archive.h"
#include "io/alembic/curve_cache.h"

#ifndef HAIRSR_VERSION
#define HAIRSR_VERSION "0.0.0"
#endif

namespace hairsr {

namespace {
using abc::ArchiveWriter;
using abc::Pod;

constexpr const char* kXformMeta = "schema=AbcGeom_Xform_v3;schemaObjTitle=AbcGeom_Xform_v3:.xform";
constexpr const char* kCurvesMeta =
    "schema=AbcGeom_Curve_v2;schemaBaseType=AbcGeom_GeomBase_v1;"
    "schemaObjTitle=AbcGeom_Curve_v2:.geom";
constexpr const char* kGeomMeta = "schema=AbcGeom_Curve_v2;schemaBaseType=AbcGeom_GeomBase_v1";
constexpr const char* kWidthMeta =
    "arrayExtent=1;geoScope=vtx;isGeomParam=true;podExtent=1;podName=float32_t";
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
    std::unique_ptr<ArchiveWriter> archive;  // destroyed before `atomic` removes the file
    ArchiveWriter::Handle hP = -1, hNVertices = -1, hBasis = -1, hBounds = -1, hWidth = -1,
                          hVelocities = -1;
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
    m.nVertices = std::move(nVertices);
    m.widths = std::move(widths);

    char fps[64];
    std::snprintf(fps, sizeof fps, "%f", m.opt.fps);
    // Alembic sorts the keys and leaves out empty values.
    std::string meta = std::string("_ai_AlembicVersion=hairsr ") + HAIRSR_VERSION +
                       " (Alembic 1.8 HDF5 layout, file version -8)";
    if (!m.opt.application.empty()) meta += ";_ai_Application=" + m.opt.application;
    meta += std::string(";_ai_DCC_FPS=") + fps;
    meta += ";_ai_DateWritten=" + (m.opt.dateWritten.empty() ? nowCtime() : m.opt.dateWritten);
    if (!m.opt.description.empty()) meta += ";_ai_Description=" + m.opt.description;

    m.archive = std::make_unique<ArchiveWriter>(m.atomic.tempPath(), meta);
    ArchiveWriter& a = *m.archive;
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
    if (!m.widths.empty()) m.hWidth = a.createArray(geom, "width", Pod::F32, 1, kWidthMeta, ts);
    m.hVelocities = a.createArray(geom, ".velocities", Pod::F32, 3, "interpretation=vector", ts);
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

    ArchiveWriter& a = *m.archive;
    try {
        a.setScalarSample(m.hBounds, bounds);
        a.setArraySample(m.hP, positions, m.points);
        if (m.frames == 0) {
            a.setArraySample(m.hNVertices, m.nVertices.data(), m.nVertices.size());
            a.setScalarSample(m.hBasis, kBasisAndType);
            if (m.hWidth >= 0) a.setArraySample(m.hWidth, m.widths.data(), m.widths.size());
            std::vector<float>().swap(m.widths);
        } else {
            a.repeatSample(m.hNVertices);
            a.repeatSample(m.hBasis);
            if (m.hWidth >= 0) a.repeatSample(m.hWidth);
        }
        a.setArraySample(m.hVelocities, velocities, m.points);
    } catch (...) {
        m.failed = true;
        throw;
    }
    if (m.points > 0) m.previous.assign(positions, positions + m.points);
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
size_t CurveCacheWriter::bufferedBytes() const {
    return (mImpl->previous.capacity() + mImpl->velocities.capacity()) * sizeof(Vec3f) +
           mImpl->widths.capacity() * sizeof(float);
}

}  // namespace hairsr
