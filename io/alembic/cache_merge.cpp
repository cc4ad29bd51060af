// SPDX-License-Identifier: GPL-3.0-or-later
// mergeCurveCaches: chunk caches of one shot into one cache, sample by sample as stored.
#include "io/alembic/cache_merge.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"

namespace hairsr {

namespace fs = std::filesystem;

namespace {

template <typename T>
std::string bytesOf(const T* data, size_t n) {
    return std::string(reinterpret_cast<const char*>(data), n * sizeof(T));
}

template <typename T>
std::string bytesOf(const T& value) {
    return bytesOf(&value, 1);
}

/// A readable form of an attribute's bytes for error messages (short values only).
std::string describe(const CacheStaticAttribute& a) {
    if (a.name == "curves object" || a.name == "application" || a.name == "description" ||
        a.name == "width scope")
        return "'" + a.bytes + "'";
    if (a.name == "metres per unit" && a.bytes.size() == sizeof(double)) {
        double v;
        std::memcpy(&v, a.bytes.data(), sizeof v);
        return std::to_string(v) + " m";
    }
    if (a.name == "back end" && a.bytes.size() == 1)
        return a.bytes[0] == char(CacheFormat::Ogawa) ? "'ogawa'" : "'hdf5'";
    if (a.name == "time per sample" && a.bytes.size() == sizeof(double)) {
        double v;
        std::memcpy(&v, a.bytes.data(), sizeof v);
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g s (%.6g fps)", v, 1.0 / v);
        return buf;
    }
    if (a.name == "nVertices") return std::to_string(a.bytes.size() / sizeof(int32_t)) + " curves";
    if (a.name == "widths") return std::to_string(a.bytes.size() / sizeof(float)) + " values";
    if (a.bytes.size() == 1) return std::to_string(int(uint8_t(a.bytes[0])));
    return std::to_string(a.bytes.size()) + " bytes";
}

std::vector<CacheStaticAttribute> attributesOf(const CurveCacheReader& r) {
    const CurveCacheInfo& i = r.info();
    std::vector<CacheStaticAttribute> out;
    auto add = [&](const char* name, std::string bytes) { out.push_back({name, std::move(bytes)}); };
    add("curves object", i.curvesPath);
    add("application", i.application);
    add("description", i.description);
    add("time per sample", bytesOf(i.timePerSample));
    add("nVertices", bytesOf(i.nVertices.data(), i.nVertices.size()));
    add("curve type", std::string(1, char(i.curveType)));
    add("wrap", std::string(1, char(i.wrap)));
    add("basis", std::string(1, char(i.basis)));
    add("width scope", i.widthScope);
    const std::vector<float> w = r.widths();
    add("widths", bytesOf(w.data(), w.size()));
    add("velocities stored", std::string(1, char(i.hasVelocities ? 1 : 0)));
    add("back end", std::string(1, char(i.format)));
    add("metres per unit", bytesOf(i.metresPerUnit));
    const std::vector<Vec2f> uv = r.rootUVs();
    add("uv", bytesOf(uv.data(), uv.size()));
    for (const CurveAttributeInfo& a : i.attributes) {
        std::string bytes = a.scope + "/" + a.pod + "/" + std::to_string(a.extent) + (a.indexed ? "/indexed" : "");
        if (!a.indexed && (a.pod == "int32" || a.pod == "float32")) {
            const CurveAttribute at = r.attribute(a.name);
            bytes += at.isInt ? bytesOf(at.ints.data(), at.ints.size()) : bytesOf(at.floats.data(), at.floats.size());
        }
        out.push_back({"attribute " + a.name, std::move(bytes)});
    }
    return out;
}

struct Chunk {
    fs::path path;
    int first = 0, frames = 0;
    int last() const { return first + frames - 1; }
};

std::string range(int a, int b) { return std::to_string(a) + "-" + std::to_string(b); }

}  // namespace

std::vector<CacheStaticAttribute> cacheStaticAttributes(const fs::path& path) {
    CurveCacheReader r(path);
    return attributesOf(r);
}

CacheMergeResult mergeCurveCaches(const std::vector<fs::path>& paths, const fs::path& output,
                                  const CacheMergeOptions& options, Progress* progress) {
    if (paths.empty()) throw ValueError(output.string() + ": no chunk caches to merge");
    const std::string out = output.string();
    std::error_code ec;
    for (const fs::path& p : paths)
        if (fs::exists(output, ec) && fs::equivalent(p, output, ec))
            throw ValueError(out + ": the output is also one of the chunks to merge");

    // Everything is checked before the output is created.
    std::vector<Chunk> chunks;
    std::vector<CacheStaticAttribute> reference;
    CurveCacheInfo info0;
    std::vector<float> widths;
    for (const fs::path& p : paths) {
        CurveCacheReader r(p);
        const CurveCacheInfo& i = r.info();
        std::vector<CacheStaticAttribute> attrs = attributesOf(r);
        if (chunks.empty()) {
            reference = attrs;
            info0 = i;
            widths = r.widths();
        } else {
            {
            if (attrs.size() != reference.size())
                throw ValueError(p.string() + ": its per-curve attributes differ from those of " +
                                 paths.front().string() + "; chunks of one shot must agree");
            for (size_t k = 0; k < attrs.size(); ++k)
                if (attrs[k].name != reference[k].name || attrs[k].bytes != reference[k].bytes)
                    throw ValueError(p.string() + ": " + attrs[k].name + " " + describe(attrs[k]) +
                                     " differs from " + paths.front().string() + " (" +
                                     describe(reference[k]) + "); chunks of one shot must agree");
        }
        }
        const double onGrid = i.startTime / i.timePerSample - double(i.firstFrame);
        if (!(std::fabs(onGrid) < 1e-6))
            throw ValueError(p.string() + ": sample 0 at " + std::to_string(i.startTime) +
                             " s is not on a frame of the " + std::to_string(i.fps) +
                             " fps time sampling");
        if (i.frames < 1) throw ValueError(p.string() + ": holds no frame");
        chunks.push_back({p, i.firstFrame, i.frames});
    }
    std::stable_sort(chunks.begin(), chunks.end(),
                     [](const Chunk& a, const Chunk& b) { return a.first < b.first; });
    for (size_t k = 1; k < chunks.size(); ++k) {
        const Chunk& a = chunks[k - 1];
        const Chunk& b = chunks[k];
        if (b.first <= a.last())
            throw ValueError(b.path.string() + ": frames " + range(b.first, b.last()) +
                             " overlap " + a.path.string() + " (frames " + range(a.first, a.last()) + ")");
        if (b.first != a.last() + 1)
            throw ValueError(b.path.string() + ": frames " + range(b.first, b.last()) + " do not follow " +
                             a.path.string() + " (frames " + range(a.first, a.last()) + "): frames " +
                             range(a.last() + 1, b.first - 1) + " are missing");
    }
    const int first = chunks.front().first, last = chunks.back().last();
    if (options.expectFirst != 0 || options.expectLast != 0) {
        if (first != options.expectFirst || last != options.expectLast)
            throw ValueError(out + ": the chunks hold frames " + range(first, last) +
                             ", expected " + range(options.expectFirst, options.expectLast) +
                             (first > options.expectFirst ? " (the first frames are missing)"
                              : last < options.expectLast ? " (the last frames are missing)"
                                                          : ""));
    }
    if (!info0.widthScope.empty() && info0.widthScope != "vtx")
        throw ValueError(chunks.front().path.string() + ": widths of scope '" + info0.widthScope +
                         "' cannot be merged (only per-vertex widths, as hairsr writes them)");

    // The curves object's path names the xform and the curves as hairsr writes them.
    const std::string cp = info0.curvesPath;
    const size_t slash = cp.find('/', 1);
    if (cp.size() < 4 || cp[0] != '/' || slash == std::string::npos ||
        cp.find('/', slash + 1) != std::string::npos)
        throw ValueError(chunks.front().path.string() + ": curves object " + cp +
                         " is not /XFORM/CURVES (the layout hairsr writes)");
    CurveCacheOptions opt;
    {
        // Back end, units, uv, ids and per-curve attributes as the chunks hold them.
        CurveCacheReader r(chunks.front().path);
        staticCacheOptions(r, opt, progress);
    }
    opt.fps = info0.fps;
    opt.firstFrame = first;
    opt.timePerSample = info0.timePerSample;
    {
        // Sample 0 of the merged cache is sample 0 of the first chunk: its stored time.
        CurveCacheReader r(chunks.front().path);
        opt.startTime = r.info().startTime;
    }
    opt.application = info0.application;
    opt.description = info0.description;
    opt.xformName = cp.substr(1, slash - 1);
    opt.curvesName = cp.substr(slash + 1);
    opt.dateWritten = options.dateWritten;

    CurveCacheWriter writer(output, info0.nVertices, widths, opt);
    const int total = last - first + 1;
    std::vector<Vec3f> p, v;
    int done = 0;
    for (const Chunk& c : chunks) {
        CurveCacheReader r(c.path);
        if (r.info().frames != c.frames)
            throw ValueError(c.path.string() + ": changed while merging");
        for (int s = 0; s < c.frames; ++s) {
            checkCancelled(progress);
            r.readPositions(s, p);
            if (info0.hasVelocities) r.readVelocities(s, v);
            writer.writeFrame(p.data(), info0.hasVelocities ? v.data() : nullptr);
            reportProgress(progress, "merge", ++done, total);
        }
    }
    writer.finish();

    CacheMergeResult res;
    res.firstFrame = first;
    res.lastFrame = last;
    res.frames = total;
    res.curves = info0.nVertices.size();
    res.points = info0.pointCount();
    res.chunks = chunks.size();
    return res;
}

}  // namespace hairsr
