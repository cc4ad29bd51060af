// SPDX-License-Identifier: GPL-3.0-or-later
// LibTorch leaf: training of the per-strand decoder (see sr_strand_train.h).
#include <torch/optim/adam.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/learn/sr_strand_train.h"
#include "core/sr/sr_net.h"
#include "core/sr/sr_strand_features.h"

namespace hairsr {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double learningRateAt(int step, const StrandTrainOptions& o) {
    const double peak = o.learningRate;
    const int warm = o.warmupSteps >= 0 ? o.warmupSteps : o.steps / 20;
    if (step < warm) return peak * double(step + 1) / double(warm);
    const double t = double(step - warm) / double(std::max(1, o.steps - warm));
    if (o.schedule == "cosine") return peak * (0.01 + 0.99 * 0.5 * (1.0 + std::cos(M_PI * t)));
    if (o.schedule == "step") return t < 0.5 ? peak : t < 0.75 ? 0.1 * peak : 0.01 * peak;
    return peak;
}

SrStrandFeatureOptions featureOptions(const StrandScene& s, int K) {
    SrStrandFeatureOptions o;
    o.neighbours = K;
    o.metresPerUnit = s.metresPerUnit;
    o.down = s.down;
    return o;
}

/// Every training scene's strands as tensors: descriptors per strand, the guides' and the dense
/// strands' offsets (metres) as tables of rows, and per strand where its rows are.
struct Tables {
    int K = 0, P = 0;
    torch::Tensor pair, strand, idw;   // [S x K x Dp], [S x Ds], [S x K]
    torch::Tensor length;              // [S] rest length, metres
    torch::Tensor guides, dense;       // [rows x P*3], metres
    std::vector<int64_t> neighbourRow; // [S x K] row of the neighbour guide at frame 0
    std::vector<int64_t> guideStride;  // [S] rows per frame of the strand's scene's guides (G)
    std::vector<int64_t> denseRow;     // [S] row of the strand at frame 0
    std::vector<int64_t> denseStride;  // [S] rows per frame (N of its scene)
    std::vector<int> frames;           // [S] T of its scene
    std::vector<int> scene;            // [S] scene index
    std::vector<std::vector<int64_t>> sceneStrands;  // strands of each scene
};

Tables buildTables(const std::vector<StrandScene>& scenes, int K) {
    Tables t;
    t.K = K;
    if (scenes.empty()) return t;
    t.P = int(scenes[0].samples());
    std::vector<float> pair, strand, idw, len, guides, dense;
    int64_t guideRows = 0, denseRows = 0, strands = 0;
    t.sceneStrands.resize(scenes.size());
    for (size_t i = 0; i < scenes.size(); ++i) {
        const StrandScene& s = scenes[i];
        if (int(s.samples()) != t.P)
            throw ValueError("strand training: scene " + std::to_string(i) + " has " + std::to_string(s.samples()) +
                             " samples per strand, the first " + std::to_string(t.P) + " (one sample count per data set)");
        if (int(s.guides.count()) < K)
            throw ValueError("strand training: scene " + std::to_string(i) + " has " + std::to_string(s.guides.count()) +
                             " guides, fewer than the model's " + std::to_string(K) + " neighbours");
        const SrStrandFeatures f = srStrandFeatures(s.guides, s.dense, featureOptions(s, K));
        const size_t N = s.dense.count(), G = s.guides.count(), C = size_t(t.P) * 3;
        const float m = float(s.metresPerUnit);
        for (float v : s.guideOffsets) guides.push_back(v * m);
        for (float v : s.denseOffsets) dense.push_back(v * m);
        for (size_t k = 0; k < N; ++k) {
            if (s.isGuide[k]) continue;
            pair.insert(pair.end(), f.pair.begin() + ptrdiff_t(k * K * kSrPairChannels),
                        f.pair.begin() + ptrdiff_t((k + 1) * K * kSrPairChannels));
            strand.insert(strand.end(), f.strand.begin() + ptrdiff_t(k * kSrStrandChannels),
                          f.strand.begin() + ptrdiff_t((k + 1) * kSrStrandChannels));
            idw.insert(idw.end(), f.idw.begin() + ptrdiff_t(k * K), f.idw.begin() + ptrdiff_t((k + 1) * K));
            double L = 0;
            for (int j = 1; j < t.P; ++j) L += s.dense.restLengths[k * size_t(t.P) + size_t(j)];
            len.push_back(float(std::max(L * s.metresPerUnit, 1e-6)));
            for (int n = 0; n < K; ++n) t.neighbourRow.push_back(guideRows + f.neighbour[k * K + size_t(n)]);
            t.guideStride.push_back(int64_t(G));
            t.denseRow.push_back(denseRows + int64_t(k));
            t.denseStride.push_back(int64_t(N));
            t.frames.push_back(s.frames);
            t.scene.push_back(int(i));
            t.sceneStrands[i].push_back(strands++);
        }
        guideRows += int64_t(s.frames) * int64_t(G);
        denseRows += int64_t(s.frames) * int64_t(N);
        (void)C;
    }
    auto tensor = [](std::vector<float>& v, std::vector<int64_t> shape) {
        return torch::from_blob(v.data(), shape, torch::kFloat32).clone();
    };
    const int64_t S = strands, C = int64_t(t.P) * 3;
    t.pair = tensor(pair, {S, K, kSrPairChannels});
    t.strand = tensor(strand, {S, kSrStrandChannels});
    t.idw = tensor(idw, {S, K});
    t.length = tensor(len, {S});
    t.guides = tensor(guides, {guideRows, C});
    t.dense = tensor(dense, {denseRows, C});
    return t;
}

/// Mean distance per (strand, frame) [B x F] of the mixed prediction from the target.
/// w [B x K x 2]; cur, prev [B x F x K x C]; target [B x F x C].
torch::Tensor mixError(const torch::Tensor& w, const torch::Tensor& cur, const torch::Tensor& prev,
                       const torch::Tensor& target, int P) {
    torch::Tensor a = w.select(2, 0).unsqueeze(1).unsqueeze(3);  // [B x 1 x K x 1]
    torch::Tensor b = w.select(2, 1).unsqueeze(1).unsqueeze(3);
    torch::Tensor pred = (a * cur + b * (cur - prev)).sum(2);    // [B x F x C]
    torch::Tensor d = (pred - target).view({target.size(0), target.size(1), P, 3});
    return (d.pow(2).sum(3) + 1e-14).sqrt().mean(2);             // [B x F]
}

/// Rows of the guide table for strands `idx` at frames `fr` ([B x F]): [B x F x K].
torch::Tensor guideRows(const Tables& t, const std::vector<int64_t>& idx, const std::vector<int>& fr, int F) {
    const int64_t B = int64_t(idx.size()), K = t.K;
    std::vector<int64_t> rows(static_cast<size_t>(B * F * K));
    for (int64_t b = 0; b < B; ++b)
        for (int f = 0; f < F; ++f)
            for (int64_t k = 0; k < K; ++k)
                rows[size_t((b * F + f) * K + k)] =
                    t.neighbourRow[size_t(idx[size_t(b)] * K + k)] + int64_t(fr[size_t(b * F + f)]) * t.guideStride[size_t(idx[size_t(b)])];
    return torch::from_blob(rows.data(), {B * F * K}, torch::kInt64).clone();
}

torch::Tensor denseRows(const Tables& t, const std::vector<int64_t>& idx, const std::vector<int>& fr, int F) {
    const int64_t B = int64_t(idx.size());
    std::vector<int64_t> rows(static_cast<size_t>(B * F));
    for (int64_t b = 0; b < B; ++b)
        for (int f = 0; f < F; ++f)
            rows[size_t(b * F + f)] = t.denseRow[size_t(idx[size_t(b)])] + int64_t(fr[size_t(b * F + f)]) * t.denseStride[size_t(idx[size_t(b)])];
    return torch::from_blob(rows.data(), {B * F}, torch::kInt64).clone();
}

/// Weights [S x K x 2] of every strand of `t` (no autograd), in chunks.
torch::Tensor allWeights(const SrModel::Impl& m, const Tables& t) {
    torch::NoGradGuard ng;
    std::vector<torch::Tensor> parts;
    const int64_t S = t.pair.size(0);
    for (int64_t first = 0; first < S; first += 8192) {
        const int64_t n = std::min<int64_t>(8192, S - first);
        parts.push_back(m.strandNet->forward((t.pair.narrow(0, first, n) - m.pairMean) / m.pairScale,
                                             (t.strand.narrow(0, first, n) - m.strandMean) / m.strandScale,
                                             t.idw.narrow(0, first, n)));
    }
    return torch::cat(parts, 0);
}

/// Position error of weights `w` [S x K x 2] over every strand and frame 1..T-1 of `t`.
StrandError tableError(const Tables& t, const torch::Tensor& w, const torch::Tensor& baseline) {
    torch::NoGradGuard ng;
    StrandError e;
    const size_t scenes = t.sceneStrands.size();
    int counted = 0;
    for (size_t i = 0; i < scenes; ++i) {
        const std::vector<int64_t>& strands = t.sceneStrands[i];
        if (strands.empty()) continue;
        const int T = t.frames[size_t(strands[0])];
        if (T < 2) continue;
        double sm = 0, sb = 0, pm = 0, pb = 0, n = 0;
        for (size_t first = 0; first < strands.size(); first += 256) {
            std::vector<int64_t> idx(strands.begin() + ptrdiff_t(first),
                                     strands.begin() + ptrdiff_t(std::min(strands.size(), first + 256)));
            const int F = T - 1;
            std::vector<int> fr(idx.size() * size_t(F)), fp(fr.size());
            for (size_t b = 0; b < idx.size(); ++b)
                for (int f = 0; f < F; ++f) {
                    fr[b * size_t(F) + size_t(f)] = f + 1;
                    fp[b * size_t(F) + size_t(f)] = f;
                }
            const int64_t B = int64_t(idx.size()), K = t.K, C = int64_t(t.P) * 3;
            torch::Tensor sel = torch::from_blob(idx.data(), {B}, torch::kInt64).clone();
            torch::Tensor cur = t.guides.index_select(0, guideRows(t, idx, fr, F)).view({B, F, K, C});
            torch::Tensor prev = t.guides.index_select(0, guideRows(t, idx, fp, F)).view({B, F, K, C});
            torch::Tensor tgt = t.dense.index_select(0, denseRows(t, idx, fr, F)).view({B, F, C});
            torch::Tensor L = t.length.index_select(0, sel).unsqueeze(1);
            torch::Tensor em = mixError(w.index_select(0, sel), cur, prev, tgt, t.P);
            torch::Tensor eb = mixError(baseline.index_select(0, sel), cur, prev, tgt, t.P);
            sm += em.sum().item<double>();
            sb += eb.sum().item<double>();
            pm += (em / L).sum().item<double>() * 100;
            pb += (eb / L).sum().item<double>() * 100;
            n += double(B * F);
        }
        e.model += sm / n;
        e.baseline += sb / n;
        e.modelPercent += pm / n;
        e.baselinePercent += pb / n;
        ++counted;
    }
    if (counted > 0) {
        e.model /= counted;
        e.baseline /= counted;
        e.modelPercent /= counted;
        e.baselinePercent /= counted;
    }
    return e;
}

torch::Tensor idwWeights(const Tables& t) {
    return torch::stack({t.idw, torch::zeros_like(t.idw)}, 2);
}

void meanStd(const torch::Tensor& x, std::vector<float>& mean, std::vector<float>& scale) {
    const int64_t D = x.size(-1);
    torch::Tensor flat = x.reshape({-1, D});
    torch::Tensor m = flat.mean(0), s = flat.std(0);
    mean.assign(m.data_ptr<float>(), m.data_ptr<float>() + D);
    scale.assign(s.data_ptr<float>(), s.data_ptr<float>() + D);
    for (float& v : scale)
        if (!(v > 1e-8f) || !std::isfinite(v)) v = 1.0f;
}

}  // namespace

void StrandTrainOptions::validate() const {
    auto bad = [](const std::string& m) { throw ValueError("StrandTrainOptions." + m); };
    if (steps < 1) bad("steps = " + std::to_string(steps) + " must be >= 1");
    if (batchStrands < 1) bad("batchStrands must be >= 1");
    if (framesPerStrand < 1) bad("framesPerStrand must be >= 1");
    if (!(learningRate > 0) || !std::isfinite(learningRate)) bad("learningRate must be finite and > 0");
    if (schedule != "constant" && schedule != "cosine" && schedule != "step")
        bad("schedule = '" + schedule + "' is unknown (constant, cosine, step)");
    if (warmupSteps < -1 || warmupSteps >= steps) bad("warmupSteps must be -1 (automatic) or in [0, steps)");
    if (!(weightDecay >= 0)) bad("weightDecay must be >= 0");
    if (!(lengthPower >= 0 && lengthPower <= 2)) bad("lengthPower must be in [0, 2]");
    if (threads < 0) bad("threads must be >= 0");
    if (validateEvery < 0) bad("validateEvery must be >= 0");
}

StrandError evaluateStrandModel(const SrModel& model, const std::vector<StrandScene>& scenes) {
    if (!model.config().strandDecoder()) throw ModelError("strand evaluation: the model is an image network");
    TorchWarningScope quiet(nullptr);
    return torchGuard("strand evaluation", [&] {
        ThreadsScope threads(model.threads());
        const Tables t = buildTables(scenes, model.config().neighbours);
        if (t.pair.numel() == 0) return StrandError();
        return tableError(t, allWeights(model.impl(), t), idwWeights(t));
    });
}

TrainReport trainStrandModel(const SrConfig& configIn, const std::vector<StrandScene>& train,
                             const std::vector<StrandScene>& val, const StrandTrainOptions& o,
                             const std::filesystem::path& modelOut, Progress* progress) {
    const auto t0 = std::chrono::steady_clock::now();
    o.validate();
    if (train.empty()) throw ValueError("strand training: the training set is empty");
    SrConfig config = configIn;
    config.decoder = "strand";
    config.field = "displacement";
    config.pairChannels = kSrPairChannels;
    config.strandChannels = kSrStrandChannels;
    config.channels = int(3 * train[0].samples());
    std::unique_ptr<SrModel> init;
    if (!o.init.empty()) {
        init = std::make_unique<SrModel>(SrModel::load(o.init));
        const SrConfig& ic = init->config();
        if (!ic.strandDecoder() || ic.hidden != config.hidden || ic.neighbours != config.neighbours ||
            ic.pairChannels != config.pairChannels || ic.strandChannels != config.strandChannels ||
            ic.temporal != config.temporal)
            throw ModelError("strand training: the initial model " + o.init.string() +
                             " is not a strand decoder of this architecture (hidden " + std::to_string(config.hidden) +
                             ", " + std::to_string(config.neighbours) + " neighbours, temporal " +
                             (config.temporal ? "on" : "off") + ")");
        config.pairMean = ic.pairMean;
        config.pairScale = ic.pairScale;
        config.strandMean = ic.strandMean;
        config.strandScale = ic.strandScale;
    }
    ThreadsScope threads(o.threads);
    TorchWarningScope warnings(progress);
    return torchGuard("strand training", [&] {
        const Tables tr = buildTables(train, config.neighbours);
        const Tables va = buildTables(val, config.neighbours);
        if (tr.pair.size(0) == 0) throw ValueError("strand training: no non-guide dense strands in the training set");
        if (config.pairMean.empty()) meanStd(tr.pair, config.pairMean, config.pairScale);
        if (config.strandMean.empty()) meanStd(tr.strand, config.strandMean, config.strandScale);
        config.validate();
        SrModel model = SrModel::create(config, o.seed);
        SrModel::Impl& m = model.impl();
        SrStrandNet net = m.strandNet;
        if (init) {
            torch::NoGradGuard ng;
            std::vector<torch::Tensor> dst = net->parameters(), src = init->impl().strandNet->parameters();
            for (size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
            init.reset();
        }
        torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(o.learningRate).weight_decay(o.weightDecay));
        TrainReport rep;
        const bool haveVal = va.pair.numel() > 0;
        const torch::Tensor valBase = haveVal ? idwWeights(va) : torch::Tensor();
        int bestStep = -1;
        double bestErr = 0;
        std::vector<torch::Tensor> best;
        auto validate = [&](int step) {
            if (!haveVal) return;
            const StrandError e = tableError(va, allWeights(m, va), valBase);
            rep.valSteps.push_back(step);
            rep.valRms.push_back(e.model);
            rep.baselineValRms = e.baseline;
            if (o.keepBest && (bestStep < 0 || e.model < bestErr)) {
                bestStep = step;
                bestErr = e.model;
                best.clear();
                for (const auto& p : net->parameters()) best.push_back(p.detach().clone());
            }
            if (o.onLog) o.onLog(step, rep.trainLoss.empty() ? 0.0 : rep.trainLoss.back(), e.model);
        };
        validate(0);
        std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ull + 0x57A4Dull);
        std::vector<size_t> scenesWithStrands;
        for (size_t i = 0; i < tr.sceneStrands.size(); ++i)
            if (!tr.sceneStrands[i].empty() && train[i].frames >= 2) scenesWithStrands.push_back(i);
        if (scenesWithStrands.empty()) throw ValueError("strand training: no scene with two frames or more");
        const int B = o.batchStrands, F = o.framesPerStrand, K = config.neighbours, P = tr.P;
        const int64_t C = int64_t(P) * 3;
        for (int step = 0; step < o.steps; ++step) {
            checkCancelled(progress);
            const double lr = learningRateAt(step, o);
            for (auto& g : opt.param_groups()) static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
            std::vector<int64_t> idx(static_cast<size_t>(B));
            std::vector<int> fr(static_cast<size_t>(B * F)), fp(fr.size());
            for (int b = 0; b < B; ++b) {
                const size_t sc = scenesWithStrands[rng() % scenesWithStrands.size()];
                const std::vector<int64_t>& ss = tr.sceneStrands[sc];
                idx[size_t(b)] = ss[rng() % ss.size()];
                const int T = tr.frames[size_t(idx[size_t(b)])];
                for (int f = 0; f < F; ++f) {
                    const int t = 1 + int(rng() % uint64_t(T - 1));
                    fr[size_t(b * F + f)] = t;
                    fp[size_t(b * F + f)] = t - 1;
                }
            }
            torch::Tensor sel = torch::from_blob(idx.data(), {B}, torch::kInt64).clone();
            torch::Tensor cur = tr.guides.index_select(0, guideRows(tr, idx, fr, F)).view({B, F, K, C});
            torch::Tensor prev = tr.guides.index_select(0, guideRows(tr, idx, fp, F)).view({B, F, K, C});
            torch::Tensor tgt = tr.dense.index_select(0, denseRows(tr, idx, fr, F)).view({B, F, C});
            torch::Tensor w = net->forward((tr.pair.index_select(0, sel) - m.pairMean) / m.pairScale,
                                           (tr.strand.index_select(0, sel) - m.strandMean) / m.strandScale,
                                           tr.idw.index_select(0, sel));
            torch::Tensor err = mixError(w, cur, prev, tgt, P);
            if (o.lengthPower > 0) err = err / tr.length.index_select(0, sel).pow(o.lengthPower).unsqueeze(1);
            torch::Tensor loss = err.mean();
            opt.zero_grad();
            loss.backward();
            opt.step();
            const double lv = loss.item<double>();
            if (!std::isfinite(lv))
                throw ValueError("strand training: the loss became " + std::to_string(lv) + " at step " +
                                 std::to_string(step + 1) + ": lower the learning rate");
            rep.trainLoss.push_back(lv);
            rep.learningRate.push_back(lr);
            if (o.onLog) o.onLog(step + 1, lv, std::nan(""));
            reportProgress(progress, "train", step + 1, o.steps);
            if (step + 1 == o.steps || (o.validateEvery > 0 && (step + 1) % o.validateEvery == 0)) validate(step + 1);
        }
        rep.steps = o.steps;
        rep.keptStep = o.steps;
        if (!rep.valRms.empty()) rep.keptValRms = rep.valRms.back();
        if (o.keepBest && bestStep >= 0 && bestStep != o.steps) {
            torch::NoGradGuard ng;
            std::vector<torch::Tensor> p = net->parameters();
            for (size_t i = 0; i < p.size(); ++i) p[i].copy_(best[i]);
            rep.keptStep = bestStep;
            rep.keptValRms = bestErr;
        }
        m.config.trainedSteps = o.steps;
        m.config.weightsStep = rep.keptStep;
        if (!modelOut.empty()) model.save(modelOut);
        rep.config = model.config();
        rep.seconds = secondsSince(t0);
        return rep;
    });
}

std::vector<StrandScene> loadStrandScenes(const std::filesystem::path& folder, int maxStrands, int maxScenes,
                                          uint64_t seed, Progress* progress) {
    std::vector<std::filesystem::path> files = strandShards(folder);
    if (maxScenes > 0 && files.size() > size_t(maxScenes)) files.resize(size_t(maxScenes));
    std::vector<StrandScene> out;
    std::mt19937_64 rng(seed * 0x2545F4914F6CDD1Dull + 77);
    for (size_t i = 0; i < files.size(); ++i) {
        checkCancelled(progress);
        StrandScene s = loadStrandScene(files[i]);
        std::vector<size_t> keep;
        for (size_t k = 0; k < s.dense.count(); ++k)
            if (!s.isGuide[k]) keep.push_back(k);
        if (maxStrands > 0 && keep.size() > size_t(maxStrands)) {
            std::shuffle(keep.begin(), keep.end(), rng);
            keep.resize(size_t(maxStrands));
            std::sort(keep.begin(), keep.end());
        }
        out.push_back(s.subset(keep));
        reportProgress(progress, "load shards", int64_t(i + 1), int64_t(files.size()));
    }
    return out;
}

}  // namespace hairsr
