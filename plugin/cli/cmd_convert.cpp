// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr convert IN -o OUT`: between strand formats and Alembic caches (HDF5 or Ogawa). Every
// option applies to every input kind; on a cache input the cache's own values are kept for
// whatever is not given.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/strand/resample.h"
#include "io/alembic/curve_cache.h"
#include "io/curves/curve_formats.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct ConvertArgs {
    std::string in, out, inFormat = "auto", outFormat = "auto", cacheFormat = "hdf5";
    double unitScale = 1.0, fps = 24.0, metresPerUnit = 0;
    int firstFrame = 1, frame = -1;
    unsigned samples = 0;
    // which options were given (a cache input keeps its own values otherwise)
    bool fpsGiven = false, firstFrameGiven = false, cacheFormatGiven = false;
};

CurveFormat outputFormat(const ConvertArgs& a) {
    if (a.outFormat != "auto") return parseCurveFormat(a.outFormat);
    const std::string ext = fs::path(a.out).extension().string();
    if (ext == ".abc") return CurveFormat::AlembicCache;
    if (ext == ".hair") return CurveFormat::CyHair;
    if (ext == ".data") return CurveFormat::UscData;
    if (ext == ".tfx") return CurveFormat::TressFx;
    if (ext == ".obj") return CurveFormat::ObjPolylines;
    throw ValueError(a.out + ": cannot tell the output format from the extension; give --to");
}

int runConvert(const ConvertArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    CurveFormat inF = parseCurveFormat(a.inFormat);
    if (inF == CurveFormat::Auto) inF = detectCurveFormat(a.in);
    const CurveFormat outF = outputFormat(a);
    const CacheFormat cacheFormat = parseCacheFormat(a.cacheFormat);
    if (a.samples == 1) throw ValueError("--samples must be at least 2 (0 keeps the points)");
    if (!(a.metresPerUnit >= 0 && std::isfinite(a.metresPerUnit)))
        throw ValueError("--metres-per-unit must be finite and > 0");
    const std::string from = "converted from " + fs::path(a.in).filename().string();
    if (outF != CurveFormat::AlembicCache) {
        // Options of a written cache must not pass silently when no cache is written.
        const char* given = a.fpsGiven ? "--fps" : a.firstFrameGiven ? "--first-frame"
                            : a.cacheFormatGiven ? "--cache-format"
                            : a.metresPerUnit > 0 ? "--metres-per-unit" : nullptr;
        if (given)
            throw ValueError(std::string(given) + " applies to a written cache; " + a.out +
                             " is a " + curveFormatName(outF) + " file");
    }

    if (inF == CurveFormat::AlembicCache && outF == CurveFormat::AlembicCache) {
        // Cache to cache: streamed frame by frame (every frame, or --frame's).
        CurveCacheCopyOptions o;
        o.format = cacheFormat;
        o.unitScale = a.unitScale;
        if (a.fpsGiven) o.fps = a.fps;
        if (a.firstFrameGiven) o.firstFrame = a.firstFrame;
        o.frame = a.frame;
        o.samples = a.samples;
        o.metresPerUnit = a.metresPerUnit;
        o.description = from;
        const int frames = copyCurveCache(a.in, a.out, o, &progress);
        progress.info("wrote " + a.out + ": " + std::to_string(frames) + " frames (" +
                      cacheFormatName(cacheFormat) + ")");
        progress.finish(true, a.out);
        return 0;
    }

    StrandSet s;
    double metresPerUnit = a.metresPerUnit;
    if (inF == CurveFormat::AlembicCache) {
        CurveCacheReader reader(a.in);
        const int f = a.frame < 0 ? 0 : a.frame;
        if (f >= reader.info().frames)
            throw ValueError(a.in + ": has " + std::to_string(reader.info().frames) +
                             " frames, --frame " + std::to_string(f) + " does not exist");
        s = reader.frame(f);
        if (a.unitScale != 1.0) {
            for (auto& p : s.positions) p = Vec3f(Vec3d(p) * a.unitScale);
            for (auto& w : s.widths) w = float(double(w) * a.unitScale);
        }
        s.validate(a.in);
    } else {
        if (a.frame >= 0)
            throw ValueError("--frame picks a sample of a cache; " + a.in + " is a strand file");
        s = readCurves(a.in, inF, a.unitScale);
    }
    if (a.samples) s = resampleByArcLength(s, a.samples);
    if (outF == CurveFormat::AlembicCache) {
        std::vector<int32_t> counts(s.strandCount());
        for (size_t i = 0; i < counts.size(); ++i) counts[i] = int32_t(s.pointsOf(i));
        CurveCacheOptions opt;
        opt.format = cacheFormat;
        opt.fps = a.fps;
        opt.firstFrame = a.firstFrame;
        opt.description = from;
        opt.metresPerUnit = metresPerUnit > 0 ? metresPerUnit : kDefaultMetresPerUnit;
        opt.rootUVs = s.rootUVs;
        opt.strandIds.resize(s.strandCount());
        for (size_t i = 0; i < opt.strandIds.size(); ++i) opt.strandIds[i] = int32_t(i);
        opt.guideIds = s.guideIds;
        CurveCacheWriter writer(a.out, counts, s.widths, opt);
        writer.writeFrame(s.positions.data(), nullptr);
        writer.finish();
    } else {
        writeCurves(a.out, s, outF);
    }
    progress.info("wrote " + a.out + ": " + std::to_string(s.strandCount()) + " strands, " +
                  std::to_string(s.pointCount()) + " points");
    progress.finish(true, a.out);
    return 0;
}

}  // namespace

void registerConvert(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("convert", "Convert strands between formats (.hair .data .tfx .obj .abc)");
    auto a = std::make_shared<ConvertArgs>();
    cmd->add_option("IN", a->in, "input strand file or cache (HDF5 or Ogawa .abc)")->required();
    cmd->add_option("-o,--output", a->out, "output file; format from its extension")->required();
    cmd->add_option("--format", a->inFormat, "input format: auto, hair, data, tfx, obj, abc")->capture_default_str();
    cmd->add_option("--to", a->outFormat, "output format (default: from the extension)");
    auto* cacheFormat =
        cmd->add_option("--cache-format", a->cacheFormat, "back end of a written cache: hdf5 or ogawa")
            ->capture_default_str();
    cmd->add_option("--unit-scale", a->unitScale,
                    "multiply input coordinates (and widths, velocities) by this; a cache's "
                    "recorded metres per unit is divided by it")
        ->capture_default_str();
    cmd->add_option("--metres-per-unit", a->metresPerUnit,
                    "scene units recorded in a written cache (default: the input cache's / "
                    "unit scale, else 1)");
    cmd->add_option("--samples", a->samples, "resample every strand to N points by arc length (every frame of a cache)");
    auto* fps = cmd->add_option("--fps", a->fps,
                                "frames per second of a written cache (default: the input cache's, else 24); "
                                "a cache's velocities are retimed with it");
    auto* first = cmd->add_option("--first-frame", a->firstFrame,
                                  "frame number of the first sample of a written cache (default: the input "
                                  "cache's, else 1)");
    cmd->add_option("--frame", a->frame, "sample index to take from an input cache (default: all / 0)");
    addCommonOptions(*cmd, g);
    cmd->callback([a, fps, first, cacheFormat, &g] {
        a->fpsGiven = fps->count() > 0;
        a->firstFrameGiven = first->count() > 0;
        a->cacheFormatGiven = cacheFormat->count() > 0;
        g.run = [a, &g] { return runConvert(*a, g); };
    });
}
}  // namespace hairsr::cli
