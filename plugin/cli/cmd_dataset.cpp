// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr dataset --out FILE.h5|DIR --split train|val|bench ...`: SR training data from paired
// simulations of the procedural scene family (core/learn/procedural.h). A .h5 file holds the
// image network's samples (SrDataset); a folder holds one shard per scene for the per-strand
// decoder (core/learn/strand_data.h), written by `--jobs` child processes over the scene indices
// and resumable (a shard that reads back is kept).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "core/base/error.h"
#include "core/learn/dataset_gen.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"
#include "plugin/cli/commands.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct DatasetArgs {
    std::string out, split = "train", range = "in";
    int scenes = 24, frames = 24, lr = 16, hr = 0;
    unsigned dense = 1500, samples = 16;
    uint64_t seed = 1;
    double smoothness = kSrTargetSmoothness;
    int substeps = 4, denseSubsteps = 0, jobs = 1, first = 0, worker = -1;
    bool variety = false, images = false;
    std::vector<std::string> argv;  ///< this command's own arguments, for the child processes
};

DatasetOptions datasetOptions(const DatasetArgs& a) {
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
    o.sizes.substeps = a.substeps;
    o.sizes.variety = a.variety;
    return o;
}

bool isSingleFile(const std::string& out) { return fs::path(out).extension() == ".h5"; }

int runImageFile(const DatasetArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              g.threads > 0 ? size_t(g.threads) : size_t(tbb::info::default_concurrency()));
    DatasetOptions o = datasetOptions(a);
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

/// One process's share of the shards: scene indices first + worker, first + worker + jobs, ...
int runShards(const DatasetArgs& a, const GlobalOptions& g, int worker, int jobs, CliProgress& progress) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              g.threads > 0 ? size_t(g.threads) : size_t(tbb::info::default_concurrency()));
    const DatasetOptions o = datasetOptions(a);
    int done = 0, made = 0;
    const int mine = (a.scenes - worker + jobs - 1) / jobs;
    for (int i = worker; i < a.scenes; i += jobs) {
        checkCancelled(&progress);
        const ShardReport r = writeStrandShard(o, a.first + i, a.out, a.images, &progress);
        char buf[512];
        if (r.skipped)
            std::snprintf(buf, sizeof buf, "scene %d: %s kept (it reads back)", r.index, strandShardName(r.index).c_str());
        else
            std::snprintf(buf, sizeof buf,
                          "scene %d (%s): %zu dense strands, %zu guides; set-up %.1f s, guides %.1f s (%d substeps), "
                          "dense %.1f s (%d substeps), %.1f s in all",
                          r.index, r.name.c_str(), r.denseStrands, r.guides, r.setupSeconds, r.guideSimSeconds,
                          r.substeps, r.denseSimSeconds, r.denseSubsteps, r.seconds);
        progress.info(buf);
        made += r.skipped ? 0 : 1;
        ++done;
    }
    char buf[128];
    std::snprintf(buf, sizeof buf, "worker %d of %d: %d of %d shards made, the others kept", worker, jobs, made, mine);
    if (jobs > 1) progress.info(buf);
    return 0;
}

int runShardFolder(const DatasetArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    std::error_code ec;
    fs::create_directories(a.out, ec);
    if (ec) throw IoError(a.out + ": cannot create the shard folder: " + ec.message());
    const auto t0 = std::chrono::steady_clock::now();
    if (a.worker >= 0) return runShards(a, g, a.worker, a.jobs, progress);
    if (a.jobs <= 1) {
        runShards(a, g, 0, 1, progress);
    } else {
        // Child processes over interleaved scene indices, each with one thread (unless --threads).
        ec.clear();
        const fs::path self = fs::read_symlink("/proc/self/exe", ec);
        if (ec) throw IoError("dataset: cannot read /proc/self/exe to start the workers");
        std::vector<pid_t> children;
        for (int w = 0; w < a.jobs; ++w) {
            std::vector<std::string> args{self.string()};
            args.insert(args.end(), a.argv.begin(), a.argv.end());
            args.push_back("--worker");
            args.push_back(std::to_string(w));
            if (g.threads == 0) {
                args.push_back("--threads");
                args.push_back("1");
            }
            std::vector<char*> cargv;
            for (auto& s : args) cargv.push_back(const_cast<char*>(s.c_str()));
            cargv.push_back(nullptr);
            const pid_t pid = fork();
            if (pid < 0) throw IoError("dataset: cannot start a worker: fork failed");
            if (pid == 0) {
                execv(cargv[0], cargv.data());
                _exit(127);
            }
            children.push_back(pid);
        }
        int failed = 0;
        size_t running = children.size();
        std::vector<bool> doneChild(children.size(), false);
        while (running > 0) {
            for (size_t c = 0; c < children.size(); ++c) {
                if (doneChild[c]) continue;
                int status = 0;
                const pid_t r = waitpid(children[c], &status, WNOHANG);
                if (r == children[c]) {
                    doneChild[c] = true;
                    --running;
                    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failed;
                }
            }
            if (progress.cancelled())
                for (size_t c = 0; c < children.size(); ++c)
                    if (!doneChild[c]) kill(children[c], SIGTERM);
            if (running > 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
        checkCancelled(&progress);
        if (failed > 0) throw Error("dataset: " + std::to_string(failed) + " of " + std::to_string(a.jobs) +
                                    " workers failed (their errors are above); run again to resume");
    }
    // Every shard must be there now.
    int missing = 0;
    for (int i = 0; i < a.scenes; ++i)
        if (!fs::exists(fs::path(a.out) / strandShardName(a.first + i))) ++missing;
    if (missing > 0) throw Error("dataset: " + std::to_string(missing) + " shards are missing in " + a.out);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s: %d shards (scenes %d-%d) in %.0f s, %d process%s", a.out.c_str(), a.scenes,
                  a.first, a.first + a.scenes - 1, s, a.jobs, a.jobs == 1 ? "" : "es");
    progress.info(buf);
    progress.finish(true, a.out);
    return 0;
}

}  // namespace

void registerDataset(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("dataset", "SR training data from paired simulations of procedural scenes");
    auto a = std::make_shared<DatasetArgs>();
    cmd->add_option("--out,-o", a->out, "output: FILE.h5 (the image network's samples) or a folder of per-scene "
                                        "shards (the per-strand decoder's data; resumable)")
        ->required();
    cmd->add_option("--split", a->split, "train, val or bench (disjoint grooms and motions)")
        ->check(CLI::IsMember({"train", "val", "bench"}));
    cmd->add_option("--range", a->range, "bench motions: in, edge, beyond or novel")
        ->check(CLI::IsMember({"in", "edge", "beyond", "novel"}));
    cmd->add_option("--scenes", a->scenes, "scenes (grooms x motions)")->check(CLI::Range(1, 100000));
    cmd->add_option("--first", a->first, "folder output: index of the first scene (shard-NNNNN.h5)")->check(CLI::Range(0, 10000000));
    cmd->add_option("--frames", a->frames, "frames per scene (24 fps)")->check(CLI::Range(2, 100000));
    cmd->add_option("--seed", a->seed, "seed of the scene family");
    cmd->add_option("--substeps", a->substeps, "simulator substeps of the dense reference (unless --dense-substeps) and "
                                               "of the scenes' sim settings; 16 converges (docs/simulator.md). The guides "
                                               "run at the converged count a bake picks (guides.substeps auto), printed per scene")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    cmd->add_option("--dense-substeps", a->denseSubsteps, "substeps of the dense reference simulation (0 = the "
                                                         "guides')")
        ->check(CLI::Range(0, 1000));
    cmd->add_flag("--variety", a->variety, "vary the dense count (x0.5-2), the guide ratio (0.05-0.2), hair-hair "
                                           "interaction (30%) and a shoulders collider (50%) per scene");
    cmd->add_flag("--images", a->images, "folder output: also the image network's samples of every scene "
                                         "(shard-NNNNN.img.h5)");
    cmd->add_option("--jobs", a->jobs, "folder output: worker processes (each with one thread unless --threads)")
        ->check(CLI::Range(1, 256));
    cmd->add_option("--worker", a->worker, "(internal) this process is worker N of --jobs")->group("");
    cmd->add_option("--smoothness", a->smoothness, "smoothness of the least-squares target field (relative "
                                                   "weight; larger = smoother, closer to bilinear)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    cmd->add_option("--dense", a->dense, "dense strands per groom")->check(CLI::Range(16u, 2000000u));
    cmd->add_option("--samples", a->samples, "points per strand")->check(CLI::Range(4u, 128u));
    cmd->add_option("--lr", a->lr, "LR grid, texels per side")->check(CLI::Range(2, 1024));
    cmd->add_option("--hr", a->hr, "HR grid, texels per side (default 2 x lr)");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g, cmd] {
        // The arguments as given (without --worker/--threads, which each child gets anew).
        a->argv = {"dataset"};
        for (const CLI::Option* opt : cmd->get_options()) {
            const std::string name = opt->get_name(false, true);
            if (opt->count() == 0 || name == "--worker" || name == "--threads" || name == "--help" || name.empty()) continue;
            const std::string flag = opt->get_lnames().empty() ? "-" + opt->get_snames()[0] : "--" + opt->get_lnames()[0];
            if (opt->get_expected_min() == 0) {
                a->argv.push_back(flag);
                continue;
            }
            for (const std::string& v : opt->results()) {
                a->argv.push_back(flag);
                a->argv.push_back(v);
            }
        }
        if (isSingleFile(a->out) && (a->jobs > 1 || a->images || a->first > 0))
            throw CLI::ValidationError("--out", "--jobs, --images and --first need a folder output");
        g.run = [a, &g] { return isSingleFile(a->out) ? runImageFile(*a, g) : runShardFolder(*a, g); };
    });
}

}  // namespace hairsr::cli
