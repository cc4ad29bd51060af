// SPDX-License-Identifier: GPL-3.0-or-later
// Development driver of core/learn: `dataset` / `train` (the same code as `hairsr dataset` /
// `hairsr train`, usable while the hairsr binary does not link) and
// `eval SCENES DENSE MODEL...` (the table of docs/model.md; a model given as noguide:FILE runs
// without the exact guide values at guide texels, atroot:FILE with GuideValues::AtRoot).
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/base/error.h"
#include "core/learn/evaluate.h"
#include "core/sr/sr_model.h"
#include "plugin/cli/commands.h"

using namespace hairsr;

static int runEval(int scenes, int dense, const std::vector<std::string>& models) {
    ProceduralOptions o;
    o.denseStrands = uint32_t(dense);
    std::printf("| motions | method | mean mm | p95 mm | mean %% len | p95 %% len | ms/frame |\n|---|---|---|---|---|---|---|\n");
    for (MotionRange r : {MotionRange::InRange, MotionRange::Edge, MotionRange::Beyond, MotionRange::Novel}) {
        std::vector<PositionErrorAccumulator> acc;
        std::vector<std::string> labels;
        std::map<std::string, std::vector<double>> ms;
        for (int i = 0; i < scenes; ++i) {
            PreparedScene p = prepareProceduralScene(sampleSceneSpec(DataSplit::Bench, r, i, 1, o));
            PairedFrames f = simulatePaired(p.scene.desc, p.groom, &p.colliders);
            std::vector<EvalMethod> m;
            for (std::string file : models) {
                // "noguide:FILE": the same model without the exact guide values at guide texels;
                // "atroot:FILE": with them solved to be exact at the guide roots.
                GuideValues gv = GuideValues::Texel;
                std::string tag;
                if (file.rfind("noguide:", 0) == 0) gv = GuideValues::Off, tag = " (no guide values)", file = file.substr(8);
                else if (file.rfind("atroot:", 0) == 0) gv = GuideValues::AtRoot, tag = " (guide values at roots)", file = file.substr(7);
                auto model = std::make_shared<SrModel>(SrModel::load(file));
                model->setThreads(1);
                m.push_back({"sr " + std::filesystem::path(file).stem().string() + tag, "sr",
                             makeSrStage(model, *p.groom.upres, 1, gv)});
            }
            for (const char* n : {"field", "paper", "interp", "interp-ftl"}) m.push_back({n, n, {}});
            if (acc.empty()) acc = makeAccumulators(p.groom, m.size());
            else {  // strand counts match (same --dense); new accumulators keep the old samples via merge
            }
            std::vector<PositionErrorAccumulator> local = makeAccumulators(p.groom, m.size());
            std::vector<MethodResult> res = evaluateMethods(p.scene.desc, p.groom, &p.colliders, f, m, &local);
            for (size_t k = 0; k < m.size(); ++k) ms[res[k].label].push_back(res[k].msPerFrame);
            if (labels.empty()) for (auto& x : res) labels.push_back(x.label);
            // Average the per-scene figures (scenes weigh alike).
            static std::map<std::string, PositionError> sum;
            if (i == 0) sum.clear();
            for (auto& x : res) {
                PositionError& s = sum[x.label];
                s.mean += x.error.mean / scenes; s.p95 += x.error.p95 / scenes;
                s.meanPercent += x.error.meanPercent / scenes; s.p95Percent += x.error.p95Percent / scenes;
            }
            if (i == scenes - 1)
                for (auto& l : labels) {
                    const PositionError& s = sum[l];
                    double t = 0; for (double v : ms[l]) t += v / ms[l].size();
                    std::printf("| %s | %s | %.2f | %.2f | %.2f | %.2f | %.1f |\n", motionRangeName(r), l.c_str(), s.mean * 1e3,
                                s.p95 * 1e3, s.meanPercent, s.p95Percent, t);
                }
            std::fflush(stdout);
        }
    }
    return 0;
}

int main(int argc, char** argv) {
    using namespace hairsr::cli;
    if (argc > 1 && std::string(argv[1]) == "eval") {
        std::vector<std::string> models;
        for (int i = 4; i < argc; ++i) models.push_back(argv[i]);
        return runEval(std::atoi(argv[2]), std::atoi(argv[3]), models);
    }
    CLI::App app{"learn driver"};
    app.require_subcommand(1);
    GlobalOptions g;
    registerDataset(app, g);
    registerTrain(app, g);
    try { app.parse(argc, argv); } catch (const CLI::ParseError& e) { return app.exit(e); }
    try { return g.run ? g.run() : 2; } catch (const std::exception& e) { std::fprintf(stderr, "error: %s\n", e.what()); return 1; }
}
