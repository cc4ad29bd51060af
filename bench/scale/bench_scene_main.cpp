// SPDX-License-Identifier: GPL-3.0-or-later
// hairsr_bench_scene: writes one held-out benchmark scene of `hairsr bench` (bench/suite/
// bench_scenes.h) at a given size to a folder, so that the bake and the full simulation can be
// timed on it by hand or by bench/scale/scaling.sh (docs/benchmarks.md, "Scaling").
//   hairsr_bench_scene --strands N [--samples 32] [--guides 256] [--frames 24]
//                      [--guide-substeps S] [--substeps S] --out DIR
// Prints the scene file's path on stdout: scene.json, or with --guide-substeps a copy whose
// guides run at S substeps (scene_guides.json), and with --substeps also a copy whose full
// simulation runs at S substeps (scene_sim.json, printed on a second line).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "bench/suite/bench_scenes.h"

int main(int argc, char** argv) {
    hairsr::BenchSceneSpec spec;
    std::string out;
    int guideSubsteps = 0, substeps = 0;
    for (int i = 1; i < argc; ++i) {
        const char* a = argv[i];
        if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
            std::printf("usage: hairsr_bench_scene --strands N [--samples 32] [--guides 256] [--frames 24] "
                        "[--guide-substeps S (0 = the scene's)] [--substeps S (full simulation)] --out DIR\n");
            return 0;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr, "option %s needs a value (--help for usage)\n", a);
            return 2;
        }
        const char* v = argv[++i];
        if (!std::strcmp(a, "--strands")) spec.strands = uint32_t(std::strtoul(v, nullptr, 10));
        else if (!std::strcmp(a, "--samples")) spec.samples = uint32_t(std::strtoul(v, nullptr, 10));
        else if (!std::strcmp(a, "--guides")) spec.guides = uint32_t(std::strtoul(v, nullptr, 10));
        else if (!std::strcmp(a, "--frames")) spec.frames = std::atoi(v);
        else if (!std::strcmp(a, "--guide-substeps")) guideSubsteps = std::atoi(v);
        else if (!std::strcmp(a, "--substeps")) substeps = std::atoi(v);
        else if (!std::strcmp(a, "--out")) out = v;
        else {
            std::fprintf(stderr, "unknown option %s (--help for usage)\n", a);
            return 2;
        }
    }
    if (out.empty()) {
        std::fprintf(stderr, "--out DIR is required\n");
        return 2;
    }
    try {
        hairsr::BenchScene sc = hairsr::writeBenchScene(spec, 0, out);
        std::filesystem::path file = sc.file;
        if (guideSubsteps > 0)
            file = hairsr::writeGuideVariant(sc, guideSubsteps, sc.file.parent_path() / "scene_guides.json");
        std::printf("%s\n", file.string().c_str());
        if (substeps > 0) {
            const std::filesystem::path sim = hairsr::writeSceneVariant(sc, substeps, sc.desc.sim.iterations,
                                                                        sc.file.parent_path() / "scene_sim.json");
            std::printf("%s\n", sim.string().c_str());
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hairsr_bench_scene: %s\n", e.what());
        return 1;
    }
    return 0;
}
