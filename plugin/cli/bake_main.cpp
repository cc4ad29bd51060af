// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr-bake SCENE.json -o OUT.abc`: the main job (guides to a dense animated curve cache), a
// thin front end over the job layer (job/bake_job.h) that the Blender add-on and farm chunks
// run too. Exit codes: 0 done, 1 the bake failed (one "hairsr-bake: error: ..." line; no
// partial cache is left behind), 2 usage error (options, or options against the scene, found
// before any set-up).
#include <cstdio>
#include <exception>

#include "core/base/error.h"
#include "plugin/cli/bake_run.h"
#include "plugin/cli/commands.h"

int main(int argc, char** argv) {
    using namespace hairsr;
    using namespace hairsr::cli;
    CLI::App app{"hairsr-bake: bake a scene's dense hair into an Alembic-HDF5 curve cache.\n"
                 "Guides are simulated (or read from a guide cache), super-resolved into dense strands,\n"
                 "made inextensible and pushed out of the colliders, frame by frame."};
    app.set_version_flag("--version", "hairsr-bake 0.1.0");
    GlobalOptions g;
    BakeRequest rq;
    std::string out, model, preview, guides, setupCache;
    bool stats = false, setupOnly = false;
    app.add_option("SCENE", rq.scene, "scene .json")->required();
    app.add_option("-o,--output", out, "output cache .abc (default: the scene's output)");
    addFramesOption(app, rq.options.frames, "frames A-B (inclusive) or A (default: the scene's range)");
    addMethodOption(app, rq.options.method, "how dense strands are made (default: the scene's upres.method, sr)");
    app.add_option("--model", model, "SR model file, or 'default' for the shipped one (default: the scene's, else the shipped)");
    app.add_option("--guides", guides, "guide cache to read instead of simulating the guides (default: the scene's guides.cache); farm chunks of a shot share one");
    app.add_option("--setup-cache", setupCache,
                   "set-up cache file (.vdb): the mesh colliders' level sets are read from it when it matches the "
                   "scene, else built and written to it (a farm shot's chunks share one; docs/cli.md)");
    app.add_flag("--setup-only", setupOnly, "only build (or check) the --setup-cache file: no frames, no output cache");
    app.add_option("--preview", preview, "also write a PNG of a few frames of the dense hair");
    addCacheFormatOption(app, rq.format);
    addCachedWritesOption(app, rq.cachedWrites);
    app.add_flag("--dry-run", rq.dryRun, "check the scene and set everything up, write nothing");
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
    rq.output = out;
    rq.options.model = model;
    rq.options.guideCache = guides;
    rq.options.setupCache = setupCache;
    rq.options.threads = g.threads;
    rq.preview = preview;
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    try {
        if (setupOnly) {
            const SetupCacheReport rep = runSetupOnly(rq, progress);
            progress.info("hairsr-bake: set-up cache " + rep.file.string() + ": " +
                          (rep.meshColliders == 0 ? std::string("the scene has no mesh collider; nothing to cache")
                                                  : std::to_string(rep.loaded) + " level set(s) reused, " +
                                                        std::to_string(rep.built) + " built" +
                                                        (rep.written ? ", file written" : "")));
            progress.finish(true, rep.written || rep.loaded ? rep.file.string() : "");
            return 0;
        }
        BakeOutcome r = runBakeRequest(rq, progress);
        if (!rq.dryRun)
            progress.info("hairsr-bake: wrote " + r.output.string() + ": " + std::to_string(r.stats.frames) +
                          " frames of " + std::to_string(r.strands) + " strands (" + methodName(r.method) + ", " +
                          std::to_string(r.guides) + " guides) in " + std::to_string(r.totalMs / 1000) + " s");
        if (stats) printBakeStats(r, "hairsr-bake --stats:");
        progress.finish(true, rq.dryRun ? "" : r.output.string());
        return 0;
    } catch (const UsageError& e) {
        progress.finish(false, "", e.what());
        std::fprintf(stderr, "hairsr-bake: usage error: %s\n", e.what());
        return 2;
    } catch (const Cancelled&) {
        progress.finish(false, "", "cancelled");
        std::fprintf(stderr, "hairsr-bake: cancelled; no cache was written\n");
        return 1;
    } catch (const Error& e) {
        progress.finish(false, "", e.what());
        std::fprintf(stderr, "hairsr-bake: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        progress.finish(false, "", e.what());
        std::fprintf(stderr, "hairsr-bake: internal error: %s\n", e.what());
        return 1;
    }
}
