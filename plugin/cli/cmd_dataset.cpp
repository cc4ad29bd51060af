// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr dataset --out FILE.h5 --split train|val|bench ...`: SR training data from paired
// simulations of the procedural scene family (core/learn/procedural.h).
#include <cstdio>

#include "core/base/error.h"
#include "core/learn/dataset_gen.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"
#include "plugin/cli/commands.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

namespace hairsr::cli {

namespace {

struct DatasetArgs {
    std::string out, split = "train", range = "in";
    int scenes = 24, frames = 24, lr = 16, hr = 0;
    unsigned dense = 1500, samples = 16;
    uint64_t seed = 1;
    double smoothness = kSrTargetSmoothness;
    int denseSubsteps = 0;
};

int runDataset(const DatasetArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              g.threads > 0 ? size_t(g.threads) : size_t(tbb::info::default_concurrency()));
    DatasetOptions o;
    o.split = parseSplit(a.split);
    o.range = parseMotionRange(a.range);
    o.scenes = a.scenes;
    o.seed = a.seed;
    o.smoothness = a.smoothness;
    o.denseSubsteps = a.denseSubsteps;
    o.sizes.denseStrands = a.dense;
    o.sizes.samples = a.samples;
    o.sizes.frames = a.frames;
    o.sizes.lrSize = a.lr;
    o.sizes.hrSize = a.hr > 0 ? a.hr : 2 * a.lr;
    DatasetReport rep;
    SrDataset data = generateDataset(o, &progress, &rep);
    data.save(a.out);
    progress.info("wrote " + a.out + ": " + std::to_string(rep.samples) + " samples from " + std::to_string(rep.scenes) +
                  " scenes (" + std::to_string(rep.denseStrands) + " dense strands, " + std::to_string(rep.guides) +
                  " guides, " + std::to_string(o.sizes.samples) + " samples each) in " +
                  std::to_string(int(rep.seconds + 0.5)) + " s (setup " + std::to_string(int(rep.setupSeconds + 0.5)) +
                  " s, simulation " + std::to_string(int(rep.simSeconds + 0.5)) + " s, features " +
                  std::to_string(int(rep.featureSeconds + 0.5)) + " s)");
    progress.finish(true, a.out);
    return 0;
}

}  // namespace

void registerDataset(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("dataset", "SR training data from paired simulations of procedural scenes");
    auto a = std::make_shared<DatasetArgs>();
    cmd->add_option("--out,-o", a->out, "output data set (.h5)")->required();
    cmd->add_option("--split", a->split, "train, val or bench (disjoint grooms and motions)")
        ->check(CLI::IsMember({"train", "val", "bench"}));
    cmd->add_option("--range", a->range, "bench motions: in, edge, beyond or novel")
        ->check(CLI::IsMember({"in", "edge", "beyond", "novel"}));
    cmd->add_option("--scenes", a->scenes, "scenes (grooms x motions)")->check(CLI::Range(1, 100000));
    cmd->add_option("--frames", a->frames, "frames per scene (24 fps)")->check(CLI::Range(2, 100000));
    cmd->add_option("--seed", a->seed, "seed of the scene family");
    cmd->add_option("--dense-substeps", a->denseSubsteps, "substeps of the dense reference simulation (0 = the "
                                                         "scene's, as the guides): a converged reference")
        ->check(CLI::Range(0, 1000));
    cmd->add_option("--smoothness", a->smoothness, "smoothness of the least-squares target field (relative "
                                                   "weight; larger = smoother, closer to bilinear)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_option("--dense", a->dense, "dense strands per groom")->check(CLI::Range(16u, 2000000u));
    cmd->add_option("--samples", a->samples, "points per strand")->check(CLI::Range(4u, 128u));
    cmd->add_option("--lr", a->lr, "LR grid, texels per side")->check(CLI::Range(2, 1024));
    cmd->add_option("--hr", a->hr, "HR grid, texels per side (default 2 x lr)");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runDataset(*a, g); }; });
}

}  // namespace hairsr::cli
