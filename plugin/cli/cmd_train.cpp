// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr train`: trains the SR network (core/sr/sr_train.h) on data sets written by
// `hairsr dataset`, or on paired simulations of a scene's own groom under the procedural
// training motions (`--scene`), validated on held-out motions.
#include <cstdio>
#include <filesystem>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/base/error.h"
#include "core/learn/dataset_gen.h"
#include "core/sr/sr_train.h"
#include "plugin/cli/run_context.h"
#include "plugin/cli/sr_bridge.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct TrainArgs {
    std::string data, val, scene, size = "default", output, from, lossCsv, checkpoint, schedule = "cosine";
    int steps = 0, batch = 8, patch = 0, motions = 8, valMotions = 2, frames = 24, validateEvery = 100;
    double learningRate = 1e-3;
    uint64_t seed = 1;
    bool resume = false;
};

void applyTrainOptions(const TrainArgs& a, const GlobalOptions& g, TrainOptions& o, int defaultSteps) {
    o.steps = a.steps > 0 ? a.steps : defaultSteps;
    o.batch = a.batch;
    o.patch = a.patch;
    o.learningRate = a.learningRate;
    o.schedule = a.schedule;
    o.seed = a.seed;
    o.threads = g.threads;
    o.validateEvery = a.validateEvery;
    o.resume = a.resume;
    if (!a.checkpoint.empty()) o.checkpointDir = a.checkpoint;
    else if (a.resume) o.checkpointDir = a.output + ".ckpt";
}

int finishTraining(const TrainArgs& a, CliProgress& progress, const TrainReport& r) {
    const fs::path csv = a.lossCsv.empty() ? fs::path(a.output + ".loss.csv") : fs::path(a.lossCsv);
    writeLossCsv(csv, r);
    std::string line = "wrote " + a.output + " (" + r.config.name + ", " + std::to_string(r.steps) + " steps in " +
                       std::to_string(int(r.seconds + 0.5)) + " s; loss log " + csv.string() + ")";
    if (!r.valRms.empty()) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "; validation RMS %.3f mm, bilinear %.3f mm (%.2fx)", r.valRms.back() * 1e3,
                      r.baselineValRms * 1e3, r.baselineValRms > 0 ? r.valRms.back() / r.baselineValRms : 0.0);
        line += buf;
    }
    progress.info(line);
    progress.finish(true, a.output);
    return 0;
}

SrConfig architecture(const TrainArgs& a, CliProgress& progress) {
    if (a.from.empty() || a.from == "scratch") return SrConfig::preset(a.size);
    // core/sr's trainer starts from fresh weights; a given model lends its architecture.
    const fs::path from = a.from == "default" ? defaultModelPath() : fs::path(a.from);
    SrConfig c = SrModel::load(from).config();
    progress.warn("--from " + from.string() + ": core/sr's trainer has no initial-weights option yet; trained from "
                  "fresh weights with that model's architecture (" + std::to_string(c.features) + " features, " +
                  std::to_string(c.blocks) + " blocks)");
    SrConfig arch = SrConfig::preset("default");
    arch.features = c.features;
    arch.blocks = c.blocks;
    arch.tailConvs = c.tailConvs;
    return arch;
}

int runTrainData(const TrainArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    SrDataset train = SrDataset::load(a.data);
    SrDataset val;
    if (!a.val.empty()) val = SrDataset::load(a.val);
    SrConfig c = architecture(a, progress);
    c.name = a.size + " preset, trained on " + fs::path(a.data).filename().string() + " (" +
             std::to_string(train.size()) + " samples)";
    TrainOptions o;
    applyTrainOptions(a, g, o, 2000);
    TrainReport r = trainSrModel(c, train, val.empty() ? nullptr : &val, o, a.output, &progress);
    return finishTraining(a, progress, r);
}

int runTrainScene(const TrainArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    auto ctx = openScene(a.scene, g, progress, true, true, true);
    const SceneDesc& desc = ctx->scene();
    const Upres& up = *ctx->groom->upres;
    SrDataset train, val;
    auto collect = [&](DataSplit split, int count, SrDataset& out) {
        std::vector<SceneDesc> scenes = sceneWithMotions(desc, split, MotionRange::InRange, count, a.frames, a.seed);
        for (size_t i = 0; i < scenes.size(); ++i) {
            PairedFrames f = simulatePaired(scenes[i], *ctx->groom, &ctx->colliders, &progress);
            appendSamples(up, f, out);
            progress.report(split == DataSplit::Train ? "simulate train motions" : "simulate held-out motions",
                            int64_t(i + 1), int64_t(scenes.size()));
        }
    };
    Stopwatch sw;
    collect(DataSplit::Train, a.motions, train);
    if (a.valMotions > 0) collect(DataSplit::Val, a.valMotions, val);
    progress.stageDone("paired simulations", sw.ms() / 1000);
    SrConfig c = architecture(a, progress);
    c.name = "trained on " + fs::path(a.scene).filename().string() + "'s groom (" + std::to_string(a.motions) +
             " procedural motions x " + std::to_string(a.frames) + " frames)";
    TrainOptions o;
    applyTrainOptions(a, g, o, 400);
    TrainReport r = trainSrModel(c, train, val.empty() ? nullptr : &val, o, a.output, &progress);
    return finishTraining(a, progress, r);
}

}  // namespace

void registerTrain(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("train",
                                   "Train the SR network on `hairsr dataset` files (--data) or on a scene's own "
                                   "groom under procedural motions (--scene)");
    auto a = std::make_shared<TrainArgs>();
    auto* data = cmd->add_option("--data", a->data, "training data set (.h5 from `hairsr dataset`)");
    cmd->add_option("--val", a->val, "validation data set (.h5)");
    auto* scene = cmd->add_option("--scene", a->scene, "train on this scene's groom (paired simulations)");
    data->excludes(scene);
    cmd->add_option("-o,--output", a->output, "model file to write (.hsrm)")->required();
    cmd->add_option("--size", a->size, "small, default or large")->check(CLI::IsMember({"small", "default", "large"}));
    cmd->add_option("--from", a->from, "take the architecture of this model ('default' = the shipped one, "
                                       "'scratch' = --size)");
    cmd->add_option("--steps", a->steps, "optimiser steps (default 2000; 400 with --scene)")->check(CLI::Range(1, 10000000));
    cmd->add_option("--batch", a->batch, "samples per step")->check(CLI::Range(1, 4096));
    cmd->add_option("--patch", a->patch, "HR patch edge in texels (0 = whole images)")->check(CLI::Range(0, 8192));
    cmd->add_option("--lr", a->learningRate, "peak learning rate")->check(CLI::PositiveNumber);
    cmd->add_option("--schedule", a->schedule, "constant, cosine or step")->check(CLI::IsMember({"constant", "cosine", "step"}));
    cmd->add_option("--seed", a->seed, "seed of weights, data order and scene motions");
    cmd->add_option("--validate-every", a->validateEvery, "steps between validations")->check(CLI::Range(0, 10000000));
    cmd->add_option("--loss-csv", a->lossCsv, "loss log (default MODEL.loss.csv)");
    cmd->add_option("--checkpoint", a->checkpoint, "checkpoint folder (default MODEL.ckpt with --resume)");
    cmd->add_flag("--resume", a->resume, "continue from the checkpoint");
    cmd->add_option("--motions", a->motions, "--scene: training motions")->check(CLI::Range(1, 10000));
    cmd->add_option("--val-motions", a->valMotions, "--scene: held-out validation motions")->check(CLI::Range(0, 10000));
    cmd->add_option("--frames", a->frames, "--scene: frames per motion")->check(CLI::Range(2, 100000));
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] {
        if (a->data.empty() && a->scene.empty()) throw CLI::ValidationError("train", "give --data or --scene");
        g.run = [a, &g] { return a->scene.empty() ? runTrainData(*a, g) : runTrainScene(*a, g); };
    });
}

}  // namespace hairsr::cli
