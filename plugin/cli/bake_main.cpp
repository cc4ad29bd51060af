// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr-bake SCENE.json -o OUT.abc`: the main job (guides to a dense animated curve cache).
#include <cstdio>

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
    CLI::App app{"hairsr-bake: bake a scene's dense hair into an Alembic-HDF5 curve cache.\n"
                 "(The bake pipeline is being built; this version prints its usage only.)"};
    std::string scene, out;
    app.add_option("SCENE", scene, "scene .json");
    app.add_option("-o,--output", out, "output cache (.abc)");
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    }
    std::fprintf(stderr, "hairsr-bake: the bake is not implemented yet in this version\n");
    return 1;
}
