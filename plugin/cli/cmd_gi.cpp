// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr gi SCENE.json [--guides GUIDES.abc --frame F] -o GI.png`: a geometry image as a
// picture for people (like the seed paper's Fig. 7). Without a guide cache it shows the rest
// pose (paper mode: root positions; deformation mode is all zero at rest).
#include <cstdio>

#include "core/base/error.h"
#include "core/gi/preview.h"
#include "io/image/png.h"
#include "core/sr/sr_stage.h"
#include "job/bake_options.h"
#include "job/guide_frames.h"
#include "plugin/cli/run_context.h"

namespace hairsr::cli {

namespace {

struct GiArgs {
    std::string scene, guides, output, mode = "paper", res = "lr", model;
    int frame = -1, sample = -1, pixels = 8;
    float scale = 0;
};

int runGi(const GiArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    auto ctx = openScene(a.scene, g, progress, false, true, true);
    const SceneDesc& desc = ctx->scene();
    const Upres& up = *ctx->groom->upres;
    std::vector<Vec3f> gp;
    int frame = desc.frameStart;
    if (!a.guides.empty()) {
        auto cache = cachedGuides(a.guides, desc, *ctx->groom);
        frame = a.frame >= 0 ? a.frame : cache->firstFrame();
        cache->run(frame, frame, [&](int, const std::vector<Vec3f>& p) { gp = p; }, &progress);
    } else {
        gp = ctx->groom->guides.positions;
    }
    const RigidTransform head = a.guides.empty() ? RigidTransform::identity() : desc.headMotion.at(frame);
    GeometryImage img;
    if (a.mode == "paper") {
        img = up.lrPaper(gp);
        if (a.res == "hr") img = up.upsample(img);
        else if (a.res == "sr") throw ValueError("--res sr is for deformation mode");
    } else if (a.mode == "deformation") {
        img = up.lrDeformation(gp, head);
        if (a.res == "hr") img = up.upsample(img);
        else if (a.res == "sr") {
            auto model = std::make_shared<SrModel>(SrModel::load(resolveModel(a.model, desc)));
            img = makeSrStage(model, up, g.threads)(img, up);
        }
    } else {
        throw ValueError("--mode must be paper or deformation, not '" + a.mode + "'");
    }
    PreviewOptions po;
    po.sample = a.sample;
    po.scale = a.scale;
    po.pixelsPerTexel = a.pixels;
    float used = 0;
    Image8 pic = geometryImagePreview(img, po, &used);
    writePng(a.output, pic);
    progress.info("wrote " + a.output + ": " + std::to_string(img.width) + "x" + std::to_string(img.height) + " " +
                  a.mode + " image, frame " + std::to_string(frame) + ", colour scale " + std::to_string(used));
    progress.finish(true, a.output);
    return 0;
}

}  // namespace

void registerGi(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("gi", "Write a strand geometry image as a PNG for people to look at");
    auto a = std::make_shared<GiArgs>();
    cmd->add_option("SCENE", a->scene, "scene .json")->required();
    cmd->add_option("-o,--output", a->output, "output .png")->required();
    cmd->add_option("--guides", a->guides, "guide cache; without it the rest pose is shown");
    cmd->add_option("--frame", a->frame, "frame of the guide cache (default: its first)");
    cmd->add_option("--mode", a->mode, "paper (root positions, Eq. 1) or deformation (the scene's field image: root-frame offsets, or "
                                    "per-segment rotations with upres.field = rotation)")->capture_default_str();
    cmd->add_option("--res", a->res, "lr (the guides' grid), hr (bilinear upsample) or sr (the network)")->capture_default_str();
    cmd->add_option("--model", a->model, "SR model for --res sr");
    cmd->add_option("--sample", a->sample, "strand sample to show (default: root in paper mode, tip in deformation mode)");
    cmd->add_option("--scale", a->scale, "deformation offset shown at full colour, scene units (0 = auto)");
    cmd->add_option("--pixels", a->pixels, "pixels per texel")->capture_default_str();
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runGi(*a, g); }; });
}

}  // namespace hairsr::cli
