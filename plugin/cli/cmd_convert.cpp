// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr convert IN -o OUT`: between strand formats and Alembic-HDF5 caches.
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
    std::string in, out, inFormat = "auto", outFormat = "auto";
    double unitScale = 1.0, fps = 24.0;
    int firstFrame = 1, frame = -1;
    unsigned samples = 0;
};

int runConvert(const ConvertArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    CurveFormat inF = parseCurveFormat(a.inFormat);
    if (inF == CurveFormat::Auto) inF = detectCurveFormat(a.in);
    CurveFormat outF = a.outFormat == "auto" ? CurveFormat::Auto : parseCurveFormat(a.outFormat);
    if (outF == CurveFormat::Auto) {
        std::string ext = fs::path(a.out).extension().string();
        if (ext == ".abc") outF = CurveFormat::AlembicCache;
        else if (ext == ".hair") outF = CurveFormat::CyHair;
        else if (ext == ".data") outF = CurveFormat::UscData;
        else if (ext == ".tfx") outF = CurveFormat::TressFx;
        else if (ext == ".obj") outF = CurveFormat::ObjPolylines;
        else throw ValueError(a.out + ": cannot tell the output format from the extension; give --to");
    }
    auto prepare = [&](StrandSet s) {
        if (a.samples) s = resampleByArcLength(s, a.samples);
        return s;
    };

    if (inF == CurveFormat::AlembicCache && outF == CurveFormat::AlembicCache && a.frame < 0) {
        // Cache to cache: every frame, streamed.
        CurveCacheReader reader(a.in);
        const CurveCacheInfo& info = reader.info();
        if (a.samples) throw ValueError("--samples is not supported for cache-to-cache conversion");
        CurveCacheOptions opt;
        opt.fps = info.fps;
        opt.firstFrame = info.firstFrame;
        opt.description = "converted from " + fs::path(a.in).filename().string();
        CurveCacheWriter writer(a.out, info.nVertices, reader.widths(), opt);
        std::vector<Vec3f> p, v;
        for (int i = 0; i < info.frames; ++i) {
            checkCancelled(&progress);
            reader.readPositions(i, p);
            if (info.hasVelocities) reader.readVelocities(i, v);
            writer.writeFrame(p.data(), info.hasVelocities ? v.data() : nullptr);
            progress.report("convert", i + 1, info.frames);
        }
        writer.finish();
        progress.info("wrote " + a.out + ": " + std::to_string(info.frames) + " frames");
        progress.finish(true, a.out);
        return 0;
    }

    StrandSet s;
    if (inF == CurveFormat::AlembicCache) {
        CurveCacheReader reader(a.in);
        int f = a.frame < 0 ? 0 : a.frame;
        if (f >= reader.info().frames)
            throw ValueError(a.in + ": has " + std::to_string(reader.info().frames) + " frames, --frame " +
                             std::to_string(f) + " does not exist");
        s = reader.frame(f);
        if (a.unitScale != 1.0)
            for (auto& p : s.positions) p = p * float(a.unitScale);
    } else {
        s = readCurves(a.in, inF, a.unitScale);
    }
    s = prepare(std::move(s));
    if (outF == CurveFormat::AlembicCache) {
        std::vector<int32_t> counts(s.strandCount());
        for (size_t i = 0; i < counts.size(); ++i) counts[i] = int32_t(s.pointsOf(i));
        CurveCacheOptions opt;
        opt.fps = a.fps;
        opt.firstFrame = a.firstFrame;
        opt.description = "converted from " + fs::path(a.in).filename().string();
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
    cmd->add_option("IN", a->in, "input strand file or cache")->required();
    cmd->add_option("-o,--output", a->out, "output file; format from its extension")->required();
    cmd->add_option("--format", a->inFormat, "input format: auto, hair, data, tfx, obj, abc")->capture_default_str();
    cmd->add_option("--to", a->outFormat, "output format (default: from the extension)");
    cmd->add_option("--unit-scale", a->unitScale, "multiply input coordinates by this")->capture_default_str();
    cmd->add_option("--samples", a->samples, "resample every strand to N points by arc length");
    cmd->add_option("--fps", a->fps, "frames per second of a written cache")->capture_default_str();
    cmd->add_option("--first-frame", a->firstFrame, "frame number of the first sample of a written cache")->capture_default_str();
    cmd->add_option("--frame", a->frame, "sample index to take from an input cache (default: all / 0)");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runConvert(*a, g); }; });
}
}  // namespace hairsr::cli
