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
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <map>
#include <random>

#include <tbb/global_control.h>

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

/// `oracle SCENES DENSE SUBSTEPS K`: what static per-strand linear combinations of the K nearest
/// guides' deformations can reach (fit per strand on one motion, measured on another of the same
/// groom), raw (before the post-process), mean mm, against the field.
static bool solveSym(std::vector<double>& A, std::vector<double>& b, int n) {
    for (int i = 0; i < n; ++i) A[size_t(i) * n + i] += 1e-9 + 1e-6 * A[size_t(i) * n + i];
    for (int i = 0; i < n; ++i) {
        int piv = i;
        for (int r = i + 1; r < n; ++r) if (std::fabs(A[size_t(r) * n + i]) > std::fabs(A[size_t(piv) * n + i])) piv = r;
        if (std::fabs(A[size_t(piv) * n + i]) < 1e-300) return false;
        if (piv != i) { for (int c = 0; c < n; ++c) std::swap(A[size_t(i) * n + c], A[size_t(piv) * n + c]); std::swap(b[size_t(i)], b[size_t(piv)]); }
        for (int r = i + 1; r < n; ++r) {
            const double f = A[size_t(r) * n + i] / A[size_t(i) * n + i];
            for (int c = i; c < n; ++c) A[size_t(r) * n + c] -= f * A[size_t(i) * n + c];
            b[size_t(r)] -= f * b[size_t(i)];
        }
    }
    for (int i = n - 1; i >= 0; --i) {
        double s = b[size_t(i)];
        for (int c = i + 1; c < n; ++c) s -= A[size_t(i) * n + c] * b[size_t(c)];
        b[size_t(i)] = s / A[size_t(i) * n + i];
    }
    return true;
}

static int runOracle(int scenes, int denseCount, int substeps, int K) {
    ProceduralOptions o;
    o.denseStrands = uint32_t(denseCount);
    for (MotionRange r : {MotionRange::InRange, MotionRange::Novel}) {
    double sums[8] = {0};
    const char* names[] = {"field", "knn-idw", "w(K) cur", "w(K) cur+prev", "w(K,P) cur", "w(K,P) cur+prev", "w(K) cur head-space", "field post"};
    for (int i = 0; i < scenes; ++i) {
        PreparedScene p = prepareProceduralScene(sampleSceneSpec(DataSplit::Bench, r, i, 1, o));
        p.scene.desc.sim.substeps = substeps;
        const Upres& up = *p.groom.upres;
        const BoundStrands& G = up.guides();
        const BoundStrands& D = up.dense();
        const size_t N = D.count(), NG = G.count();
        const uint32_t P = D.samples;
        const size_t C = 3 * P;
        std::vector<SceneDesc> two = sceneWithMotions(p.scene.desc, DataSplit::Bench, r, 2, 24, uint64_t(100 + i));
        two[0] = p.scene.desc;  // motion A: the bench motion itself
        struct Run { std::vector<std::vector<float>> g, d, f; };
        Run run[2];
        for (int m = 0; m < 2; ++m) {
            PairedFrames f = simulatePaired(two[size_t(m)], p.groom, &p.colliders, nullptr, substeps);
            for (size_t t = 0; t < f.frames(); ++t) {
                run[m].g.push_back(encodeDeformation(G, f.guides[t], f.heads[t]));
                run[m].d.push_back(encodeDeformation(D, f.dense[t], f.heads[t]));
                run[m].f.push_back(encodeDeformation(D, up.apply(Method::Field, f.guides[t], f.heads[t]), f.heads[t]));
            }
            if (m == 1) {
                DenseFrames df(two[1], p.groom, &p.colliders, Method::Field);
                PositionErrorAccumulator acc = makeAccumulators(p.groom, 1)[0];
                for (size_t t = 1; t < f.frames(); ++t) acc.add(df.make(f.firstFrame + int(t), f.guides[t]), f.dense[t]);
                sums[7] += acc.result().mean * 1e3 / scenes;
            }
        }
        // K nearest guides by rest root distance.
        std::vector<int> nn(N * size_t(K));
        std::vector<float> idw(N * size_t(K));
        for (size_t s = 0; s < N; ++s) {
            std::vector<std::pair<double, int>> dd;
            for (size_t g = 0; g < NG; ++g) dd.push_back({double(lengthSquared(Vec3d(G.strand(g)[0]) - Vec3d(D.strand(s)[0]))), int(g)});
            std::partial_sort(dd.begin(), dd.begin() + K, dd.end());
            double tot = 0;
            for (int k = 0; k < K; ++k) { nn[s * K + k] = dd[k].second; tot += 1.0 / (std::sqrt(dd[k].first) + 1e-6); }
            for (int k = 0; k < K; ++k) idw[s * K + k] = float(1.0 / (std::sqrt(dd[k].first) + 1e-6) / tot);
        }
        double err[7] = {0};
        double cnt = 0;
        const size_t T = run[0].g.size();
        for (size_t s = 0; s < N; ++s) {
            if (D.count() && p.groom.dense.isGuide.size() > s && p.groom.dense.isGuide[s]) continue;
            // basis value: variant v, frame t, channel c, index j
            auto basis = [&](int m, size_t t, int j, size_t c) -> double {
                const int k = j % K, tau = j / K;
                const size_t tt = tau && t > 0 ? t - 1 : t;
                return run[m].g[tt][size_t(nn[s * K + k]) * C + c];
            };
            // w(K) (shared over channels), with nb bases.
            auto fitShared = [&](int nb, std::vector<double>& w) {
                std::vector<double> A(size_t(nb * nb), 0.0), b(size_t(nb), 0.0);
                for (size_t t = 1; t < T; ++t)
                    for (size_t c = 0; c < C; ++c) {
                        double x[32];
                        for (int j = 0; j < nb; ++j) x[j] = basis(0, t, j, c);
                        const double y = run[0].d[t][s * C + c];
                        for (int a = 0; a < nb; ++a) { b[size_t(a)] += x[a] * y; for (int bb = 0; bb < nb; ++bb) A[size_t(a * nb + bb)] += x[a] * x[bb]; }
                    }
                w = b;
                solveSym(A, w, nb);
            };
            auto fitPerSample = [&](int nb, std::vector<double>& w) {  // w [P x nb]
                w.assign(size_t(P) * nb, 0.0);
                for (uint32_t q = 0; q < P; ++q) {
                    std::vector<double> A(size_t(nb * nb), 0.0), b(size_t(nb), 0.0);
                    for (size_t t = 1; t < T; ++t)
                        for (size_t c = 3 * q; c < 3 * q + 3; ++c) {
                            double x[32];
                            for (int j = 0; j < nb; ++j) x[j] = basis(0, t, j, c);
                            const double y = run[0].d[t][s * C + c];
                            for (int a = 0; a < nb; ++a) { b[size_t(a)] += x[a] * y; for (int bb = 0; bb < nb; ++bb) A[size_t(a * nb + bb)] += x[a] * x[bb]; }
                        }
                    solveSym(A, b, nb);
                    for (int j = 0; j < nb; ++j) w[q * nb + j] = b[size_t(j)];
                }
            };
            // guide k's offset of sample q rotated from its root frame into the dense strand's
            auto rotBasis = [&](int m, size_t t, int j, uint32_t q, int axis) -> double {
                const int g = nn[s * K + j];
                const float* v = &run[m].g[t][size_t(g) * C + 3 * q];
                const Vec3d w = D.frames[s].vectorToLocal(G.frames[size_t(g)].vectorToWorld(Vec3d(v[0], v[1], v[2])));
                return axis == 0 ? w.x : axis == 1 ? w.y : w.z;
            };
            std::vector<double> w7;
            {
                const int nb = K;
                std::vector<double> A(size_t(nb * nb), 0.0), b(size_t(nb), 0.0);
                for (size_t t = 1; t < T; ++t)
                    for (uint32_t q = 0; q < P; ++q)
                        for (int ax = 0; ax < 3; ++ax) {
                            double x[32];
                            for (int j = 0; j < nb; ++j) x[j] = rotBasis(0, t, j, q, ax);
                            const double y = run[0].d[t][s * C + 3 * q + ax];
                            for (int a = 0; a < nb; ++a) { b[size_t(a)] += x[a] * y; for (int bb = 0; bb < nb; ++bb) A[size_t(a * nb + bb)] += x[a] * x[bb]; }
                        }
                w7 = b;
                solveSym(A, w7, nb);
            }
            std::vector<double> w2, w3, w4, w5;
            fitShared(K, w2);
            fitShared(2 * K, w3);
            fitPerSample(K, w4);
            fitPerSample(2 * K, w5);
            // a F + b Fprev per sample
            std::vector<double> w6(size_t(P) * 2, 0.0);
            for (uint32_t q = 0; q < P; ++q) {
                std::vector<double> A(4, 0.0), b(2, 0.0);
                for (size_t t = 1; t < T; ++t)
                    for (size_t c = 3 * q; c < 3 * q + 3; ++c) {
                        const double x[2] = {run[0].f[t][s * C + c], run[0].f[t - 1][s * C + c]};
                        const double y = run[0].d[t][s * C + c];
                        for (int a = 0; a < 2; ++a) { b[size_t(a)] += x[a] * y; for (int bb = 0; bb < 2; ++bb) A[size_t(a * 2 + bb)] += x[a] * x[bb]; }
                    }
                solveSym(A, b, 2);
                w6[q * 2] = b[0]; w6[q * 2 + 1] = b[1];
            }
            for (size_t t = 1; t < T; ++t)
                for (uint32_t q = 0; q < P; ++q) {
                    double pr[7][3];
                    for (int a = 0; a < 3; ++a) {
                        const size_t c = 3 * q + size_t(a);
                        pr[0][a] = run[1].f[t][s * C + c];
                        double v1 = 0, v2 = 0, v3 = 0, v4 = 0, v5 = 0;
                        for (int k = 0; k < K; ++k) v1 += idw[s * K + k] * basis(1, t, k, c);
                        for (int j = 0; j < K; ++j) v2 += w2[size_t(j)] * basis(1, t, j, c);
                        for (int j = 0; j < 2 * K; ++j) v3 += w3[size_t(j)] * basis(1, t, j, c);
                        for (int j = 0; j < K; ++j) v4 += w4[q * K + j] * basis(1, t, j, c);
                        for (int j = 0; j < 2 * K; ++j) v5 += w5[q * 2 * K + j] * basis(1, t, j, c);
                        pr[1][a] = v1; pr[2][a] = v2; pr[3][a] = v3; pr[4][a] = v4; pr[5][a] = v5;
                        pr[6][a] = 0;
                        for (int j = 0; j < K; ++j) pr[6][a] += w7[size_t(j)] * rotBasis(1, t, j, q, a);
                    }
                    for (int v = 0; v < 7; ++v) {
                        double e2 = 0;
                        for (int a = 0; a < 3; ++a) { const double d = pr[v][a] - run[1].d[t][s * C + 3 * q + a]; e2 += d * d; }
                        err[v] += std::sqrt(e2);
                    }
                    cnt += 1;
                }
        }
        std::printf("%s scene %d (len %.3f curl %.3f):", motionRangeName(r), i, p.scene.spec.groom.length, p.scene.spec.groom.curl);
        for (int v = 0; v < 7; ++v) { std::printf(" %s %.2f", names[v], err[v] / cnt * 1e3); sums[v] += err[v] / cnt * 1e3 / scenes; }
        std::printf("\n");
        std::fflush(stdout);
    }
    std::printf("%s mean (raw mm; field post %.2f):", motionRangeName(r), sums[7]);
    for (int v = 0; v < 7; ++v) std::printf(" | %s %.2f", names[v], sums[v]);
    std::printf("\n");
    }
    return 0;
}

/// `cost DENSE THREADS FRAMES MODEL...`: per-frame cost of the SR stage and of the post-process
/// at DENSE strands (a benchmark groom of the in-range family, 16 samples per strand), on
/// THREADS threads (TBB and LibTorch), for each model and for `field`: the guides are simulated
/// (guides only, at most 1000), then every method makes FRAMES frames; prints the median ms of upres, SR and
/// post-process, and each SR stage's one-off set-up.
static int runCost(int dense, int threads, int frames, const std::vector<std::string>& models) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    ProceduralOptions o;
    o.denseStrands = uint32_t(dense);
    o.frames = frames + 1;
    ProceduralSceneSpec spec = sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, 0, 1, o);
    spec.guideRatio = std::min(0.1, 1000.0 / dense);  // at most 1000 guides (the cost is the dense strands')
    PreparedScene p = prepareProceduralScene(spec);
    std::vector<std::vector<Vec3f>> guides;
    runSimulation(p.scene.desc, p.groom.guides, &p.colliders, p.scene.desc.frameStart, p.scene.desc.frameEnd,
                  [&](int, const std::vector<Vec3f>& x, const std::vector<Vec3f>&) { guides.push_back(x); });
    std::printf("%zu dense strands, %zu guides, %d frames, %d threads\n", p.groom.upres->denseCount(),
                p.groom.upres->guides().count(), int(guides.size()), threads);
    std::printf("| method | set-up ms | upres ms | SR ms | post-process ms |\n|---|---|---|---|---|\n");
    auto median = [](std::vector<double> v) { std::sort(v.begin(), v.end()); return v.empty() ? 0.0 : v[v.size() / 2]; };
    std::vector<std::string> all = models;
    all.push_back("field");
    for (const std::string& m : all) {
        SuperResolve sr;
        double setupMs = 0;
        const bool isField = m == "field";
        if (!isField) {
            auto model = std::make_shared<SrModel>(SrModel::load(m));
            const auto t0 = std::chrono::steady_clock::now();
            sr = makeSrStage(model, *p.groom.upres, srStageOptions(p.scene.desc, threads));
            setupMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        }
        DenseFrames df(p.scene.desc, p.groom, &p.colliders, isField ? Method::Field : Method::Sr, sr);
        std::vector<double> up, srMs, post;
        for (size_t f = 1; f < guides.size(); ++f) {
            DenseFrameStats st;
            df.make(p.scene.desc.frameStart + int(f), guides[f], &st, nullptr, &guides[f - 1]);
            up.push_back(st.upresMs);
            srMs.push_back(st.srMs);
            post.push_back(st.postMs);
        }
        std::printf("| %s | %.0f | %.1f | %.1f | %.1f |\n", isField ? "field" : std::filesystem::path(m).stem().c_str(),
                    setupMs, median(up), median(srMs), median(post));
        std::fflush(stdout);
    }
    return 0;
}

int main(int argc, char** argv) {
    using namespace hairsr::cli;
    if (argc > 4 && std::string(argv[1]) == "cost")
        return runCost(std::atoi(argv[2]), std::atoi(argv[3]), std::atoi(argv[4]),
                       std::vector<std::string>(argv + 5, argv + argc));
    if (argc > 5 && std::string(argv[1]) == "oracle")
        return runOracle(std::atoi(argv[2]), std::atoi(argv[3]), std::atoi(argv[4]), std::atoi(argv[5]));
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
