// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr scene check FILE`: validate a scene file and everything it refers to.
#include <cstdio>

#include "core/base/error.h"
#include "io/curves/curve_formats.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_file.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace {

int runSceneCheck(const std::string& file, bool load) {
    SceneDesc s = loadScene(file);
    auto missing = missingSceneFiles(s);
    if (!missing.empty()) {
        std::string all;
        for (auto& m : missing) all += (all.empty() ? "" : "; ") + m;
        throw IoError(file + ": missing files: " + all);
    }
    size_t strands = 0, scalpTris = 0;
    if (load) {
        CurveFormat f = parseCurveFormat(s.groom.format);
        StrandSet groom = readCurves(s.groom.path, f, s.groom.unitScale);
        strands = groom.strandCount();
        if (strands == 0) throw ValueError(s.groom.path.string() + ": the groom has no strands");
        if (!s.scalp.empty()) {
            TriMesh m = readMesh(s.scalp.path, s.scalp.object);
            scalpTris = m.triangleCount();
        }
        for (size_t i = 0; i < s.colliders.size(); ++i)
            if (s.colliders[i].shape == ColliderShape::Mesh)
                readMesh(s.colliders[i].mesh.path, s.colliders[i].mesh.object);
    }
    std::printf("%s: ok (scene version %d, frames %d-%d at %g fps, %zu colliders", file.c_str(), kSceneVersion,
                s.frameStart, s.frameEnd, s.fps, s.colliders.size());
    if (load) std::printf(", groom %zu strands, scalp %zu triangles", strands, scalpTris);
    std::printf(")\n");
    return 0;
}

struct ParamRow {
    std::string& out;
    template <class T>
    void operator()(const char* name, const T& value, const char* unit, double lo, double hi) const {
        char buf[256];
        std::string def, range;
        if constexpr (std::is_same_v<T, Vec3d>) {
            std::snprintf(buf, sizeof buf, "[%g, %g, %g]", value.x, value.y, value.z);
            def = buf;
            range = "any";
        } else if constexpr (std::is_same_v<T, bool>) {
            def = value ? "true" : "false";
            range = "true, false";
        } else {
            std::snprintf(buf, sizeof buf, "%g", double(value));
            def = buf;
            std::snprintf(buf, sizeof buf, "[%g, %g]", lo, hi);
            range = buf;
        }
        out += std::string("| `") + name + "` | " + def + " | " + unit + " | " + range + " |\n";
    }
};

int runSceneParams() {
    std::string out = "| key | default | unit | range |\n|---|---|---|---|\n";
    SimParams().visitFields(ParamRow{out});
    std::printf("%s", out.c_str());
    return 0;
}

}  // namespace

void registerScene(CLI::App& app, GlobalOptions& g) {
    auto* scene = app.add_subcommand("scene", "Scene file tools");
    scene->require_subcommand(1);
    auto* check = scene->add_subcommand("check", "Validate a scene file (keys, types, values, referenced files)");
    auto file = std::make_shared<std::string>();
    auto noLoad = std::make_shared<bool>(false);
    check->add_option("FILE", *file, "scene .json")->required();
    check->add_flag("--no-load", *noLoad, "check keys and files exist, but do not read the groom and meshes");
    check->callback([=, &g] { g.run = [=] { return runSceneCheck(*file, !*noLoad); }; });
    auto* params = scene->add_subcommand("params", "Print the simulator parameters (the `sim` section) as a Markdown table");
    params->callback([&g] { g.run = [] { return runSceneParams(); }; });
}

}  // namespace hairsr::cli
