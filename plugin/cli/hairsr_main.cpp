// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr`: the tool that holds everything but the main job (which is `hairsr-bake`).
#include <cstdio>
#include <exception>

#include "core/base/error.h"
#include "plugin/cli/commands.h"

int main(int argc, char** argv) {
    using namespace hairsr::cli;
    CLI::App app{"hairsr: dense hair from guide simulations.\n"
                 "Commands read and write strand files, scenes and Alembic-HDF5 curve caches.\n"
                 "The main job is `hairsr-bake SCENE.json -o OUT.abc`."};
    app.require_subcommand(1);
    app.set_version_flag("--version", "hairsr 0.1.0");
    GlobalOptions g;
    registerInfo(app, g);
    registerConvert(app, g);
    registerScene(app, g);
    registerSim(app, g);
    registerUpres(app, g);
    registerGi(app, g);
    registerDataset(app, g);
    registerTrain(app, g);
    registerBench(app, g);
    registerCompare(app, g);
    registerExportNpy(app, g);
    registerImportNpy(app, g);
    registerMerge(app, g);
    registerFarm(app, g);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "hairsr: usage error: %s (see hairsr --help)\n", e.what());
        return 2;
    }
    try {
        return g.run ? g.run() : 2;
    } catch (const hairsr::UsageError& e) {
        std::fprintf(stderr, "hairsr: usage error: %s\n", e.what());
        return 2;
    } catch (const hairsr::Cancelled&) {
        std::fprintf(stderr, "hairsr: cancelled\n");
        return 1;
    } catch (const hairsr::Error& e) {
        std::fprintf(stderr, "hairsr: error: %s\n", e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hairsr: internal error: %s\n", e.what());
        return 1;
    }
}
