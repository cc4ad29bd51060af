// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr bench`: every method against the full simulation on held-out scenes (bench_run.h).
// The Markdown table goes to stdout (and --markdown FILE), the records to --json FILE, the
// speed/accuracy plot to --plot FILE.png (its CSV beside it, FILE.csv; the picture drawn by
// scripts/plot_bench.py when matplotlib is installed); progress to stderr.
#include <cstdio>
#include <memory>
#include <sstream>

#include "core/base/atomic_file.h"
#include "core/base/error.h"
#include "bench/suite/bench_run.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct BenchArgs {
    BenchOptions opt;
    std::string sizes, methods, models, substeps;
    std::string json, markdown, plot, work, bake;
    bool quick = false;
};

template <class T>
std::vector<T> parseList(const std::string& s, const char* option) {
    std::vector<T> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) {
        if (item.empty()) continue;
        if constexpr (std::is_same_v<T, std::string>) {
            out.push_back(item);
        } else {
            size_t used = 0;
            long long v = -1;
            try {
                v = std::stoll(item, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used != item.size() || v < 0)
                throw CLI::ValidationError(option, "'" + item + "' is not a non-negative integer");
            out.push_back(T(v));
        }
    }
    if (out.empty()) throw CLI::ValidationError(option, "needs at least one value");
    return out;
}

void writeText(const fs::path& path, const std::string& text) {
    AtomicFile f(path);
    FILE* fp = std::fopen(f.tempPath().c_str(), "wb");
    if (!fp) throw IoError(path.string() + ": cannot write");
    const bool ok = std::fwrite(text.data(), 1, text.size(), fp) == text.size();
    if (std::fclose(fp) != 0 || !ok) throw IoError(path.string() + ": write failed");
    f.commit();
}

// Applies --quick and the list options and validates (CLI::ValidationError: exit 2).
void prepareOptions(BenchArgs& a, const GlobalOptions& g, const std::string& commandLine, bool framesGiven) {
    BenchOptions& o = a.opt;
    if (a.quick) {
        // A reduced set that runs in CI time: one scene, 4k strands, 8 frames, the baselines,
        // field and sr, substeps 4 to 16 (and 32) in the ground-truth search.
        o.sizes = {4000};
        if (!framesGiven) o.frames = 8;
        o.scenes = 1;
        o.methods = {Method::Sim, Method::Interp, Method::InterpFtl, Method::Follow, Method::Paper, Method::Field, Method::Sr};
        o.substepCandidates = {4, 8, 16};
    }
    if (!a.sizes.empty()) o.sizes = parseList<uint32_t>(a.sizes, "--sizes");
    if (!a.methods.empty()) {
        o.methods.clear();
        for (const std::string& name : parseList<std::string>(a.methods, "--methods")) {
            try {
                o.methods.push_back(parseEnum(kMethodNames, name, "--methods"));
            } catch (const ValueError& e) {
                throw CLI::ValidationError(e.what());
            }
        }
    }
    if (!a.substeps.empty()) o.substepCandidates = parseList<int>(a.substeps, "--substeps");
    if (!a.models.empty())
        for (auto& item : parseList<std::string>(a.models, "--models")) {
            const auto eq = item.find('=');
            if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
                throw CLI::ValidationError("--models", "'" + item + "' is not VARIANT=FILE");
            o.models.emplace_back(item.substr(0, eq), fs::path(item.substr(eq + 1)));
        }
    o.work = a.work;
    o.bakeExe = a.bake;
    o.threads = g.threads;
    o.command = commandLine;
    try {
        o.validate();
    } catch (const ValueError& e) {
        throw CLI::ValidationError(e.what());
    }
}

int runBenchCommand(BenchArgs& a, const GlobalOptions& g) {
    const BenchOptions& o = a.opt;
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    BenchReport rep = runBench(o, progress);
    const std::string md = benchMarkdown(rep);
    std::fwrite(md.data(), 1, md.size(), stdout);
    std::fflush(stdout);
    if (!a.json.empty()) writeText(a.json, benchJson(rep));
    if (!a.markdown.empty()) writeText(a.markdown, md);
    if (!a.plot.empty()) {
        const BenchPlot plot = writeBenchPlot(rep, a.plot);
        if (plot.run.drawn)
            progress.info("bench: wrote " + a.plot + " and its records " + plot.csv.string());
        else
            progress.warn("bench: wrote " + plot.csv.string() + " but not " + a.plot + ": " + plot.run.reason +
                          "; then draw it with: " + plot.run.command);
    }
    progress.info("bench: " + std::to_string(rep.results.size()) + " records, " + std::to_string(rep.skipped.size()) +
                  " skipped, in " + std::to_string(int(rep.totalS)) + " s");
    progress.finish(true, a.json);
    return 0;
}

}  // namespace

void registerBench(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("bench", "Benchmark every method against the full simulation on held-out scenes");
    auto a = std::make_shared<BenchArgs>();
    cmd->add_flag("--quick", a->quick, "a reduced set that runs in CI time (one scene, 4000 strands, 8 frames)");
    cmd->add_option("--sizes", a->sizes, "dense strand counts, comma-separated (default 4000,16000,100000)");
    cmd->add_option("--frames", a->opt.frames, "frames per scene (>= 3; default 24)");
    cmd->add_option("--scenes", a->opt.scenes, "held-out scenes (default 1)");
    cmd->add_option("--samples", a->opt.samples, "points per strand (default 32)");
    cmd->add_option("--guides", a->opt.guides, "guides chosen from each dense groom (default 256)");
    cmd->add_option("--lr-size", a->opt.lrSize, "LR grid texels per side (default 16)");
    cmd->add_option("--hr-size", a->opt.hrSize, "HR grid texels per side (default 32)");
    cmd->add_option("--methods", a->methods,
                    "comma-separated: sim, interp, interp-ftl, follow, paper, paper-tri, delaunay, field, sr (default all)");
    cmd->add_option("--models", a->models, "SR models as VARIANT=FILE,... (default: the shipped default, models/small, models/large)");
    cmd->add_option("--substeps", a->substeps, "ground-truth substep candidates, increasing (default 2,4,8,16,32)");
    cmd->add_option("--json", a->json, "write the records as JSON");
    cmd->add_option("--markdown", a->markdown, "write the Markdown table to a file too");
    cmd->add_option("--plot", a->plot, "write the speed/accuracy plot (PNG; its records as CSV beside it)");
    cmd->add_option("--work", a->work, "work folder for scenes and caches (default: a temporary folder, removed)");
    cmd->add_flag("--keep", a->opt.keep, "keep the work folder, scenes, caches and logs");
    cmd->add_option("--bake", a->bake, "the hairsr-bake executable (default: beside this one)");
    cmd->add_flag("!--no-write-only", a->opt.writeOnly, "do not time just writing the frames");
    cmd->add_flag("--cached-writes", a->opt.cachedWrites,
                  "every bake and the write-only baseline write through the page cache (hairsr-bake --cached-writes)");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g, cmd] {
        std::string line = "hairsr bench";
        for (auto& r : cmd->get_options())
            if (r->count() > 0 && !r->get_lnames().empty() && r->get_lnames()[0] != "help") {
                line += " --" + r->get_lnames()[0];
                if (r->get_expected_min() > 0 && !r->results().empty()) line += " " + r->results()[0];
            }
        prepareOptions(*a, g, line, cmd->count("--frames") > 0);
        g.run = [a, &g] { return runBenchCommand(*a, g); };
    });
}

}  // namespace hairsr::cli
