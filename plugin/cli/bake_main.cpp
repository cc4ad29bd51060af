// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr-bake SCENE.json -o OUT.abc`: the main job (guides to a dense animated curve cache).
// Exit codes: 0 done, 1 the bake failed (one "hairsr-bake: error: ..." line; no partial cache
// is left behind), 2 usage error.
#include <cstdio>
#include <exception>

#include "core/base/error.h"
#include "plugin/cli/bake_job.h"

int main(int argc, char** argv) {
    using namespace hairsr::cli;
    CLI::App app{"hairsr-bake: bake a scene's dense hair into an Alembic-HDF5 curve cache.\n"
                 "Guides are simulated (or read from the scene's guide cache), super-resolved into\n"
                 "dense strands, made inextensible and pushed out of the colliders, frame by frame."};
    app.set_version_flag("--version", "hairsr-bake 0.1.0");
    GlobalOptions g;
    BakeJob job;
    std::string out, model, preview;
    bool stats = false;
    app.add_option("SCENE", job.scene, "scene .json")->required();
    app.add_option("-o,--output", out, "output cache .abc (default: the scene's output)");
    app.add_option("--frames", job.frames, "frames A-B (inclusive) or A (default: the scene's range)");
    app.add_option("--method", job.method, "sim, interp, interp-ftl, follow, paper, paper-tri, delaunay, field or sr (default: the scene's, sr)");
    app.add_option("--model", model, "SR model (default: the scene's, else the shipped default model)");
    app.add_option("--preview", preview, "also write a PNG of a few frames of the dense hair");
    app.add_flag("--dry-run", job.dryRun, "check the scene and set everything up, write nothing");
    app.add_flag("--stats", stats, "print per-stage times, counters and which stages ran on stderr");
    addCommonOptions(app, g);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "hairsr-bake: usage error: %s (see hairsr-bake --help)\n", e.what());
        return 2;
    }
    job.output = out;
    job.model = model;
    job.preview = preview;
    ProgressMode mode;
    try {
        mode = parseProgressMode(g.progress);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hairsr-bake: usage error: %s\n", e.what());
        return 2;
    }
    CliProgress progress(mode, g.quiet);
    progress.installSignalHandlers();
    try {
        BakeResult r = runBake(job, g, progress);
        if (!job.dryRun)
            progress.info("hairsr-bake: wrote " + r.output.string() + ": " + std::to_string(r.frames) + " frames of " +
                          std::to_string(r.strands) + " strands (" + r.method + ", " + std::to_string(r.guides) +
                          " guides) in " + std::to_string(r.totalMs / 1000) + " s");
        if (stats) {
            r.stats.print("hairsr-bake --stats:");
            std::string ran, skipped;
            for (auto& s : r.stagesRun) ran += (ran.empty() ? "" : ", ") + s;
            for (auto& s : r.stagesSkipped) skipped += (skipped.empty() ? "" : ", ") + s;
            std::fprintf(stderr, "  stages run: %s\n  stages skipped: %s\n", ran.c_str(), skipped.empty() ? "none" : skipped.c_str());
        }
        progress.finish(true, r.output.string());
        return 0;
    } catch (const hairsr::Cancelled&) {
        progress.finish(false, "", "cancelled");
        std::fprintf(stderr, "hairsr-bake: cancelled; no cache was written\n");
        return 1;
    } catch (const hairsr::Error& e) {
        progress.finish(false, "", e.what());
        std::fprintf(stderr, "hairsr-bake: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        progress.finish(false, "", e.what());
        std::fprintf(stderr, "hairsr-bake: internal error: %s\n", e.what());
        return 1;
    }
}
