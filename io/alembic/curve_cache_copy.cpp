// SPDX-License-Identifier: GPL-3.0-or-later
// copyCurveCache(): cache to cache, streamed, with unit scale, retiming, one-frame extraction,
// resampling and a change of back end.
#include <cmath>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/strand/resample.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/curve_cache_common.h"

namespace hairsr {

namespace {

/// The curves object's parent and own name ("/hair/guides" -> "hair", "guides"); a curves
/// object directly under the top gets the writer's default parent.
void objectNames(const std::string& path, CurveCacheOptions& opt) {
    const size_t slash = path.find_last_of('/');
    if (slash == std::string::npos || slash + 1 >= path.size()) return;
    opt.curvesName = path.substr(slash + 1);
    if (slash == 0) return;
    const size_t before = path.find_last_of('/', slash - 1);
    opt.xformName = path.substr(before == std::string::npos ? 0 : before + 1,
                                slash - (before == std::string::npos ? 0 : before + 1));
}

/// Resamples the curves of `offsets` to `samples` points each: positions by arc length, and
/// every channel of `extra` (each [points]) at the same places.
std::vector<Vec3f> resampleFrame(const std::vector<uint32_t>& offsets,
                                 const std::vector<Vec3f>& positions, uint32_t samples,
                                 std::vector<std::vector<float>*> extra) {
    StrandSet s;
    s.offsets = offsets;
    s.positions = positions;
    std::vector<Vec3f> out;
    if (extra.empty()) return resampleByArcLength(s, samples).positions;
    for (size_t k = 0; k < extra.size(); ++k) {
        s.widths = std::move(*extra[k]);  // resampleByArcLength interpolates widths alike
        StrandSet r = resampleByArcLength(s, samples);
        *extra[k] = std::move(r.widths);
        if (k == 0) out = std::move(r.positions);
    }
    return out;
}

}  // namespace

void staticCacheOptions(const CurveCacheReader& reader, CurveCacheOptions& opt, Progress* progress) {
    const CurveCacheInfo& info = reader.info();
    const std::string file = reader.fileName();
    opt.format = info.format;
    opt.application = info.application;
    opt.description = info.description;
    opt.metresPerUnit = info.metresPerUnit > 0 ? info.metresPerUnit : kDefaultMetresPerUnit;
    objectNames(info.curvesPath, opt);
    opt.rootUVs = reader.rootUVs();
    opt.strandIds.clear();
    opt.guideIds.clear();
    opt.attributes.clear();
    for (const CurveAttributeInfo& a : info.attributes) {
        bool ok = !a.indexed && a.scope == "uni" && (a.pod == "int32" || a.pod == "float32") &&
                  a.extent >= 1 && a.extent <= 4;
        if (ok) {
            CurveAttribute at = reader.attribute(a.name);
            if (a.name == abc::kStrandIdName && at.isInt && at.extent == 1)
                opt.strandIds = std::move(at.ints);
            else if (a.name == abc::kGuideIdName && at.isInt && at.extent == 1)
                opt.guideIds = std::move(at.ints);
            else if (a.name != abc::kStrandIdName && a.name != abc::kGuideIdName)
                opt.attributes.push_back(std::move(at));
            else
                ok = false;
        }
        if (!ok && progress)
            progress->warn(file + ": attribute " + a.name + " (" + a.scope + " " + a.pod + " x " +
                           std::to_string(a.extent) + (a.indexed ? ", indexed" : "") +
                           ") is not a per-curve int32/float32 attribute: not copied");
    }
}

int copyCurveCache(const std::filesystem::path& in, const std::filesystem::path& out,
                   const CurveCacheCopyOptions& o, Progress* progress) {
    const std::string file = in.string();
    if (!(std::isfinite(o.unitScale) && o.unitScale > 0))
        throw ValueError(file + ": the unit scale must be finite and > 0, got " +
                         std::to_string(o.unitScale));
    if (!(std::isfinite(o.fps) && o.fps >= 0))
        throw ValueError(file + ": fps must be finite and > 0 (0: keep), got " + std::to_string(o.fps));
    if (!(std::isfinite(o.metresPerUnit) && o.metresPerUnit >= 0))
        throw ValueError(file + ": metres per unit must be finite and > 0 (0: keep)");
    if (o.samples == 1) throw ValueError(file + ": resampling needs at least 2 points per curve");

    CurveCacheReader reader(in);
    const CurveCacheInfo& info = reader.info();
    if (o.frame >= info.frames)
        throw ValueError(file + ": has " + std::to_string(info.frames) + " frames; frame " +
                         std::to_string(o.frame) + " does not exist");
    const int first = o.frame >= 0 ? o.frame : 0;
    const int count = o.frame >= 0 ? 1 : info.frames;

    CurveCacheOptions opt;
    staticCacheOptions(reader, opt, progress);
    opt.format = o.format;
    opt.application = o.application;
    opt.description = o.description.empty() ? info.description : o.description;
    opt.fps = o.fps > 0 ? o.fps : info.fps;
    opt.firstFrame = o.firstFrame ? *o.firstFrame : info.firstFrame + first;
    opt.metresPerUnit = o.metresPerUnit > 0 ? o.metresPerUnit : opt.metresPerUnit / o.unitScale;

    // Offsets, and widths at every point (expanded from any scope).
    StrandSet f0 = reader.frame(first);
    const std::vector<uint32_t> offsets = f0.offsets;
    std::vector<float> widths = std::move(f0.widths);
    std::vector<int32_t> counts(info.nVertices.begin(), info.nVertices.end());
    if (o.samples >= 2) {
        std::fill(counts.begin(), counts.end(), int32_t(o.samples));
        if (!widths.empty()) resampleFrame(offsets, f0.positions, o.samples, {&widths});
    }
    for (float& w : widths) w = float(double(w) * o.unitScale);
    f0 = StrandSet();

    CurveCacheWriter writer(out, counts, std::move(widths), opt);
    // Velocities are units/s: the unit scale and the retiming both apply to them.
    const double velocityScale = o.unitScale * opt.fps / info.fps;
    std::vector<Vec3f> p, v;
    std::vector<float> vx, vy, vz;
    for (int i = 0; i < count; ++i) {
        checkCancelled(progress);
        const int s = first + i;
        reader.readPositions(s, p);
        if (info.hasVelocities) reader.readVelocities(s, v);
        if (o.samples >= 2) {
            if (info.hasVelocities) {
                vx.resize(v.size());
                vy.resize(v.size());
                vz.resize(v.size());
                for (size_t k = 0; k < v.size(); ++k) {
                    vx[k] = v[k].x;
                    vy[k] = v[k].y;
                    vz[k] = v[k].z;
                }
                p = resampleFrame(offsets, p, o.samples, {&vx, &vy, &vz});
                v.resize(vx.size());
                for (size_t k = 0; k < v.size(); ++k) v[k] = Vec3f(vx[k], vy[k], vz[k]);
            } else {
                p = resampleFrame(offsets, p, o.samples, {});
            }
        }
        if (o.unitScale != 1.0)
            for (Vec3f& q : p) q = Vec3f(Vec3d(q) * o.unitScale);
        if (info.hasVelocities && velocityScale != 1.0)
            for (Vec3f& q : v) q = Vec3f(Vec3d(q) * velocityScale);
        writer.writeFrame(p.data(), info.hasVelocities ? v.data() : nullptr);
        reportProgress(progress, "convert", i + 1, count);
    }
    writer.finish();
    return count;
}

}  // namespace hairsr
