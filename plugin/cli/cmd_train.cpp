// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr train`: trains the SR network (core/learn/sr_train.h) on data sets written by
// `hairsr dataset`, or on paired simulations of a scene's own groom under the procedural
// training motions (`--scene`), validated on held-out motions. `--plot` draws the loss curves
// (this run and, with `--plot-also`, earlier runs' loss logs) as a PNG.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/base/error.h"
#include "core/learn/dataset_gen.h"
#include "core/learn/evaluate.h"
#include "core/learn/sr_target.h"
#include "core/sr/sr_stage.h"
#include "core/render/plot_script.h"
#include "core/learn/sr_strand_train.h"
#include "core/learn/sr_train.h"
#include "plugin/cli/run_context.h"
#include "job/bake_options.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct TrainArgs {
    std::string data, val, scene, size = "default", output, from, init, lossCsv, checkpoint, schedule = "cosine", plot;
    std::string motionRange = "in";  ///< --scene: train and validate on motions up to this range
    std::vector<std::string> plotAlso;
    std::string compare = "default";
    std::string units = "metres";  ///< fresh networks: "length" = in units of the strand's rest length
    double plotBaselineMm = 0;
    double smoothness = kSrTargetSmoothness;  ///< --scene: of the training target
    int steps = 0, batch = 0, patch = 0, motions = 16, valMotions = 2, frames = 24, validateEvery = 100;
    double learningRate = 1e-3;
    uint64_t seed = 1;
    bool resume = false, fromScratch = false, keepLast = false, sizeGiven = false;
    /// "strand" (the per-strand decoder, the default) or "image" (the seed paper's network).
    std::string decoder;
    int neighbours = 8, framesPerStrand = 8, maxStrands = 400, maxScenes = 0;
    double lengthPower = 0;
    bool noTemporal = false;
    int guideSubsteps = 0, denseSubsteps = 0;  ///< --scene: 0 = the scene's sim.substeps
    std::string commandLine;  ///< the command as typed, for the model's recipe
};

/// The decoder of this run: --decoder, else image for a .h5 data set and strand otherwise.
std::string decoderOf(const TrainArgs& a) {
    if (!a.decoder.empty()) return a.decoder;
    if (!a.data.empty() && fs::path(a.data).extension() == ".h5") return "image";
    return "strand";
}

/// The initial-weights model of this run: --init ('default' = the shipped model); empty = fresh
/// weights. (`--scene` trains from scratch unless --init is given: on the example groom that
/// measured better than fine-tuning the shipped model, docs/model.md.)
fs::path initModel(const TrainArgs& a) {
    if (!a.init.empty()) return resolveModel(a.init);
    return {};
}

void applyTrainOptions(const TrainArgs& a, const GlobalOptions& g, TrainOptions& o, int defaultSteps) {
    o.steps = a.steps > 0 ? a.steps : defaultSteps;
    o.batch = a.batch > 0 ? a.batch : 8;
    o.patch = a.patch;
    o.learningRate = a.learningRate;
    o.schedule = a.schedule;
    o.seed = a.seed;
    o.threads = g.threads;
    o.validateEvery = a.validateEvery;
    o.resume = a.resume;
    o.init = initModel(a);
    o.keepBest = !a.keepLast;
    if (!a.checkpoint.empty()) o.checkpointDir = a.checkpoint;
    else if (a.resume) o.checkpointDir = a.output + ".ckpt";
}


/// One run's loss log: train loss per step (normalised units), validation RMS (metres) at the
/// steps it ran.
struct LossLog {
    std::string name;
    std::vector<double> step, train;
    std::vector<double> valStep, valRms;
};

/// Reads a loss log written by writeLossCsv (`step,train_loss,learning_rate,val_rms`).
LossLog readLossCsv(const fs::path& file) {
    std::ifstream in(file);
    if (!in) throw IoError("--plot-also " + file.string() + ": cannot open the loss log");
    LossLog l;
    l.name = file.filename().string();
    for (const char* suffix : {".loss.csv", ".csv", ".hsrm"}) {
        const std::string sfx = suffix;
        if (l.name.size() > sfx.size() && l.name.compare(l.name.size() - sfx.size(), sfx.size(), sfx) == 0)
            l.name.resize(l.name.size() - sfx.size());
    }
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (lineNo == 1) {
            if (line.rfind("step,train_loss", 0) != 0)
                throw FormatError("--plot-also " + file.string() + ": line 1 is not the loss-log header "
                                  "'step,train_loss,learning_rate,val_rms'");
            continue;
        }
        if (line.empty()) continue;
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) f.push_back(cell);
        if (line.back() == ',') f.emplace_back();
        if (f.size() != 4 && f.size() != 5)  // 5: with the `kept` column
            throw FormatError("--plot-also " + file.string() + ": line " + std::to_string(lineNo) + " has " +
                              std::to_string(f.size()) + " fields, expected 4 or 5");
        try {
            const double step = std::stod(f[0]);
            if (!f[1].empty()) {  // empty on the step-0 validation of initial weights
                l.step.push_back(step);
                l.train.push_back(std::stod(f[1]));
            }
            if (!f[3].empty()) {
                l.valStep.push_back(step);
                l.valRms.push_back(std::stod(f[3]));
            }
        } catch (const std::logic_error&) {
            throw FormatError("--plot-also " + file.string() + ": line " + std::to_string(lineNo) +
                              ": a field is not a number");
        }
    }
    if (l.step.empty()) throw FormatError("--plot-also " + file.string() + ": no steps in the loss log");
    return l;
}

/// Draws the loss logs `logs` (this run's and the --plot-also ones, each already read by
/// readLossCsv, so well formed) into `file` with scripts/plot_loss.py: train loss and validation
/// RMS in mm against step, one colour per log; the bilinear baseline (`baselineRms`, metres) as a
/// grey line. Without a Python that imports matplotlib it says how to draw it instead (false).
bool writeLossPlot(const fs::path& file, const std::vector<fs::path>& logs, double baselineRms, Progress* progress) {
    std::vector<std::string> args;
    for (const fs::path& l : logs) args.push_back(l.string());
    args.insert(args.end(), {"-o", file.string()});
    if (baselineRms > 0) {
        char mm[32];
        std::snprintf(mm, sizeof mm, "%.6g", baselineRms * 1e3);
        args.insert(args.end(), {"--baseline-mm", mm});
    }
    const PlotScriptRun run = runPlotScript("plot_loss.py", args);
    if (!run.drawn && progress)
        progress->warn("train: " + file.string() + " not drawn: " + run.reason + "; then draw it with: " + run.command);
    return run.drawn;
}

/// `metresPerUnit`: the unit of the validation figures of an image model (its data are in
/// scene units); strand models report metres (1).
int finishTraining(const TrainArgs& a, CliProgress& progress, const TrainReport& r, double metresPerUnit = 1.0) {
    const fs::path csv = a.lossCsv.empty() ? fs::path(a.output + ".loss.csv") : fs::path(a.lossCsv);
    // The loss log and the plot in metres (radians for a rotation field), whatever the scene unit.
    TrainReport inMetres = r;
    const double toMetres = r.config.field == "rotation" || r.config.strandDecoder() ? 1.0 : metresPerUnit;
    for (double& v : inMetres.valRms) v *= toMetres;
    inMetres.baselineValRms *= toMetres;
    inMetres.keptValRms *= toMetres;
    writeLossCsv(csv, inMetres);
    if (!a.plot.empty()) {
        std::vector<fs::path> logs;
        for (const std::string& f : a.plotAlso) {
            readLossCsv(f);  // a clean error for a log that is not one
            logs.push_back(f);
        }
        logs.push_back(csv);
        writeLossPlot(a.plot, logs, a.plotBaselineMm > 0 ? a.plotBaselineMm * 1e-3 : inMetres.baselineValRms, &progress);
    }
    std::string line = "wrote " + a.output + " (" + r.config.name +
                       (r.config.lengthUnits() ? ", in length units" : "") + ", " + std::to_string(r.steps) + " steps in " +
                       std::to_string(int(r.seconds + 0.5)) + " s; loss log " + csv.string() + ")";
    if (!inMetres.valRms.empty() && r.config.strandDecoder()) {
        char buf[256];
        std::snprintf(buf, sizeof buf,
                      "; weights of step %d: validation position error %.3f mm (before the post-process), "
                      "inverse-distance weights %.3f mm (%.2fx)",
                      r.keptStep, inMetres.keptValRms * 1e3, inMetres.baselineValRms * 1e3,
                      inMetres.baselineValRms > 0 ? inMetres.keptValRms / inMetres.baselineValRms : 0.0);
        line += buf;
        if (r.keptStep != r.steps) {
            std::snprintf(buf, sizeof buf, "; last step %.3f mm", inMetres.valRms.back() * 1e3);
            line += buf;
        }
    } else if (!inMetres.valRms.empty()) {
        const TrainReport& r = inMetres;
        // The field's units: metres (displacement) or radians (rotation), printed x 1000.
        const char* unit = r.config.field == "rotation" ? "mrad" : "mm";
        char buf[256];
        std::snprintf(buf, sizeof buf, "; weights of step %d: validation RMS %.3f %s, bilinear %.3f %s (%.2fx)",
                      r.keptStep, r.keptValRms * 1e3, unit, r.baselineValRms * 1e3, unit,
                      r.baselineValRms > 0 ? r.keptValRms / r.baselineValRms : 0.0);
        line += buf;
        if (!r.valSteps.empty() && r.valSteps.front() == 0) {
            std::snprintf(buf, sizeof buf, "; initial model %.3f %s", r.valRms.front() * 1e3, unit);
            line += buf;
        }
        if (r.keptStep != r.steps) {
            std::snprintf(buf, sizeof buf, "; last step %.3f %s", r.valRms.back() * 1e3, unit);
            line += buf;
        }
    }
    progress.info(line);
    return 0;
}

/// The network to train: the initial model's (fine-tuning, unless --size names another, which
/// the trainer then reports as a mismatch), --from's architecture, or the --size preset.
SrConfig architecture(const TrainArgs& a, int staticChannels) {
    fs::path from;
    const fs::path init = initModel(a);
    if (!init.empty() && !a.sizeGiven) from = init;
    else if (!a.from.empty() && a.from != "scratch") from = resolveModel(a.from);
    if (from.empty()) {
        SrConfig c = SrConfig::preset(a.size);
        if (a.units == "length") setSrLengthUnits(c, staticChannels);
        return c;
    }
    // An --init model's units replace these in the trainer; --from's are taken with its shape.
    SrConfig c = SrModel::load(from).config();
    SrConfig arch = SrConfig::preset("default");
    arch.features = c.features;
    arch.blocks = c.blocks;
    arch.tailConvs = c.tailConvs;
    arch.unitChannel = c.unitChannel;
    arch.lengthChannels = c.lengthChannels;
    return arch;
}

/// The per-strand decoder to train: the --init model's architecture, else the --size preset
/// with --neighbours and (unless --no-temporal) the previous frame's guides.
SrConfig strandArchitecture(const TrainArgs& a) {
    const fs::path init = initModel(a);
    SrConfig c = SrConfig::strandPreset(a.size);
    if (!init.empty() && !a.sizeGiven) {
        const SrConfig ic = SrModel::load(init).config();
        if (!ic.strandDecoder())
            throw ModelError("--init " + init.string() + ": an image network cannot start a per-strand decoder "
                             "(--decoder image trains image networks)");
        c.hidden = ic.hidden;
        c.neighbours = ic.neighbours;
        c.temporal = ic.temporal;
        return c;
    }
    c.neighbours = a.neighbours;
    c.temporal = !a.noTemporal;
    return c;
}

StrandTrainOptions strandTrainOptions(const TrainArgs& a, const GlobalOptions& g, int defaultSteps) {
    StrandTrainOptions o;
    o.steps = a.steps > 0 ? a.steps : defaultSteps;
    o.batchStrands = a.batch > 0 ? a.batch : 256;
    o.framesPerStrand = a.framesPerStrand;
    o.learningRate = a.learningRate;
    o.schedule = a.schedule;
    o.seed = a.seed;
    o.threads = g.threads;
    o.validateEvery = a.validateEvery;
    o.keepBest = !a.keepLast;
    o.lengthPower = a.lengthPower;
    o.init = initModel(a);
    return o;
}

/// The spec text of a folder's first and last shard (how its data were made).
std::string shardSummary(const fs::path& folder) {
    const std::vector<fs::path> files = strandShards(folder);
    std::string out = folder.filename().string() + ": " + std::to_string(files.size()) + " shards; first " +
                      loadStrandScene(files.front()).spec;
    if (files.size() > 1) out += "; last " + loadStrandScene(files.back()).spec;
    return out;
}

int runTrainStrandData(const TrainArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    Stopwatch sw;
    const std::vector<StrandScene> train = loadStrandScenes(a.data, a.maxStrands, a.maxScenes, a.seed, &progress);
    std::vector<StrandScene> val;
    if (!a.val.empty()) val = loadStrandScenes(a.val, 0, 0, a.seed, &progress);
    progress.stageDone("read shards", sw.ms() / 1000);
    SrConfig c = strandArchitecture(a);
    const fs::path init = initModel(a);
    c.name = std::string(init.empty() ? "per-strand decoder, " + a.size + " preset, trained" : "fine-tuned from " + init.filename().string()) +
             " on " + fs::path(a.data).filename().string() + " (" + std::to_string(train.size()) + " scenes)";
    c.recipe = "command: " + a.commandLine + "\ntraining data " + shardSummary(a.data) +
               (a.val.empty() ? std::string() : "\nvalidation data " + shardSummary(a.val));
    TrainReport r = trainStrandModel(c, train, val, strandTrainOptions(a, g, 3000), a.output, &progress);
    const int rc = finishTraining(a, progress, r);
    progress.finish(true, a.output);
    return rc;
}

/// The image network's samples of a folder of shards (shard-*.img.h5, `hairsr dataset --images`)
/// or of one .h5 file.
SrDataset loadImageData(const std::string& path) {
    if (!fs::is_directory(path)) return SrDataset::load(path);
    SrDataset all;
    for (const fs::path& f : strandShards(path)) {
        const fs::path img = f.parent_path() / (f.stem().string() + ".img.h5");
        if (!fs::exists(img)) throw IoError(img.string() + ": no image samples beside the shard (make the data set with --images)");
        SrDataset d = SrDataset::load(img);
        if (all.empty()) all.setField(d.field());
        for (const SrSample& smp : d.samples()) all.append(smp);
    }
    return all;
}

int runTrainData(const TrainArgs& a, const GlobalOptions& g) {
    if (decoderOf(a) == "strand") return runTrainStrandData(a, g);
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    SrDataset train = loadImageData(a.data);
    SrDataset val;
    if (!a.val.empty()) val = loadImageData(a.val);
    SrConfig c = architecture(a, train.staticChannels());
    const fs::path init = initModel(a);
    c.name = (init.empty() ? a.size + " preset, trained" : "fine-tuned from " + init.filename().string()) + " on " +
             fs::path(a.data).filename().string() + " (" + std::to_string(train.size()) + " samples)";
    TrainOptions o;
    applyTrainOptions(a, g, o, 2000);
    TrainReport r = trainSrModel(c, train, val.empty() ? nullptr : &val, o, a.output, &progress);
    const int rc = finishTraining(a, progress, r);
    progress.finish(true, a.output);
    return rc;
}

/// Position error of the trained model, the `--compare` model and the network-free methods on
/// the held-out motions (docs/benchmarks.md), printed as a markdown table.
void reportHeldOut(const TrainArgs& a, const GlobalOptions& g, RunContext& ctx, const std::vector<SceneDesc>& scenes,
                   const std::vector<PairedFrames>& frames, CliProgress& progress) {
    const Upres& up = *ctx.groom->upres;
    const GroomSetup& groom = *ctx.groom;
    // The groom in the other field mode: a --compare model of that mode runs on it, and the
    // network-free field is shown in both modes (which suits this groom is worth knowing).
    const GiMode ownMode = up.options().fieldMode;
    const GiMode otherMode = ownMode == GiMode::Rotation ? GiMode::Deformation : GiMode::Rotation;
    UpresOptions otherOptions = up.options();
    otherOptions.fieldMode = otherMode;
    auto other = std::make_shared<const Upres>(groom.scalp, groom.guides, groom.dense, otherOptions);
    std::vector<EvalMethod> methods;
    auto addModel = [&](const fs::path& file, const std::string& label) {
        auto model = std::make_shared<SrModel>(SrModel::load(file));
        const bool otherField = model->config().field == giModeName(otherMode);
        const Upres& on = otherField ? *other : up;
        methods.push_back({label + (otherField ? std::string(" (") + giModeName(otherMode) + " field)" : ""), Method::Sr,
                           makeSrStage(model, on, srStageOptions(ctx.scene(), g.threads)), otherField ? other : nullptr});
    };
    addModel(a.output, "sr " + fs::path(a.output).stem().string() + " (this groom)");
    if (a.compare != "none") {
        try {
            const fs::path otherModel = resolveModel(a.compare);
            addModel(otherModel, "sr " + otherModel.stem().string());
        } catch (const ModelError& e) {
            progress.warn(std::string("--compare: ") + e.what() + "; not compared");
        }
    }
    methods.push_back({std::string("field (") + giModeName(ownMode) + ")", Method::Field, {}, nullptr});
    methods.push_back({std::string("field (") + giModeName(otherMode) + ")", Method::Field, {}, other});
    for (Method m : {Method::Paper, Method::Interp, Method::InterpFtl}) methods.push_back({methodName(m), m, {}, nullptr});
    std::vector<PositionErrorAccumulator> acc = makeAccumulators(*ctx.groom, methods.size());
    std::vector<MethodResult> res;
    std::vector<double> ms(methods.size(), 0.0);
    for (size_t i = 0; i < scenes.size(); ++i) {
        res = evaluateMethods(scenes[i], *ctx.groom, &ctx.colliders, frames[i], methods, &acc, &progress);
        for (size_t k = 0; k < res.size() && k < ms.size(); ++k) ms[k] += res[k].msPerFrame / double(scenes.size());
        progress.report("evaluate held-out motions", int64_t(i + 1), int64_t(scenes.size()));
    }
    const double mm = ctx.scene().metresPerUnit * 1e3;
    progress.info("position error on " + std::to_string(scenes.size()) + " held-out motions x " +
                  std::to_string(a.frames) + " frames (non-guide strands, every frame but the first):");
    progress.info("| method | mean mm | p95 mm | mean % len | p95 % len | ms/frame |");
    progress.info("|---|---|---|---|---|---|");
    for (size_t k = 0; k < res.size(); ++k) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "| %s | %.2f | %.2f | %.2f | %.2f | %.1f |", res[k].label.c_str(),
                      res[k].error.mean * mm, res[k].error.p95 * mm, res[k].error.meanPercent,
                      res[k].error.p95Percent, ms[k]);
        progress.info(buf);
    }
}

int runTrainScene(const TrainArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    auto ctx = openScene(a.scene, g, progress, true, true, true);
    const SceneDesc& desc = ctx->scene();
    const Upres& up = *ctx->groom->upres;
    const bool strand = decoderOf(a) == "strand";
    // The static channels of the model to fine-tune (models of the first feature set have
    // fewer), else the current feature set.
    const fs::path initFile = initModel(a);
    const int staticChannels =
        initFile.empty() || strand ? kSrStaticChannels : SrModel::load(initFile).config().staticChannels;
    SrDataset train, val;
    std::vector<StrandScene> strandTrain, strandVal;
    std::vector<SceneDesc> valScenes;
    std::vector<PairedFrames> valFrames;
    const int guideSubsteps = a.guideSubsteps > 0 ? a.guideSubsteps : desc.sim.substeps;
    const int denseSubsteps = a.denseSubsteps > 0 ? a.denseSubsteps : guideSubsteps;
    auto collect = [&](DataSplit split, int count, SrDataset& out) {
        std::vector<SceneDesc> scenes = sceneWithMotions(desc, split, parseMotionRange(a.motionRange), count, a.frames, a.seed);
        for (size_t i = 0; i < scenes.size(); ++i) {
            scenes[i].sim.substeps = guideSubsteps;
            PairedFrames f = simulatePaired(scenes[i], *ctx->groom, &ctx->colliders, &progress, denseSubsteps);
            if (strand) {
                const std::string spec = "{\"scene\":\"" + fs::path(a.scene).filename().string() + "\",\"split\":\"" +
                                         splitName(split) + "\",\"motion\":" + std::to_string(i) + ",\"substeps\":" +
                                         std::to_string(guideSubsteps) + ",\"dense_substeps\":" + std::to_string(denseSubsteps) + "}";
                (split == DataSplit::Train ? strandTrain : strandVal).push_back(strandScene(scenes[i], *ctx->groom, f, spec));
            } else {
                appendSamples(up, f, out, staticChannels, a.smoothness);
            }
            if (split == DataSplit::Val) {
                valScenes.push_back(scenes[i]);
                valFrames.push_back(std::move(f));
            }
            progress.report(split == DataSplit::Train ? "simulate train motions" : "simulate held-out motions",
                            int64_t(i + 1), int64_t(scenes.size()));
        }
    };
    Stopwatch sw;
    collect(DataSplit::Train, a.motions, train);
    if (a.valMotions > 0) collect(DataSplit::Val, a.valMotions, val);
    progress.stageDone("paired simulations", sw.ms() / 1000);
    const fs::path init = initModel(a);
    const std::string what = fs::path(a.scene).filename().string() + "'s groom (" + std::to_string(a.motions) +
                             " procedural motions" + (a.motionRange == "in" ? std::string() : " up to the " + a.motionRange + " range") +
                             " x " + std::to_string(a.frames) + " frames, guides at " + std::to_string(guideSubsteps) +
                             " substeps, dense reference at " + std::to_string(denseSubsteps) + ")";
    TrainReport r;
    if (strand) {
        SrConfig c = strandArchitecture(a);
        c.name = (init.empty() ? std::string("per-strand decoder trained") : "fine-tuned from " + init.filename().string()) +
                 " on " + what;
        c.recipe = "command: " + a.commandLine + "\ntraining data: " + what;
        r = trainStrandModel(c, strandTrain, strandVal, strandTrainOptions(a, g, 3000), a.output, &progress);
    } else {
        SrConfig c = architecture(a, staticChannels);
        c.name = (init.empty() ? std::string("trained") : "fine-tuned from " + init.filename().string()) + " on " + what;
        c.recipe = "command: " + a.commandLine;
        TrainOptions o;
        applyTrainOptions(a, g, o, 400);
        r = trainSrModel(c, train, val.empty() ? nullptr : &val, o, a.output, &progress);
    }
    const int rc = finishTraining(a, progress, r, desc.metresPerUnit);
    if (!valScenes.empty()) reportHeldOut(a, g, *ctx, valScenes, valFrames, progress);
    progress.finish(true, a.output);
    return rc;
}

/// `--plot` with only `--plot-also`: redraws earlier runs' loss logs, trains nothing.
int runPlotOnly(const TrainArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    std::vector<LossLog> runs;
    std::vector<fs::path> logs;
    for (const std::string& f : a.plotAlso) {
        runs.push_back(readLossCsv(f));
        logs.push_back(f);
    }
    if (writeLossPlot(a.plot, logs, a.plotBaselineMm * 1e-3, &progress))
        progress.info("wrote " + a.plot + " (" + std::to_string(runs.size()) + " loss logs)");
    progress.finish(true, a.plot);
    return 0;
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
    cmd->add_option("-o,--output", a->output, "model file to write (.hsrm); required unless only redrawing loss "
                                              "logs (--plot with --plot-also, no --data/--scene)");
    auto* size = cmd->add_option("--size", a->size, "small, default or large (default: the --init model's, else "
                                                 "default)")->check(CLI::IsMember({"small", "default", "large"}));
    cmd->add_option("--from", a->from, "take the architecture (not the weights) of this model ('default' = the "
                                       "shipped one, 'scratch' = --size)");
    auto* init = cmd->add_option("--init", a->init, "start from this model's weights and normalisation (fine-tuning; "
                                                    "'default' = the shipped model); its architecture and data "
                                                    "shapes must fit");
    auto* scratch = cmd->add_flag("--from-scratch", a->fromScratch, "fresh weights (the default since --scene "
                                                                     "stopped fine-tuning the shipped model; kept "
                                                                     "for scripts)");
    scratch->excludes(init);
    cmd->add_option("--units", a->units, "fresh networks (--size): 'length' = lengths in units of the strand's "
                                         "rest length, so short and long grooms look alike; 'metres'. Fine-tuning "
                                         "keeps the --init model's")
        ->check(CLI::IsMember({"metres", "length"}))
        ->capture_default_str();
    cmd->add_flag("--keep-last", a->keepLast, "write the last weights, not those of the best validation");
    cmd->add_option("--steps", a->steps, "optimiser steps (strand decoder 3000, with --scene too; image network "
                                         "2000, with --scene 400)")->check(CLI::Range(1, 10000000));
    cmd->add_option("--batch", a->batch, "samples per step (image network, default 8) or dense strands per step "
                                         "(strand decoder, default 256)")
        ->check(CLI::Range(1, 1000000));
    cmd->add_option("--patch", a->patch, "HR patch edge in texels (0 = whole images)")->check(CLI::Range(0, 8192));
    cmd->add_option("--lr", a->learningRate, "peak learning rate")->check(CLI::PositiveNumber);
    cmd->add_option("--schedule", a->schedule, "constant, cosine or step")->check(CLI::IsMember({"constant", "cosine", "step"}));
    cmd->add_option("--seed", a->seed, "seed of weights, data order and scene motions");
    cmd->add_option("--validate-every", a->validateEvery, "steps between validations")->check(CLI::Range(0, 10000000));
    cmd->add_option("--loss-csv", a->lossCsv, "loss log (default MODEL.loss.csv)");
    cmd->add_option("--checkpoint", a->checkpoint, "checkpoint folder (default MODEL.ckpt with --resume)");
    cmd->add_flag("--resume", a->resume, "continue from the checkpoint");
    cmd->add_option("--plot", a->plot, "also draw the loss curves (train loss, validation RMS against step) as "
                                       "this PNG");
    cmd->add_option("--plot-also", a->plotAlso, "with --plot: overlay earlier runs' loss logs (MODEL.loss.csv; "
                                                "repeatable); without --data/--scene only redraws them");
    cmd->add_option("--plot-baseline", a->plotBaselineMm, "with --plot: the bilinear validation RMS line, mm "
                                                          "(default: this run's)")->check(CLI::PositiveNumber);
    cmd->add_option("--motions", a->motions, "--scene: training motions (default 16)")->check(CLI::Range(1, 10000));
    cmd->add_option("--motion-range", a->motionRange, "--scene: train and validate on motions up to this range of "
                    "amplitude and speed: in (the procedural training range), edge or beyond (wider, for fast shots)")
        ->check(CLI::IsMember({"in", "edge", "beyond"}))
        ->capture_default_str();
    cmd->add_option("--smoothness", a->smoothness, "--scene: smoothness of the least-squares target field (as "
                                                   "`hairsr dataset --smoothness`)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_option("--val-motions", a->valMotions, "--scene: held-out validation motions")->check(CLI::Range(0, 10000));
    cmd->add_option("--frames", a->frames, "--scene: frames per motion")->check(CLI::Range(2, 100000));
    cmd->add_option("--compare", a->compare, "--scene: also evaluate this model on the held-out motions "
                                             "('default' = the shipped one, 'none' = skip)");
    cmd->add_option("--decoder", a->decoder, "strand (the per-strand decoder: each dense strand's motion from its "
                                             "nearest guides'; the default, except for a .h5 data set) or image (the "
                                             "seed paper's HR image network)")
        ->check(CLI::IsMember({"strand", "image"}));
    cmd->add_option("--neighbours", a->neighbours, "strand decoder: nearest guides per dense strand")
        ->check(CLI::Range(1, 32))
        ->capture_default_str();
    cmd->add_flag("--no-temporal", a->noTemporal, "strand decoder: without the previous frame's guides");
    cmd->add_option("--frames-per-strand", a->framesPerStrand, "strand decoder: frames per strand and step")
        ->check(CLI::Range(1, 10000))
        ->capture_default_str();
    cmd->add_option("--length-power", a->lengthPower, "strand decoder: loss per sample |error| / length^p (0: "
                                                      "metres, as the error tables; 1: units of the strand's length)")
        ->check(CLI::Range(0.0, 2.0))
        ->capture_default_str();
    cmd->add_option("--max-strands", a->maxStrands, "strand decoder, --data: dense strands read per training scene "
                                                    "(0 = all)")
        ->check(CLI::Range(0, 100000000))
        ->capture_default_str();
    cmd->add_option("--max-scenes", a->maxScenes, "strand decoder, --data: training shards read (0 = all)")
        ->check(CLI::Range(0, 100000000));
    cmd->add_option("--guide-substeps", a->guideSubsteps, "--scene: substeps of the guide simulation (0 = the "
                                                          "scene's sim.substeps)")
        ->check(CLI::Range(0, 1000));
    cmd->add_option("--dense-substeps", a->denseSubsteps, "--scene: substeps of the dense reference simulation (0 = "
                                                          "the guides')")
        ->check(CLI::Range(0, 1000));
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g, size, cmd] {
        a->sizeGiven = size->count() > 0;
        if (!a->plotAlso.empty() && a->plot.empty()) throw CLI::ValidationError("--plot-also", "needs --plot");
        for (const std::string& f : a->plotAlso)
            if (!fs::is_regular_file(f)) throw CLI::ValidationError("--plot-also", f + ": no such loss log");
        if (a->data.empty() && a->scene.empty()) {
            if (a->plot.empty() || a->plotAlso.empty())
                throw CLI::ValidationError("train", "give --data or --scene (or --plot with --plot-also to redraw "
                                                    "loss logs)");
            g.run = [a, &g] { return runPlotOnly(*a, g); };
            return;
        }
        if (a->output.empty()) throw CLI::ValidationError("--output", "give the model file to write (-o)");
        a->commandLine = "hairsr train";
        for (const CLI::Option* opt : cmd->get_options()) {
            if (opt->count() == 0 || opt->get_lnames().empty() || opt->get_lnames()[0] == "help") continue;
            a->commandLine += " --" + opt->get_lnames()[0];
            if (opt->get_expected_min() != 0)
                for (const std::string& v : opt->results()) a->commandLine += " " + v;
        }
        g.run = [a, &g] { return a->scene.empty() ? runTrainData(*a, g) : runTrainScene(*a, g); };
    });
}

}  // namespace hairsr::cli
