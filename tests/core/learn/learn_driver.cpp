// SPDX-License-Identifier: GPL-3.0-or-later
// Development driver of core/learn: `dataset` / `train` (the same code as `hairsr dataset` /
// `hairsr train`, usable while the hairsr binary does not link) and
// `eval SCENES DENSE MODEL...` (the table of docs/model.md; a model given as noguide:FILE runs
// without the exact guide values at guide texels, atroot:FILE with GuideValues::AtRoot;
// reference:N simulates the dense reference at N substeps, guides:N the scene at N),
// `diag SCENE MODEL [MOTIONS FRAMES SEED]` (where a model's field error goes on a scene's
// held-out motions), `groom SCENE COUNT FRAMES MODEL...` (groom-trained models under the benchmark
// motion ranges), `modes SCENES DENSE` (the field modes' perfect and bilinear fields on
// the benchmark scenes), `smooth SCENES DENSE` (the training target at several smoothness
// weights), `sensitivity SCENE EPS MOTIONS` (how much of the dense simulation is
// predictable at all) and `velocity IN.h5 OUT.h5 FRAMES` (a data set with the LR field's
// frame-to-frame change as extra static channels).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>

#include "core/base/error.h"
#include "core/learn/evaluate.h"
#include "core/learn/sr_target.h"
#include "core/sr/sr_stage.h"
#include "core/pipeline/dense_frames.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/run_context.h"
#include "core/pipeline/simulate.h"
#include "core/learn/sr_dataset.h"
#include "core/sr/sr_model.h"
#include "plugin/cli/commands.h"

using namespace hairsr;

static int runEval(int scenes, int dense, const std::vector<std::string>& models, int referenceSubsteps,
                   int guideSubsteps) {
    ProceduralOptions o;
    o.denseStrands = uint32_t(dense);
    std::printf("| motions | method | mean mm | p95 mm | mean %% len | p95 %% len | ms/frame |\n|---|---|---|---|---|---|---|\n");
    for (MotionRange r : {MotionRange::InRange, MotionRange::Edge, MotionRange::Beyond, MotionRange::Novel}) {
        std::vector<PositionErrorAccumulator> acc;
        std::vector<std::string> labels;
        std::map<std::string, std::vector<double>> ms;
        for (int i = 0; i < scenes; ++i) {
            PreparedScene p = prepareProceduralScene(sampleSceneSpec(DataSplit::Bench, r, i, 1, o));
            if (guideSubsteps > 0) p.scene.desc.sim.substeps = guideSubsteps;
            PairedFrames f = simulatePaired(p.scene.desc, p.groom, &p.colliders, nullptr, referenceSubsteps);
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
                m.push_back({"sr " + std::filesystem::path(file).stem().string() + tag, Method::Sr,
                             makeSrStage(model, *p.groom.upres, 1, gv)});
            }
            for (Method k : {Method::Field, Method::Paper, Method::Interp, Method::InterpFtl}) m.push_back({methodName(k), k, {}});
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


/// A scene file opened as the CLI opens it (colliders, groom, Upres), one thread, quiet.
static std::unique_ptr<cli::RunContext> openDevScene(const std::string& sceneFile) {
    cli::GlobalOptions g;
    g.threads = 1;
    g.quiet = true;
    cli::CliProgress progress(cli::parseProgressMode("none"), true);
    return cli::openScene(sceneFile, g, progress, true, true, true);
}

/// `diag SCENE MODEL [MOTIONS FRAMES SEED]`: where the SR field's error goes on a scene's
/// held-out motions: field RMS against the least-squares target, and position error of the
/// target ("oracle"), the network and bilinear, before and after the post-process.
static int runDiag(const std::string& sceneFile, const std::string& modelFile, int motions, int frames, int seed) {
    auto ctx = openDevScene(sceneFile);
    const Upres& up = *ctx->groom->upres;
    auto model = std::make_shared<SrModel>(SrModel::load(modelFile));
    model->setThreads(1);
    SuperResolve net = makeSrStage(model, up, 1, GuideValues::Texel);
    SuperResolve netOff = makeSrStage(model, up, 1, GuideValues::Off);
    const SrTargetBuilder tb(up);
    const SrStaticFeatures feat = srStaticFeatures(up);
    const size_t T = feat.support.size();
    const char* names[] = {"oracle", "net", "net-off", "field"};
    const int K = 4;
    std::vector<PositionErrorAccumulator> raw = makeAccumulators(*ctx->groom, K), post = makeAccumulators(*ctx->groom, K);
    double se[K] = {0}, n = 0;
    const GeometryImage* current = nullptr;
    int64_t angles[6] = {0};  // guide rotation angles in 30-degree bins (rotation mode)
    SuperResolve passThrough([&](const GeometryImage&, const Upres&, const SrGuideFrame*) { return *current; });
    for (const SceneDesc& sc : sceneWithMotions(ctx->scene(), DataSplit::Val, MotionRange::InRange, motions, frames, uint64_t(seed))) {
        PairedFrames f = simulatePaired(sc, *ctx->groom, &ctx->colliders);
        DenseFrames dense(sc, *ctx->groom, &ctx->colliders, Method::Sr, passThrough);
        for (size_t i = 1; i < f.frames(); ++i) {
            const RigidTransform head = sc.headMotion.at(f.firstFrame + int(i));
            const GeometryImage lr = up.lrDeformation(f.guides[i], head);
            if (up.options().fieldMode == GiMode::Rotation) {
                const std::vector<float> g = encodeField(GiMode::Rotation, up.guides(), f.guides[i], head);
                for (size_t k = 0; k + 2 < g.size(); k += 3) {
                    const double a = std::sqrt(double(g[k]) * g[k] + double(g[k + 1]) * g[k + 1] + double(g[k + 2]) * g[k + 2]);
                    angles[std::min(5, int(a / (M_PI / 6)))]++;
                }
            }
            SrGuideFrame gf;
            gf.positions = &f.guides[i];
            gf.head = head;
            GeometryImage img[K] = {hrFieldImage(up, tb.target(f.dense[i], head)), net(lr, up, gf), netOff(lr, up, gf),
                                    up.upsample(lr)};
            for (int k = 0; k < K; ++k) {
                for (size_t c = 0; c < size_t(img[0].channels); ++c)
                    for (size_t t = 0; t < T; ++t)
                        if (feat.support[t]) {
                            const double d = img[k].data[c * T + t] - img[0].data[c * T + t];
                            se[k] += d * d;
                            if (k == 0) n += 1;
                        }
                raw[size_t(k)].add(up.fromField(img[k], f.guides[i], head), f.dense[i]);
                current = &img[k];
                post[size_t(k)].add(dense.make(f.firstFrame + int(i), f.guides[i], nullptr, nullptr), f.dense[i]);
            }
        }
    }
    if (up.options().fieldMode == GiMode::Rotation)
        std::printf("guide rotation angles (samples) 0-30: %lld, 30-60: %lld, 60-90: %lld, 90-120: %lld, 120-150: %lld, "
                    "150-180 degrees: %lld\n", (long long)angles[0], (long long)angles[1], (long long)angles[2],
                    (long long)angles[3], (long long)angles[4], (long long)angles[5]);
    const double mm = ctx->scene().metresPerUnit * 1e3;
    std::printf("| field | RMS vs target (mm or mrad, x1000 of the field unit) | raw mean mm | raw p95 | post mean mm | post p95 |\n|---|---|---|---|---|---|\n");
    for (int k = 0; k < K; ++k) {
        const PositionError r = raw[size_t(k)].result(), p = post[size_t(k)].result();
        std::printf("| %s | %.3f | %.3f | %.3f | %.3f | %.3f |\n", names[k], std::sqrt(se[k] / n) * mm, r.mean * mm,
                    r.p95 * mm, p.mean * mm, p.p95 * mm);
    }
    return 0;
}

/// `modes SCENES DENSE`: on the benchmark scenes, the perfect (least-squares) field and the
/// bilinear field in each field mode, after the post-process, next to interp-ftl: what each
/// representation can reach and where the network starts.
static int runModes(int scenes, int denseCount) {
    ProceduralOptions o;
    o.denseStrands = uint32_t(denseCount);
    std::printf("| motions | scene | disp perfect | disp field | rot perfect | rot field | interp-ftl |\n|---|---|---|---|---|---|---|\n");
    for (MotionRange r : {MotionRange::InRange, MotionRange::Edge, MotionRange::Beyond, MotionRange::Novel}) {
        double sum[5] = {0};
        for (int i = 0; i < scenes; ++i) {
            const ProceduralSceneSpec spec = sampleSceneSpec(DataSplit::Bench, r, i, 1, o);
            std::fprintf(stderr, "%s: length %.3f jitter %.2f bend %.2f curl %.3f turns %.1f wind %.1f\n", spec.name.c_str(),
                         spec.groom.length, spec.groom.lengthJitter, spec.groom.bend, spec.groom.curl,
                         spec.groom.curlTurns, length(spec.wind));
            PreparedScene p = prepareProceduralScene(spec);
            PairedFrames f = simulatePaired(p.scene.desc, p.groom, &p.colliders);
            const Upres& disp = *p.groom.upres;
            UpresOptions ropt = disp.options();
            ropt.fieldMode = GiMode::Rotation;
            const Upres rot(p.groom.scalp, p.groom.guides, p.groom.dense, ropt);
            const GeometryImage* current = nullptr;
            SuperResolve pass([&](const GeometryImage&, const Upres&, const SrGuideFrame*) { return *current; });
            DenseFrames post(p.scene.desc, p.groom, &p.colliders, Method::Sr, pass);
            DenseFrames ftl(p.scene.desc, p.groom, &p.colliders, Method::InterpFtl);
            std::vector<PositionErrorAccumulator> acc = makeAccumulators(p.groom, 5);
            const SrTargetBuilder tbd(disp), tbr(rot);
            for (size_t k = 1; k < f.frames(); ++k) {
                const int frame = f.firstFrame + int(k);
                const RigidTransform& h = f.heads[k];
                const Upres* ups[2] = {&disp, &rot};
                const SrTargetBuilder* tbs[2] = {&tbd, &tbr};
                for (int m = 0; m < 2; ++m) {
                    const Upres& up = *ups[m];
                    GeometryImage t = hrFieldImage(up, tbs[m]->target(f.dense[k], h));
                    acc[size_t(2 * m)].add(post.postProcessed(frame, up.fromField(t, f.guides[k], h)), f.dense[k]);
                    acc[size_t(2 * m + 1)].add(post.postProcessed(frame, up.apply(Method::Field, f.guides[k], h)),
                                               f.dense[k]);
                }
                acc[4].add(ftl.make(frame, f.guides[k]), f.dense[k]);
            }
            std::printf("| %s | %d |", motionRangeName(r), i);
            for (int m = 0; m < 5; ++m) {
                const double e = acc[size_t(m)].result().mean * 1e3;
                sum[m] += e / scenes;
                std::printf(" %.2f |", e);
            }
            std::printf("\n");
            std::fflush(stdout);
        }
        std::printf("| %s | mean | %.2f | %.2f | %.2f | %.2f | %.2f |\n", motionRangeName(r), sum[0], sum[1], sum[2], sum[3], sum[4]);
    }
    return 0;
}

/// `groom SCENE COUNT FRAMES MODEL...`: a groom-trained model on its groom under the benchmark
/// motions (in range, edge, beyond, novel; COUNT motions x FRAMES frames each, disjoint from the
/// training motions), next to the other models (each on the groom in its own field mode), the
/// field in both modes, paper, interp and interp-ftl.
static int runGroom(const std::string& sceneFile, int count, int frames, const std::vector<std::string>& models) {
    auto ctx = openDevScene(sceneFile);
    const GroomSetup& groom = *ctx->groom;
    const Upres& up = *groom.upres;
    const GiMode own = up.options().fieldMode, otherMode = own == GiMode::Rotation ? GiMode::Deformation : GiMode::Rotation;
    UpresOptions oo = up.options();
    oo.fieldMode = otherMode;
    auto other = std::make_shared<const Upres>(groom.scalp, groom.guides, groom.dense, oo);
    std::vector<EvalMethod> m;
    for (const std::string& file : models) {
        auto model = std::make_shared<SrModel>(SrModel::load(file));
        model->setThreads(1);
        const bool o = model->config().field == giModeName(otherMode);
        m.push_back({"sr " + std::filesystem::path(file).stem().string() + " (" + model->config().field + ")", Method::Sr,
                     makeSrStage(model, o ? *other : up, 1), o ? other : nullptr});
    }
    m.push_back({std::string("field (") + giModeName(own) + ")", Method::Field, {}, nullptr});
    m.push_back({std::string("field (") + giModeName(otherMode) + ")", Method::Field, {}, other});
    for (const char* n : {"paper", "interp", "interp-ftl"}) m.push_back({n, parseMethod(n), {}, nullptr});
    const double mm = ctx->scene().metresPerUnit * 1e3;
    std::printf("| motions | method | mean mm | p95 mm | mean %% len | p95 %% len | ms/frame |\n|---|---|---|---|---|---|---|\n");
    for (MotionRange r : {MotionRange::InRange, MotionRange::Edge, MotionRange::Beyond, MotionRange::Novel}) {
        std::vector<PositionErrorAccumulator> acc = makeAccumulators(groom, m.size());
        std::vector<double> ms(m.size(), 0.0);
        std::vector<MethodResult> res;
        const std::vector<SceneDesc> scenes = sceneWithMotions(ctx->scene(), DataSplit::Bench, r, count, frames, 1);
        for (const SceneDesc& sc : scenes) {
            PairedFrames f = simulatePaired(sc, groom, &ctx->colliders);
            res = evaluateMethods(sc, groom, &ctx->colliders, f, m, &acc);
            for (size_t k = 0; k < res.size(); ++k) ms[k] += res[k].msPerFrame / double(scenes.size());
        }
        for (size_t k = 0; k < res.size(); ++k)
            std::printf("| %s | %s | %.2f | %.2f | %.2f | %.2f | %.1f |\n", motionRangeName(r), res[k].label.c_str(),
                        res[k].error.mean * mm, res[k].error.p95 * mm, res[k].error.meanPercent, res[k].error.p95Percent,
                        ms[k]);
        std::fflush(stdout);
    }
    return 0;
}

/// `velocity IN.h5 OUT.h5 FRAMES`: a copy of a `hairsr dataset` file whose samples carry, as
/// extra static channels, the bilinearly upsampled change of the LR field since the previous
/// frame (0 on each scene's first frame; samples are stored scene by scene, FRAMES each): a
/// quick test of what temporal input would buy, without changing the network.
static int runVelocityData(const std::string& in, const std::string& out, int frames) {
    SrDataset d = SrDataset::load(in), o;
    o.setField(d.field());
    for (size_t i = 0; i < d.size(); ++i) {
        SrSample s = d.get(i);
        std::vector<float> v(s.lr.size(), 0.0f);
        if (i % size_t(frames) != 0)
            for (size_t k = 0; k < v.size(); ++k) v[k] = s.lr[k] - d.get(i - 1).lr[k];
        std::vector<float> up = upsampleBilinear(v, s.channels, s.h, s.w, s.factor);
        s.stat.insert(s.stat.end(), up.begin(), up.end());
        s.staticChannels += s.channels;
        o.append(std::move(s));
    }
    o.save(out);
    return 0;
}

/// `sensitivity SCENE EPS MOTIONS`: how far the dense simulation drifts when every non-root
/// point of the rest groom moves by Gaussian noise of EPS metres per axis: the part of a dense
/// strand's motion that no input could predict (MOTIONS held-out in-range motions x 24 frames).
static int runSensitivity(const std::string& sceneFile, double eps, int motions) {
    auto ctx = openDevScene(sceneFile);
    const double mm = ctx->scene().metresPerUnit * 1e3;
    StrandSet pert = ctx->groom->dense;
    std::mt19937 rng(7);
    std::normal_distribution<float> nd(0.0f, float(eps / ctx->scene().metresPerUnit));
    for (size_t s = 0; s < pert.strandCount(); ++s)
        for (uint32_t p = pert.offsets[s] + 1; p < pert.offsets[s + 1]; ++p) pert.positions[p] += Vec3f(nd(rng), nd(rng), nd(rng));
    for (const SceneDesc& sc : sceneWithMotions(ctx->scene(), DataSplit::Val, MotionRange::InRange, motions, 24, 1)) {
        std::vector<std::vector<Vec3f>> a, b;
        runSimulation(sc, ctx->groom->dense, &ctx->colliders, sc.frameStart, sc.frameEnd,
                      [&](int, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) { a.push_back(p); });
        runSimulation(sc, pert, &ctx->colliders, sc.frameStart, sc.frameEnd,
                      [&](int, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) { b.push_back(p); });
        for (size_t f = 0; f < a.size(); f += 4) {
            double sum = 0, mx = 0;
            for (size_t k = 0; k < a[f].size(); ++k) {
                const double d = double(distance(a[f][k], b[f][k]));
                sum += d;
                mx = std::max(mx, d);
            }
            std::printf("frame %zu: mean %.4f mm, max %.3f mm\n", f, sum / a[f].size() * mm, mx * mm);
        }
    }
    return 0;
}

/// `smooth SCENES DENSE`: the least-squares target at several smoothness weights on the in-range
/// benchmark scenes: its position error after the post-process, and how far it is from the
/// bilinear field (RMS over the supported texels, mm), i.e. how much a network must add.
static int runSmooth(int scenes, int denseCount) {
    ProceduralOptions o;
    o.denseStrands = uint32_t(denseCount);
    const double lambdas[] = {1e-3, 1e-2, 1e-1, 1.0, 10.0};
    constexpr int L = 5;
    double sumErr[L + 1] = {0}, sumRes[L] = {0};
    for (int i = 0; i < scenes; ++i) {
        PreparedScene p = prepareProceduralScene(sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, i, 1, o));
        PairedFrames f = simulatePaired(p.scene.desc, p.groom, &p.colliders);
        const Upres& up = *p.groom.upres;
        const SrStaticFeatures feat = srStaticFeatures(up);
        const size_t T = feat.support.size();
        const GeometryImage* current = nullptr;
        SuperResolve pass([&](const GeometryImage&, const Upres&, const SrGuideFrame*) { return *current; });
        DenseFrames post(p.scene.desc, p.groom, &p.colliders, Method::Sr, pass);
        std::vector<PositionErrorAccumulator> acc = makeAccumulators(p.groom, L + 1);
        std::vector<std::unique_ptr<SrTargetBuilder>> tb;
        for (double l : lambdas) tb.push_back(std::make_unique<SrTargetBuilder>(up, l));
        double se[L] = {0}, n = 0;
        for (size_t k = 1; k < f.frames(); ++k) {
            const int frame = f.firstFrame + int(k);
            const RigidTransform& h = f.heads[k];
            const GeometryImage bil = up.upsample(up.lrDeformation(f.guides[k], h));
            for (int m = 0; m < L; ++m) {
                GeometryImage t = hrFieldImage(up, tb[size_t(m)]->target(f.dense[k], h));
                acc[size_t(m)].add(post.postProcessed(frame, up.fromField(t, f.guides[k], h)), f.dense[k]);
                for (size_t c = 0; c < size_t(t.channels); ++c)
                    for (size_t x = 0; x < T; ++x)
                        if (feat.support[x]) {
                            const double d = t.data[c * T + x] - bil.data[c * T + x];
                            se[m] += d * d;
                            if (m == 0) n += 1;
                        }
            }
            acc[L].add(post.postProcessed(frame, up.fromField(bil, f.guides[k], h)), f.dense[k]);
        }
        std::printf("scene %d:", i);
        for (int m = 0; m <= L; ++m) {
            const double e = acc[size_t(m)].result().mean * 1e3;
            sumErr[m] += e / scenes;
            std::printf(" %.2f", e);
            if (m < L) {
                sumRes[m] += std::sqrt(se[m] / n) * 1e3 / scenes;
                std::printf(" (res %.2f)", std::sqrt(se[m] / n) * 1e3);
            }
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    std::printf("| smoothness | perfect field after post-process, mean mm | RMS target - bilinear, mm |\n|---|---|---|\n");
    for (int m = 0; m < L; ++m) std::printf("| %g | %.2f | %.2f |\n", lambdas[m], sumErr[m], sumRes[m]);
    std::printf("| bilinear | %.2f | 0 |\n", sumErr[L]);
    return 0;
}

int main(int argc, char** argv) {
    using namespace hairsr::cli;
    if (argc > 3 && std::string(argv[1]) == "smooth") return runSmooth(std::atoi(argv[2]), std::atoi(argv[3]));
    if (argc > 4 && std::string(argv[1]) == "sensitivity")
        return runSensitivity(argv[2], std::atof(argv[3]), std::atoi(argv[4]));
    if (argc > 4 && std::string(argv[1]) == "velocity") return runVelocityData(argv[2], argv[3], std::atoi(argv[4]));
    if (argc > 3 && std::string(argv[1]) == "eval") {
        // "reference:N" among the models: the dense reference simulated at N substeps;
        // "guides:N": the scene (guides, and the reference unless reference:N) at N substeps.
        std::vector<std::string> models;
        int referenceSubsteps = 0, guideSubsteps = 0;
        for (int i = 4; i < argc; ++i) {
            const std::string m = argv[i];
            if (m.rfind("reference:", 0) == 0) referenceSubsteps = std::atoi(m.c_str() + 10);
            else if (m.rfind("guides:", 0) == 0) guideSubsteps = std::atoi(m.c_str() + 7);
            else models.push_back(m);
        }
        return runEval(std::atoi(argv[2]), std::atoi(argv[3]), models, referenceSubsteps, guideSubsteps);
    }
    if (argc > 5 && std::string(argv[1]) == "groom") {
        std::vector<std::string> models(argv + 5, argv + argc);
        return runGroom(argv[2], std::atoi(argv[3]), std::atoi(argv[4]), models);
    }
    if (argc > 3 && std::string(argv[1]) == "modes") return runModes(std::atoi(argv[2]), std::atoi(argv[3]));
    if (argc > 3 && std::string(argv[1]) == "diag")
        return runDiag(argv[2], argv[3], argc > 4 ? std::atoi(argv[4]) : 2, argc > 5 ? std::atoi(argv[5]) : 24,
                       argc > 6 ? std::atoi(argv[6]) : 1);
    CLI::App app{"learn driver"};
    app.require_subcommand(1);
    GlobalOptions g;
    registerDataset(app, g);
    registerTrain(app, g);
    try { app.parse(argc, argv); } catch (const CLI::ParseError& e) { return app.exit(e); }
    try { return g.run ? g.run() : 2; } catch (const std::exception& e) { std::fprintf(stderr, "error: %s\n", e.what()); return 1; }
}
